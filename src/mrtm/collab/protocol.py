"""The participant exchange between guides (paper §5.3.1-5.3.2) as a message-driven state
machine: no threads, no transport, an injected clock and ``send`` function.

Sequences (the owner holds the participant, the peer may receive it)::

    A, giving:   owner -ContextRequest(GIVE)-> peer -Context(GIVE)-> owner decides
                 owner -Give(pid, epoch, delta)-> peer -Accept-> owner commits
                 owner -Commit(pid, epoch+1)-> peer adds -Ack-> owner forgets the transfer
    B, taking:   peer -ContextRequest(TAKE)-> owner -Context(TAKE, delta)-> peer decides
                 peer -Take(pid, epoch)-> owner commits -Commit(pid, epoch+1)-> peer adds -Ack->

The paper's B lets the peer add before the owner deletes; here the owner always deletes
first (it commits), so that two guides never guide one person.

**Group membership.** Every participant has an ownership *epoch*. A guide's roster holds a
record per participant: ``HELD`` at epoch e (it is in my group), or ``GIVEN`` to peer
incarnation Q at epoch e (I committed it to Q). The participant belongs to the guide named
by the record with the highest epoch over all guides (:func:`owner_of`).

**Invariant.** For every participant, at every instant: (1) the records at the highest
epoch all name the same guide incarnation, and it is alive, or dead for less than a lease;
(2) at most one live guide has it HELD; (3) once no hand-over is in flight, exactly one
live guide has it HELD.

**Why it holds.** A new epoch is made by one guide in one step: the holder committing
(HELD e -> GIVEN(Q, e+1), the Commit only carries it), or a survivor re-homing (below), so
two records at one epoch name the same guide. The receiver adds only on a Commit whose epoch
is above every epoch it knows, for its current incarnation; so duplicated, reordered or
stale messages change nothing, and it acknowledges every Commit it has seen. Before the
commit nothing changes ownership: a Give without Accept before ``timeout`` is abandoned and
the owner simply keeps the participant; a Take is honoured only for the epoch it names.
After the commit the owner resends Commit until Ack; it never rolls back. A Context leads
to a decision only when it answers an outstanding request (``rid``), once; with
``keep_one`` the owner never commits its last member.

**Re-homing (crashes).** Every guide beats every ``beat`` seconds with its holdings. A
guide incarnation not heard for ``lease`` seconds, or superseded by a higher incarnation
(a restart comes back empty), is dead: the survivor takes into its group, at epoch + 1,
every participant it last knew held by it, including those it committed to it and those it
was offered by it. Safety assumes the lease is a perfect failure detector (a live guide
is heard within a lease); a guide that learns its epoch is superseded drops the
participant. Argued and tested for two guides; with more, two survivors could re-home the
same one. A participant admitted by a guide that dies before its next beat is known to
nobody else and is not re-homed.
"""
from __future__ import annotations

import logging
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Protocol

from mrtm.collab.matching import DEFAULT_STRATEGY, GuideView, choose_transfers, strategy
from mrtm.planner import DETAIL_THRESHOLD
from mrtm.collab.messages import (GIVE, TAKE, Accept, Ack, Beat, Commit, Context,
                                  ContextRequest, Give, Message, Refuse, Take)
from mrtm.collab.roster import HELD, Roster
from mrtm.core.errors import BadArguments
from mrtm.semantic.concepts import Content

__all__ = ["ContextProvider", "Guide", "GuideConfig", "owner_of"]

log = logging.getLogger(__name__)

#: How many of the latest roster changes ``Guide.log`` keeps (for tests and debugging).
LOG_LENGTH = 1000


class ContextProvider(Protocol):
    """What the protocol needs of the knowledge base."""

    contents: Mapping[str, Content]

    def export(self, peer: str, participants: tuple[str, ...]) -> bytes:
        """The delta ``peer`` lacks about these participants and this guide's tours."""

    def import_(self, peer: str, data: bytes) -> None:
        """Take in a delta received from ``peer``."""

    def view(self, robot: str, members: tuple[str, ...]) -> GuideView:
        """The matching view of ``robot`` with these participants as its group."""


@dataclass(frozen=True)
class GuideConfig:
    """Timing (seconds) and matching settings of a guide."""
    strategy: str = DEFAULT_STRATEGY
    transfer_cost: float = 0.0
    keep_one: bool = True
    detail_threshold: float = DETAIL_THRESHOLD   # the planner's, for others_knowledge
    timeout: float = 5.0      # a Give or Take not answered by then is abandoned
    retry: float = 1.0        # resend interval of Give, Take, Commit
    beat: float = 1.0         # heartbeat interval
    lease: float = 10.0       # silence after which a peer incarnation is dead

    def __post_init__(self):
        strategy(self.strategy)             # BadArguments naming the known ones
        if not (self.retry > 0 and 0 < self.beat < self.lease and self.timeout > 0):
            raise BadArguments(f"bad timing {self}")


