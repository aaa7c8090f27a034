"""Messages of the participant exchange (paper §5.3): frozen value objects.

Every message names its sender and receiver with their *incarnations* (a counter bumped
each time a guide restarts; ``to_inc=0`` means "whichever incarnation is up", allowed only
for requests and beats). Hand-over messages carry a transfer id ``tid`` and the
participant's ownership ``epoch``.
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Message", "Beat", "ContextRequest", "Context", "Give", "Accept", "Refuse",
           "Take", "Commit", "Ack", "GIVE", "TAKE"]

GIVE = "give"   # sequence A: the owner gives participants to the peer
TAKE = "take"   # sequence B: the peer takes participants over from the owner

Holdings = tuple[tuple[str, int], ...]   # (participant id, epoch) of a guide's group
#: (participant id, epoch, holder, holder incarnation): what a guide knows of an owner;
#: holder "" (incarnation 0) means the participant left the tour at that epoch
Entries = tuple[tuple[str, int, str, int], ...]
Incarnations = tuple[tuple[str, int], ...]   # (robot, incarnation)


@dataclass(frozen=True)
class Message:
    sender: str
    sender_inc: int
    to: str
    to_inc: int


@dataclass(frozen=True)
class Beat(Message):
    """Heartbeat with the sender's group; renews its lease at the peers.

    It also carries what the sender knows of the owners (its ledger, mrtm.collab.ledger):
    ``entries`` changed since ``acked`` of its versions reached the receiver, the sender's
    ``version`` now, ``acked``: the version of the receiver's ledger (incarnation
    ``acked_inc``) the sender has taken in, and ``dead``: the incarnations it holds dead."""
    holdings: Holdings = ()
    version: int = 0
    acked: int = 0
    acked_inc: int = 0
    entries: Entries = ()
    dead: Incarnations = ()


@dataclass(frozen=True)
class ContextRequest(Message):
    """Ask ``to`` for its context: ``mode`` GIVE (sender may give) or TAKE (may take)."""
    mode: str = GIVE
    rid: str = ""           # request id, echoed by the Context


@dataclass(frozen=True)
class Context(Message):
    """A guide's context: its group and the knowledge delta the receiver lacks.

    In GIVE (A.1) the would-be receiver sends it to the owner; in TAKE (B.1) the owner
    sends it (with its participants' profiles) to the would-be taker."""
    mode: str = GIVE
    holdings: Holdings = ()
    delta: bytes = b""
    rid: str = ""           # the request answered; only an outstanding one is acted on


@dataclass(frozen=True)
class Give(Message):
    """giveParticipant(userID) (A.3): an offer of ``pid`` held at ``epoch``, with its delta."""
    tid: str = ""
    pid: str = ""
    epoch: int = 0
    delta: bytes = b""


@dataclass(frozen=True)
class Accept(Message):
    """The receiver agrees to take ``pid`` if the owner commits ``tid``."""
    tid: str = ""
    pid: str = ""
    epoch: int = 0


@dataclass(frozen=True)
class Refuse(Message):
    """No to a Give or a Take; ``reason`` is for the log."""
    tid: str = ""
    pid: str = ""
    reason: str = ""


@dataclass(frozen=True)
class Take(Message):
    """takeParticipant(userID) (B.3): the sender asks for ``pid``, seen held at ``epoch``."""
    tid: str = ""
    pid: str = ""
    epoch: int = 0


@dataclass(frozen=True)
class Commit(Message):
    """The hand-over: the owner has deleted ``pid``; it is the receiver's at ``epoch``."""
    tid: str = ""
    pid: str = ""
    epoch: int = 0


@dataclass(frozen=True)
class Ack(Message):
    """The receiver holds ``pid`` at ``epoch`` (or a later state): stop resending Commit."""
    tid: str = ""
    pid: str = ""
    epoch: int = 0
