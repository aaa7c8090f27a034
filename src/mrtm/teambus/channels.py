"""Every channel name of the team bus, and of the request/reply protocol on a robot's local
bus (``docs/protocol.md``). ``prefix`` is ``MRTM_`` on the team bus, the robot's
``local_prefix`` (``TANK_``) on its local bus.

``{prefix}REQ.{target}.{Interface}.{method}``  request to a robot (one struct per method)
``{prefix}REP.{caller}.{Interface}.{method}``  its reply
``{prefix}ACK.{caller}``                       ack (accepted) or refusal, by request id
``{prefix}DIAGNOSTICS``                        an LCM robot's counters on its local bus
``{prefix}BOOKINGS``                           its MRTM's bookings table, for its apps
``MRTM_ANNOUNCE`` / ``MRTM_PROBE``             the registry's soft state
``MRTM_COLLAB.{robot}``                        the participant exchange, to ``robot``
``MRTM_GUIDE_STATUS``                          every guide's status
``MRTM_GUIDE_CMD.{robot}``                     operator commands to a guide
``MRTM_PRIVACY``                               erasure requests and who holds whom
``MRTM_GUIDE_RECORD``                          items told, visitors' pictures, and wants
``MRTM_ROSTER``                                a new team roster (mrtm.security.identity)
``MRTM_BOOKINGS``                              the bookings an MRTM keeps (mrtm.core.bookings)
``MRTM_CONTENT``                               content changes, and what each guide has
"""
from __future__ import annotations

import re

TEAM_PREFIX = "MRTM_"
#: The local bus's prefix of a robot whose config names none, and Tank's.
LOCAL_PREFIX = "LOCAL_"
TANK_PREFIX = "TANK_"
ANNOUNCE = "MRTM_ANNOUNCE"
PROBE = "MRTM_PROBE"
COLLAB_PREFIX = "MRTM_COLLAB."
STATUS = "MRTM_GUIDE_STATUS"
COMMAND_PREFIX = "MRTM_GUIDE_CMD."
DIAGNOSTICS = "DIAGNOSTICS"
LOCAL_BOOKINGS = "BOOKINGS"
PRIVACY = "MRTM_PRIVACY"
RECORD = "MRTM_GUIDE_RECORD"
BOOKINGS = "MRTM_BOOKINGS"
ROSTER = "MRTM_ROSTER"
CONTENT = "MRTM_CONTENT"
#: Every channel of any bus.
EVERYTHING = ".*"
#: Every channel of the team bus (not LCM's own LCM_SELF_TEST, say).
TEAM = re.escape(TEAM_PREFIX) + ".*"
#: The channels of the request/reply protocol and the registry on the team bus.
CALLS = (re.escape(TEAM_PREFIX) + r"(REQ|REP|ACK)\..*|" + re.escape(ANNOUNCE) + "|"
         + re.escape(PROBE))


#: The head of each kind of call channel, as ``kind_of_call`` names it.
_CALL_KINDS = {"REQ.": "request", "REP.": "reply", "ACK.": "ack"}


def kind_of_call(prefix: str, channel: str) -> str | None:
    """``request``, ``reply`` or ``ack`` for a call channel of ``prefix``, else None."""
    if not channel.startswith(prefix):
        return None
    tail = channel[len(prefix):]
    return next((kind for head, kind in _CALL_KINDS.items() if tail.startswith(head)), None)


def request(prefix: str, target: str, interface: str, method: str) -> str:
    return f"{prefix}REQ.{target}.{interface}.{method}"


def reply(prefix: str, caller: str, interface: str, method: str) -> str:
    return f"{prefix}REP.{caller}.{interface}.{method}"


def ack(prefix: str, caller: str) -> str:
    return f"{prefix}ACK.{caller}"


def addressee(channel: str) -> str | None:
    """The robot a call channel of the team bus is addressed to (a request's target, a
    reply's or an ack's caller), None for any other channel: what only that robot reads."""
    if not channel.startswith(TEAM_PREFIX) or kind_of_call(TEAM_PREFIX, channel) is None:
        return None
    robot = channel[len(TEAM_PREFIX) + 4:].partition(".")[0]
    return robot or None


def requests_to(prefix: str, robot: str) -> str:
    """Regex of every request channel addressed to ``robot`` (any tail: a request for an
    unknown method is answered too)."""
    return re.escape(f"{prefix}REQ.{robot}.") + r".+"


def request_method(prefix: str, robot: str, channel: str) -> tuple[str, str] | None:
    """``(Interface, method)`` named by a request channel to ``robot``, or None when its
    tail is not of that form."""
    head = f"{prefix}REQ.{robot}."
    if not channel.startswith(head):
        return None
    iface, dot, meth = channel[len(head):].partition(".")
    if not dot or not iface or not meth or "." in meth:
        return None
    return iface, meth


def replies_to(prefix: str, robot: str) -> str:
    return re.escape(f"{prefix}REP.{robot}.") + r"[A-Za-z]+\.[A-Za-z0-9]+"


def acks_to(prefix: str, robot: str) -> str:
    return re.escape(ack(prefix, robot))


def collab(robot: str) -> str:
    """The exchange channel of guide ``robot``."""
    return COLLAB_PREFIX + robot


def command(robot: str) -> str:
    """The operator-command channel of guide ``robot``."""
    return COMMAND_PREFIX + robot


def diagnostics(prefix: str) -> str:
    return prefix + DIAGNOSTICS


def bookings(prefix: str) -> str:
    """A robot's bookings table on its local bus (the team bus has BOOKINGS)."""
    return prefix + LOCAL_BOOKINGS


def exactly(channel: str) -> str:
    """The subscription pattern of one channel."""
    return re.escape(channel)