@dataclass
class _Out:
    """A hand-over this guide started as the owner."""
    tid: str
    pid: str
    peer: str
    peer_inc: int
    epoch: int              # the epoch offered; the commit makes epoch + 1
    committed: bool
    deadline: float
    next_send: float
    delta: bytes = b""


@dataclass
class _Peer:
    inc: int
    heard: float
    dead: set = field(default_factory=set)   # dead incarnations already re-homed


def owner_of(pid: str, rosters) -> tuple[str, int] | None:
    """The guide incarnation ``(robot, inc)`` that a participant belongs to: the one named
    by the records with the highest epoch over ``rosters`` (None once it left the tour);
    ValueError if they disagree."""
    best, names = 0, set()
    for roster in rosters:
        rec = roster.record(pid)
        if rec is None or rec.epoch < best:
            continue
        if rec.epoch > best:
            best, names = rec.epoch, set()
        names.add((rec.holder, rec.holder_inc))
    if len(names) > 1:
        raise ValueError(f"{pid}: records at epoch {best} name {sorted(names)}")
    owner = next(iter(names)) if names else None
    return None if owner == ("", 0) else owner      # ("", 0): the participant left


class Guide:
    """One guide incarnation's side of the exchange. Feed it ``handle(msg)`` and call
    ``tick()`` often; it calls ``send(msg)`` and reads time from ``clock()``."""

    def __init__(self, robot: str, send: Callable[[Message], None],
                 clock: Callable[[], float], context: ContextProvider,
                 config: GuideConfig = GuideConfig(), incarnation: int = 1):
        self.robot = robot
        self.inc = incarnation
        self.roster = Roster(robot, incarnation)
        self.config = config
        self._send = send
        self._clock = clock
        self._context = context
        self._out: dict[str, _Out] = {}
        self._takes: dict[str, tuple[Take, float, float]] = {}   # tid -> (msg, deadline, next)
        self._accepted: dict[str, Accept] = {}
        # tid -> (peer, pid, epoch) of every Take and Accept sent: a Commit is taken only
        # from the guide asked or accepted, for that participant and the next epoch
        self._promised: dict[str, tuple[str, str, int]] = {}
        self.unsolicited = 0                                     # Commits refused so far
        self._asked: dict[str, tuple[str, str, float]] = {}      # rid -> (peer, mode, deadline)
        self._belief: dict[str, tuple[int, str, int]] = {}       # pid -> (epoch, robot, inc)
        self._peers: dict[str, _Peer] = {}
        self._serial = 0
        self._next_beat = clock()
        self.log: deque[str] = deque(maxlen=LOG_LENGTH)        # the latest roster changes
        self.received = 0               # participants taken in from others (or re-homed)

    # -- public ---------------------------------------------------------------------
    def admit(self, pid: str) -> None:
        """A new visitor joins this guide's group (from the receptionist), epoch 1."""
        if self.roster.record(pid) is not None or pid in self._belief:
            raise BadArguments(f"{pid} is already known; it moves only by hand-over")
        self._hold(pid, 1)

    def dismiss(self, pid: str) -> bool:
        """The participant leaves the tour; False while it is in a hand-over or not held.
        (A peer that still believes this guide holds it would re-home it, were this guide
        to die before the peer heard a later epoch: a departed visitor, not a lost one.)"""
        if not self._free(pid):
            return False
        epoch = self.roster.epoch(pid) + 1
        self.roster._leave(pid, epoch)
        self._believe(pid, epoch, "", 0)
        self.log.append(f"left {pid} {epoch}")
        return True

    def forget(self, pid: str) -> bool:
        """Drop what this guide keeps of a participant it no longer holds (its tombstone,
        answered requests, and its belief unless that names a live peer, which it would
        re-home were the peer to die): False while held or in a hand-over."""
        rec = self.roster.record(pid)
        if (rec is not None and rec.state == HELD) or any(
                o.pid == pid for o in self._out.values()) or any(
                t.pid == pid for t, _, _ in self._takes.values()):
            return False
        self.roster._forget(pid)
        _, robot, inc = self._belief.get(pid, (0, "", 0))
        peer = self._peers.get(robot)
        if peer is None or robot == self.robot or inc in peer.dead or inc < peer.inc:
            self._belief.pop(pid, None)
        for tid in [t for t, (_, p, _) in self._promised.items() if p == pid]:
            del self._promised[tid]
        for tid in [t for t, a in self._accepted.items() if a.pid == pid]:
            del self._accepted[tid]
        return True

    def learn(self, peer: str, inc: int, holdings) -> None:
        """Seed what a peer holds, as a Beat from it would (for start-up)."""
        self._heard(peer, inc)
        self._note_holdings(peer, inc, holdings)

    def meet(self, peer: str) -> None:
        """Greet a guide found in the registry (e.g. after a restart): a Beat to it."""
        self._send(Beat(self.robot, self.inc, peer, 0, self.roster.holdings()))

    def start(self, peer: str, mode: str) -> None:
        """Begin an exchange with ``peer``: GIVE (A, I may give) or TAKE (B, I may take)."""
        if mode not in (GIVE, TAKE):
            raise BadArguments(f"mode {mode!r} is neither {GIVE!r} nor {TAKE!r}")
        rid = self._tid()
        self._asked[rid] = (peer, mode, self._clock() + self.config.timeout)
        self._post(ContextRequest, peer, mode=mode, rid=rid)

    def busy(self) -> bool:
        """True while a hand-over or a request is in flight."""
        return bool(self._out or self._takes or self._asked)

    def handle(self, msg: Message) -> None:
        """Process one received message (ignored unless it is for this incarnation)."""
        if msg.to != self.robot or msg.to_inc not in (0, self.inc) or msg.sender == self.robot:
            return
        if not self._heard(msg.sender, msg.sender_inc):
            return
        if msg.to_inc == 0 and not isinstance(msg, (Beat, ContextRequest)):
            return
        handler = getattr(self, "_on_" + type(msg).__name__.lower(), None)
        if handler is not None:
            handler(msg)

    def tick(self) -> None:
        """Beats, resends, timeouts and lease expiry, as of ``clock()``."""
        now, cfg = self._clock(), self.config
        for name, peer in list(self._peers.items()):
            if now - peer.heard > cfg.lease and peer.inc not in peer.dead:
                log.warning("%s: lease of %s#%d expired", self.robot, name, peer.inc)
                self._rehome(name, peer.inc)
        if now >= self._next_beat:
            self._next_beat = now + cfg.beat
            for name, peer in self._peers.items():
                self._send(Beat(self.robot, self.inc, name, 0, self.roster.holdings()))
        for out in list(self._out.values()):
            if not out.committed and now >= out.deadline:
                log.info("%s: give %s to %s timed out; keeps it", self.robot, out.pid, out.peer)
                del self._out[out.tid]
            elif now >= out.next_send:
                out.next_send = now + cfg.retry
                self._resend(out)
        self._asked = {r: a for r, a in self._asked.items() if now < a[2]}
        for tid, (take, deadline, nxt) in list(self._takes.items()):
            if now >= deadline:
                del self._takes[tid]
            elif now >= nxt:
                self._takes[tid] = (take, deadline, now + cfg.retry)
                self._send(take)

    # -- peers and beliefs ----------------------------------------------------------
    def _heard(self, name: str, inc: int) -> bool:
        """Note a message from ``name#inc``; False if that incarnation is stale."""
        now = self._clock()
        peer = self._peers.get(name)
        if peer is None:
            self._peers[name] = _Peer(inc, now)
            return True
        if inc < peer.inc:
            return False
        if inc in peer.dead:
            # heard again after a partition longer than the lease: alive after all. Both
            # sides re-homed the other's group at a higher epoch; the beats now exchanged
            # make each drop what the other holds at a higher epoch, so the duplicates
            # the partition made resolve to one group each.
            log.warning("%s: %s#%d is back after its lease ran out", self.robot, name, inc)
            peer.dead.discard(inc)
        if inc > peer.inc:
            old = peer.inc
            peer.inc = inc
            if old not in peer.dead:
                log.warning("%s: %s restarted (%d -> %d)", self.robot, name, old, inc)
                self._rehome(name, old)
        peer.heard = now
        return True

    def _believe(self, pid: str, epoch: int, robot: str, inc: int) -> None:
        if epoch > self._belief.get(pid, (0,))[0]:
            self._belief[pid] = (epoch, robot, inc)

    def _known_epoch(self, pid: str) -> int:
        return max(self.roster.epoch(pid), self._belief.get(pid, (0,))[0])

    def _note_holdings(self, peer: str, inc: int, holdings) -> None:
        for pid, epoch in holdings:
            self._believe(pid, epoch, peer, inc)
            rec = self.roster.record(pid)
            if rec is not None and rec.state == HELD and rec.epoch < epoch:
                log.warning("%s: %s is %s's at epoch %d > %d; drops it",
                            self.robot, pid, peer, epoch, rec.epoch)
                self.roster._give(pid, epoch, peer, inc)

    def _rehome(self, name: str, inc: int) -> None:
        """Take in every participant last known held by the dead ``name#inc``."""
        self._peers[name].dead.add(inc)
        for tid in [t for t, o in self._out.items() if (o.peer, o.peer_inc) == (name, inc)]:
            del self._out[tid]
        self._takes = {t: v for t, v in self._takes.items() if v[0].to_inc != inc
                       or v[0].to != name}
        for pid in sorted(set(self._belief) | set(self.roster.records())):
            rec = self.roster.record(pid)
            mine = (rec.epoch, rec.holder, rec.holder_inc) if rec else (0, "", 0)
            epoch, robot, rinc = max(mine, self._belief.get(pid, (0, "", 0)))
            if (robot, rinc) == (name, inc):
                log.warning("%s re-homes %s from dead %s#%d", self.robot, pid, name, inc)
                self._hold(pid, epoch + 1)

    def _hold(self, pid: str, epoch: int) -> None:
        self.roster._hold(pid, epoch)
        self._believe(pid, epoch, self.robot, self.inc)
        self.received += epoch > 1
        self.log.append(f"hold {pid} {epoch}")

    # -- sending --------------------------------------------------------------------
    def _post(self, cls, to: str, **fields) -> Message:
        peer = self._peers.get(to)
        to_inc = peer.inc if peer is not None and cls not in (ContextRequest,) else 0
        msg = cls(self.robot, self.inc, to, to_inc, **fields)
        self._send(msg)
        return msg

    def _tid(self) -> str:
        self._serial += 1
        return f"{self.robot}#{self.inc}:{self._serial}"

    def _free(self, pid: str) -> bool:
        """Held and in no hand-over."""
        return pid in self.roster and all(o.pid != pid for o in self._out.values())

    def _resend(self, out: _Out) -> None:
        if out.committed:
            self._send(Commit(self.robot, self.inc, out.peer, out.peer_inc, out.tid, out.pid,
                              out.epoch + 1))
        else:
            self._send(Give(self.robot, self.inc, out.peer, out.peer_inc, out.tid, out.pid,
                            out.epoch, out.delta))

    def _commit(self, out: _Out) -> None:
        """The hand-over: the participant leaves this group and is the peer's."""
        out.committed = True
        out.next_send = self._clock() + self.config.retry
        self.roster._give(out.pid, out.epoch + 1, out.peer, out.peer_inc)
        self._believe(out.pid, out.epoch + 1, out.peer, out.peer_inc)
        self.log.append(f"give {out.pid} {out.peer}")
        self._resend(out)

    # -- handlers -------------------------------------------------------------------
    def _on_beat(self, msg: Beat) -> None:
        self._note_holdings(msg.sender, msg.sender_inc, msg.holdings)

    def _on_contextrequest(self, msg: ContextRequest) -> None:
        # the requester may give (A): I answer as the peer; it may take (B): as the owner
        mode = GIVE if msg.mode == GIVE else TAKE
        mine = self.roster.members()
        self._post(Context, msg.sender, mode=mode, holdings=self.roster.holdings(),
                   delta=self._context.export(msg.sender, mine if mode == TAKE else ()),
                   rid=msg.rid)

    def _on_context(self, msg: Context) -> None:
        self._note_holdings(msg.sender, msg.sender_inc, msg.holdings)
        if msg.delta:
            self._context.import_(msg.sender, msg.delta)
        asked = self._asked.get(msg.rid)
        if asked is None or asked[:2] != (msg.sender, msg.mode):
            return              # not an answer to an outstanding request: no decision
        del self._asked[msg.rid]
        cfg = self.config
        theirs = self._context.view(msg.sender, tuple(p for p, _ in msg.holdings))
        mine = self._context.view(self.robot, self.roster.members())
        if msg.mode == GIVE:        # A.2: I am the owner, the sender the peer
            chosen = choose_transfers(cfg.strategy, mine, theirs, self._context.contents,
                                      transfer_cost=cfg.transfer_cost, keep_one=cfg.keep_one,
                                      detail_threshold=cfg.detail_threshold)
            for pid in chosen:
                if self._free(pid):
                    self._offer(pid, msg.sender, msg.sender_inc)
        else:                       # B.2: I am the peer, the sender the owner
            chosen = choose_transfers(cfg.strategy, theirs, mine, self._context.contents,
                                      transfer_cost=cfg.transfer_cost, keep_one=cfg.keep_one,
                                      detail_threshold=cfg.detail_threshold)
            epochs = dict(msg.holdings)
            now = self._clock()
            for pid in chosen:
                if self._known_epoch(pid) > epochs[pid]:
                    continue
                take = self._post(Take, msg.sender, tid=self._tid(), pid=pid,
                                  epoch=epochs[pid])
                self._takes[take.tid] = (take, now + cfg.timeout, now + cfg.retry)
                self._promised[take.tid] = (msg.sender, pid, epochs[pid])

    def _offer(self, pid: str, peer: str, peer_inc: int) -> None:
        now = self._clock()
        out = _Out(self._tid(), pid, peer, peer_inc, self.roster.epoch(pid), False,
                   now + self.config.timeout, now + self.config.retry,
                   self._context.export(peer, (pid,)))
        self._out[out.tid] = out
        self._resend(out)

    def _on_give(self, msg: Give) -> None:
        self._believe(msg.pid, msg.epoch, msg.sender, msg.sender_inc)
        if msg.tid in self._accepted:
            self._send(self._accepted[msg.tid])
            return
        if msg.epoch < self._known_epoch(msg.pid):
            self._post(Refuse, msg.sender, tid=msg.tid, pid=msg.pid, reason="stale")
            return
        if msg.delta:
            self._context.import_(msg.sender, msg.delta)
        self._accepted[msg.tid] = self._post(Accept, msg.sender, tid=msg.tid, pid=msg.pid,
                                             epoch=msg.epoch)
        self._promised[msg.tid] = (msg.sender, msg.pid, msg.epoch)

    def _on_accept(self, msg: Accept) -> None:
        out = self._out.get(msg.tid)
        if out is None or out.committed or (out.peer, out.peer_inc) != (msg.sender,
                                                                       msg.sender_inc):
            return
        if not self._free_for(out) or self._clock() >= out.deadline or self._last(out.pid):
            del self._out[out.tid]
            return
        self._commit(out)

    def _last(self, pid: str) -> bool:
        """With keep_one, the owner never commits its last member."""
        return self.config.keep_one and self.roster.members() == (pid,)

    def _free_for(self, out: _Out) -> bool:
        rec = self.roster.record(out.pid)
        return rec is not None and rec.state == HELD and rec.epoch == out.epoch

    def _on_take(self, msg: Take) -> None:
        out = self._out.get(msg.tid)
        if out is not None:
            if out.committed:
                self._resend(out)
            return
        rec = self.roster.record(msg.pid)
        if rec is None or rec.state != HELD or rec.epoch != msg.epoch or not self._free(msg.pid):
            self._post(Refuse, msg.sender, tid=msg.tid, pid=msg.pid, reason="not free")
            return
        if self._last(msg.pid):
            self._post(Refuse, msg.sender, tid=msg.tid, pid=msg.pid, reason="last member")
            return
        out = _Out(msg.tid, msg.pid, msg.sender, msg.sender_inc, rec.epoch, False, 0.0, 0.0)
        self._out[out.tid] = out
        self._commit(out)

    def _on_refuse(self, msg: Refuse) -> None:
        out = self._out.get(msg.tid)
        if out is not None and not out.committed:
            del self._out[msg.tid]
        self._takes.pop(msg.tid, None)

    def _on_commit(self, msg: Commit) -> None:
        if self._promised.get(msg.tid) != (msg.sender, msg.pid, msg.epoch - 1):
            # no Take or Accept of ours asked for this: a guide committing another's
            # participant (it holds no claim to), or a forgery; never taken, not acked
            self.unsolicited += 1
            log.warning("%s: Commit of %s from %s refused: not one this guide asked for",
                        self.robot, msg.pid, msg.sender)
            return
        self._takes.pop(msg.tid, None)
        self._accepted.pop(msg.tid, None)      # a late copy of its Give is refused as stale
        if msg.epoch > self._known_epoch(msg.pid):
            self._hold(msg.pid, msg.epoch)
        self._post(Ack, msg.sender, tid=msg.tid, pid=msg.pid, epoch=msg.epoch)

    def _on_ack(self, msg: Ack) -> None:
        out = self._out.get(msg.tid)
        if out is not None and out.committed and (out.peer, out.peer_inc) == (
                msg.sender, msg.sender_inc):
            del self._out[msg.tid]
