"""The behaviour catalogue: the paper's Slice module MultiRobotServices (§6.1).

This is the one definition of the team's behaviours. ``mrtm.codegen`` writes the ROS
``srv/`` files and the per-method ``lcmtypes/`` from it, and the bridges map fields by
the names and types given here. Time windows are real times (ROS ``time`` on a CoBot,
ISO 8601 strings on LCM), not the paper's split date/hour/minute/period strings.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Callable

from mrtm.core.errors import CatalogueMismatch
from mrtm.semantic.profile import REGISTERED

__all__ = ["Field", "Method", "Interface", "CATALOGUE", "FIELD_TYPES", "DEADLINE_FIELD",
           "MappingError",
           "check_fields", "methods", "method", "catalogue_fingerprint", "method_fingerprint",
           "bind"]

#: Catalogue field types and how each is carried by ROS and by LCM.
FIELD_TYPES = {
    #        ROS type  LCM type
    "string": ("string", "string"),
    "int32": ("int32", "int32_t"),
    "bool": ("bool", "boolean"),
    "time": ("time", "string"),      # ISO 8601 on LCM
    # a visitor's data: sealed on the team bus when it has a key (mrtm.security.privacy),
    # opened by the provider that uses it; text everywhere else
    "sealed": ("string", "string"),
}


#: Every ROS request of the catalogue carries, after its arguments, the call's absolute
#: deadline (``time``; 0: none given, the callee counts the method's own): ROS has no
#: per-call metadata to carry it in (``mrtm.core.deadlines``). The LCM structs carry it in
#: their header. No argument may have this name.
DEADLINE_FIELD = "deadline"


@dataclass(frozen=True)
class Field:
    name: str
    type: str

    def __post_init__(self):
        if self.type not in FIELD_TYPES:
            raise ValueError(f"field {self.name!r}: unknown type {self.type!r}")
        if self.name == DEADLINE_FIELD:
            raise ValueError(f"field {self.name!r}: the name every ROS request's deadline has")


@dataclass(frozen=True)
class Method:
    interface: str
    name: str
    args: tuple[Field, ...]
    returns: tuple[Field, ...]
    doc: str
    #: Default deadline of a call, seconds.
    deadline_s: float = 2.0
    #: Asked of every free provider at once (a quote): the caller gets the best answer
    #: by the deadline (mrtm.core.bids); a provider that has not answered is passed over.
    each: bool = False

    @property
    def qualname(self) -> str:
        return f"{self.interface}.{self.name}"

    @property
    def srv_name(self) -> str:
        """ROS service type name, e.g. ``EscortCancelTask``."""
        return self.interface + self.name[0].upper() + self.name[1:]

    @property
    def python_name(self) -> str:
        """The Python method that implements it, e.g. ``cancel_task``."""
        return _snake(self.name)

    @property
    def lcm_base(self) -> str:
        """Stem of the LCM struct names, e.g. ``escort_cancel_task``."""
        return _snake(self.interface) + "_" + _snake(self.name)

    @property
    def lcm_request(self) -> str:
        return self.lcm_base + "_req_t"

    @property
    def lcm_reply(self) -> str:
        return self.lcm_base + "_rep_t"


@dataclass(frozen=True)
class Interface:
    name: str
    methods: tuple[Method, ...]


def _snake(name: str) -> str:
    out = []
    for i, ch in enumerate(name):
        if ch.isupper() and i and not name[i - 1].isupper():
            out.append("_")
        out.append(ch.lower())
    return "".join(out)


_WINDOW = (Field("start", "time"), Field("end", "time"))
_TASK_ID = (Field("taskId", "string"),)
_STATUS = (Field("status", "int32"),)
#: A visitor's profile as the receptionist registers it (interests comma-separated; the
#: picture a data: URI, mrtm.tour.visitors).
_PROFILE = (Field("visitor", "string"), *(Field(name, "sealed") for name in REGISTERED),
            Field("consent", "bool"))


def _iface(name, *methods):
    return Interface(name, tuple(Method(name, *m) for m in methods))


#: The method that hands a guide a visitor's data: only a receptionist or an operator
#: calls it (mrtm.wire.decoders, under a roster).
VISITOR_HANDOVER = "TourGuide.registerVisitor"


CATALOGUE: tuple[Interface, ...] = (
    _iface("Directory",
           ("people2office", (Field("personName", "string"),),
            (Field("office", "string"), Field("person", "string")),
            "The office of a person, and their name as the directory writes it.")),
    _iface("Speech",
           # a sentence may name the visitor it speaks to: sealed like a profile; its
           # language a code ("es"), "" the speaker's own
           ("say", (Field("message", "sealed"), Field("language", "string")), (),
            "Speak a message aloud, in a language.", 10.0)),
    _iface("Escort",
           ("escort", (Field("room", "string"),) + _WINDOW, _TASK_ID,
            "Book an escort to a room in a time window; returns the task id."),
           ("cancelTask", _TASK_ID, _STATUS,
            "Cancel a booked escort; status 0 when it was freed.")),
    _iface("Navigation",
           ("goto", (Field("place", "string"),) + _WINDOW, _TASK_ID,
            "Book a trip to a place in a time window; returns the task id."),
           ("cancelTask", _TASK_ID, _STATUS,
            "Cancel a booked trip; status 0 when it was freed.")),
    _iface("TourGuide",
           ("startTour", (Field("startPlace", "string"),) + _WINDOW
            + (Field("language", "string"), Field("guide", "string")),
            _TASK_ID + (Field("meetPlace", "string"),),
            "Book a tour guide that speaks the group's language ('' any), the robot guide "
            "names ('' any: a quote's winner); returns the task id and where to meet it."),
           ("quote", (Field("startPlace", "string"),) + _WINDOW
            + (Field("interests", "string"), Field("language", "string")),
            (Field("guide", "string"), Field("coverage", "int32"), Field("arrival", "time")),
            "What a free guide offers a group (its interests comma-separated, its "
            "language; no one's data): the share, per mille, of the building's content on "
            "those interests in that language it can tell, and when it can be at startPlace. "
            "Asked of every free guide; the caller gets the best by the bids rule.", 1.0,
            True),
           ("registerVisitor", _TASK_ID + _PROFILE,
            (Field("meetPlace", "string"), Field("heardBefore", "int32")),
            "Add a visitor (pseudonymous id, profile) to the group of tour taskId; returns "
            "where to meet the group now, and how many items a returning visitor (an r- "
            "id) heard on earlier visits that the guide knows of.", 5.0)),
)


def methods() -> tuple[Method, ...]:
    """Every method of the catalogue, in catalogue order."""
    return tuple(m for iface in CATALOGUE for m in iface.methods)


def method(interface: str, name: str) -> Method:
    """The method ``interface.name``; KeyError names what is unknown."""
    for iface in CATALOGUE:
        if iface.name == interface:
            for m in iface.methods:
                if m.name == name:
                    return m
            raise KeyError(f"interface {interface} has no method {name!r}")
    raise KeyError(f"unknown interface {interface!r}")


def method_fingerprint(m: Method) -> str:
    """Short hash of one method's signature; differs when its fields differ."""
    sig = "%s(%s)->(%s)" % (m.qualname, ",".join(f"{f.type} {f.name}" for f in m.args),
                            ",".join(f"{f.type} {f.name}" for f in m.returns))
    return hashlib.sha256(sig.encode()).hexdigest()[:16]


