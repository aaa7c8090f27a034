"""A robot's own LCM bus (Tank's): the app calls its MRTM, the MRTM calls its providers.

Both directions use the team bus's request/reply protocol on the local bus, with the
config's ``local_prefix`` on every channel.
"""
from __future__ import annotations

from typing import Mapping

from mrtm import catalogue
from mrtm.bridge.rpc import RpcEndpoint
from mrtm.core.calls import IdGenerator, Request
from mrtm.core.clock import Clock
from mrtm.core.deadlines import of_call
from mrtm.core.errors import NoProvider
from mrtm.core.locator import resolve_method
from mrtm.wire import codec

__all__ = ["LocalClient", "LcmProvider", "serve_behaviour"]


class LcmProvider:
    """An MRTM provider reached over the local bus at LCM target ``target``."""

    def __init__(self, endpoint: RpcEndpoint, target: str, ack_timeout: float = 0.5):
        self.endpoint = endpoint
        self.target = target
        self.ack_timeout = ack_timeout
        self._ids = IdGenerator(endpoint.me)

    def __call__(self, m: catalogue.Method, args: Mapping, deadline: float) -> dict:
        req = Request(self._ids(), self.endpoint.me, self.target, m.interface, m.name,
                      dict(args), deadline)
        return dict(self.endpoint.call(req, self.ack_timeout).unwrap())


class LocalClient:
    """Calls catalogue methods on ``target`` over a local bus, as an app does its MRTM.
    ``deadlines(method)``: the seconds a call of it may take (an app of the robot passes its
    bridge config's ``deadline``: per-method deadlines apply to its calls); ``clock``: what
    the call's absolute deadline is counted on (``mrtm.core.deadlines``)."""

    def __init__(self, endpoint: RpcEndpoint, target: str, ack_timeout: float = 0.5,
                 deadlines=None, clock: Clock | None = None):
        self._target = LcmProvider(endpoint, target, ack_timeout)
        self._deadlines = deadlines or (lambda m: m.deadline_s)
        self.clock = clock or endpoint.clock

    def call(self, interface: str, method: str, args: Mapping,
             deadline: float | None = None) -> dict:
        """The call's result; ``deadline``, absolute on the client's clock, defaults to now
        plus the method's deadline."""
        m = resolve_method(interface, method)
        codec.check_args(m, args)
        return self._target(m, args, of_call(self.clock.now(), self._deadlines(m), deadline))


def serve_behaviour(endpoint: RpcEndpoint, interface: str, obj) -> None:
    """Serve ``interface``'s methods on ``endpoint`` with ``obj`` (``catalogue.bind``)."""
    from mrtm.core.calls import Reply
    bound = {m.name: fn for m, fn in catalogue.bind(interface, obj).items()}

    def handle(req: Request):
        if req.interface != interface or req.method not in bound:
            raise NoProvider(f"{endpoint.me} provides {interface}, not {req.qualname}")
        return Reply.success(req, endpoint.me, bound[req.method](req.args))

    endpoint.serve(handle)
