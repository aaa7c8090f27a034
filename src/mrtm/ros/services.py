"""Catalogue methods as ROS services: srv classes, field conversion, safe handlers.

Fields are converted by the catalogue's names and types, generically; ``check_srv``
fails at start-up, naming the field, when a srv class does not line up with the
catalogue (a workspace built from another catalogue).
"""
from __future__ import annotations

import logging

import rospy

from mrtm.catalogue import DEADLINE_FIELD, FIELD_TYPES, MappingError, Method, check_fields
from mrtm.core import trace
from mrtm.core.errors import ProviderFailed, error_from_code, status_of

__all__ = ["srv_class", "check_srv", "args_from_request", "at_once", "deadline_of",
           "make_response", "offer", "service_name", "MappingError", "request_from_args",
           "result_from_response"]

log = logging.getLogger(__name__)


def srv_class(m: Method):
    import mrtm.srv
    try:
        return getattr(mrtm.srv, m.srv_name)
    except AttributeError:
        raise MappingError(f"{m.qualname}: no ROS service type mrtm/{m.srv_name} "
                           "(rebuild the catkin workspace: make setup)") from None


def _slots(msg_cls) -> dict[str, str]:
    return dict(zip(msg_cls.__slots__, msg_cls._slot_types))


def check_srv(m: Method) -> None:
    """Raise MappingError naming the first field that does not line up."""
    cls = srv_class(m)
    want_req = {**{f.name: FIELD_TYPES[f.type][0] for f in m.args}, DEADLINE_FIELD: "time"}
    want_res = {"success": "bool", "code": "int8", "error": "string",
                **{f.name: FIELD_TYPES[f.type][0] for f in m.returns}}
    for part, msg_cls, want in (("request", cls._request_class, want_req),
                                ("response", cls._response_class, want_res)):
        check_fields(f"mrtm/{m.srv_name} {part}", _slots(msg_cls), want)


def args_from_request(m: Method, req) -> dict:
    """Request message -> catalogue arguments (``time`` as epoch seconds)."""
    out = {}
    for f in m.args:
        value = getattr(req, f.name)
        out[f.name] = value.to_sec() if f.type == "time" else value
    return out


def deadline_of(req) -> float | None:
    """The absolute deadline a request carries (None: the caller gave none)."""
    value = getattr(req, DEADLINE_FIELD)
    return value.to_sec() if not value.is_zero() else None


def request_from_args(m: Method, args, deadline: float | None = None) -> object:
    """Catalogue arguments (and the call's absolute deadline) -> a request of ``m``'s srv."""
    req = srv_class(m)._request_class()
    for f in m.args:
        value = args[f.name]
        setattr(req, f.name, rospy.Time.from_sec(float(value)) if f.type == "time" else value)
    setattr(req, DEADLINE_FIELD, rospy.Time.from_sec(deadline) if deadline else rospy.Time())
    return req


def result_from_response(m: Method, res) -> dict:
    """A successful response -> the catalogue result; the error it carries otherwise."""
    if not res.success:
        raise error_from_code(res.code or ProviderFailed.code, res.error)
    return {f.name: (getattr(res, f.name).to_sec() if f.type == "time"
                     else getattr(res, f.name)) for f in m.returns}


def make_response(m: Method, result: dict | None = None, error: Exception | None = None):
    """A response of ``m``'s srv: the result fields, or success False, the error's mrtm
    code and its text."""
    res = srv_class(m)._response_class()
    res.success = error is None
    if error is not None:
        res.code, res.error = status_of(error)
    for f in m.returns:
        if result and f.name in result:
            value = result[f.name]
            setattr(res, f.name, rospy.Time.from_sec(value) if f.type == "time" else value)
    return res


def service_name(prefix: str, m: Method) -> str:
    """Relative service name, e.g. ``mrtm/Escort/escort``; resolved in the node's namespace."""
    return f"{prefix}/{m.interface}/{m.name}" if prefix else f"{m.interface}/{m.name}"


def at_once(fn):
    """A behaviour that answers at once (``fn(args)``), as an ``offer`` handler: it has no
    further hop to hand the deadline to."""
    return lambda args, deadline: fn(args)


def offer(m: Method, name: str, handler) -> "rospy.Service":
    """Serve ``m`` as ``name``; ``handler(args, deadline) -> result dict`` (``deadline``:
    the one the request carries, None when it carries none). A raising handler becomes
    ``success: false`` with the error text, never a dead service."""
    check_srv(m)

    def _serve(req):
        trace.mark("ros-service", "serve")
        try:
            res = make_response(m, handler(args_from_request(m, req), deadline_of(req)))
            trace.mark("ros-service", "served")
            return res
        except Exception as exc:  # the caller gets the reason; the node stays up
            log.debug("%s failed", m.qualname, exc_info=True)
            return make_response(m, error=exc)

    return rospy.Service(name, srv_class(m), _serve)