def catalogue_fingerprint() -> str:
    """Hash of the whole catalogue, carried by announces to detect drift."""
    joined = ";".join(method_fingerprint(m) for m in methods())
    return hashlib.sha256(joined.encode()).hexdigest()[:16]


def bind(interface: str, obj, names=None) -> dict[Method, Callable[[dict], dict]]:
    """The methods of ``interface`` (or only those ``names``) bound to ``obj``: each calls
    ``obj.<python_name>(**args)`` and returns its result dict (``{}`` for None). The one
    way a behaviour object is served, on ROS and on LCM; a KeyError names what is
    unknown, a MappingError the method ``obj`` lacks."""
    wanted = [method(interface, n) for n in names] if names is not None else \
        [m for iface in CATALOGUE if iface.name == interface for m in iface.methods]
    if not wanted:
        raise KeyError(f"unknown interface {interface!r}")
    bound = {}
    for m in wanted:
        fn = getattr(obj, m.python_name, None)
        if not callable(fn):
            raise MappingError(f"{type(obj).__name__} cannot serve {m.qualname}: it has no "
                               f"method {m.python_name}()")
        bound[m] = (lambda fn: lambda args: fn(**args) or {})(fn)
    return bound


class MappingError(CatalogueMismatch):
    """A ROS srv class or LCM struct does not line up with the catalogue (named field)."""


def check_fields(where: str, have: dict[str, str], want: dict[str, str]) -> None:
    """MappingError naming the first field of ``where`` (a srv or struct) that is missing,
    of another type, or not in the catalogue: ``have``/``want`` map names to types."""
    for name, typ in want.items():
        if name not in have:
            raise MappingError(f"{where}: field {name!r} is missing")
        if have[name] != typ:
            raise MappingError(f"{where}: field {name!r} is {have[name]}, the catalogue says "
                               f"{typ}")
    for name in have:
        if name not in want:
            raise MappingError(f"{where}: field {name!r} is not in the catalogue")
