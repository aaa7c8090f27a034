"""The participant exchange between any number of guides (paper §5.3.1-5.3.2) as a
message-driven state machine: no threads, no transport, an injected clock and ``send``.

Sequences (the owner holds the participant, the peer may receive it)::

    A, giving:   owner -ContextRequest(GIVE)-> peer -Context(GIVE)-> owner decides
                 owner -Give(pid, epoch, delta)-> peer -Accept-> owner commits
                 owner -Commit(pid, epoch+1)-> peer adds -Ack-> owner forgets the transfer
    B, taking:   peer -ContextRequest(TAKE)-> owner -Context(TAKE, delta)-> peer decides
                 peer -Take(pid, epoch)-> owner commits -Commit(pid, epoch+1)-> peer adds -Ack->

The paper's B lets the peer add before the owner deletes; here the owner always deletes
first (it commits), so that two guides never guide one person. A round may ask several
guides at once (``start(peers, mode)``); it decides once over every guide that answered
(mrtm.collab.rounds).

**Group membership.** Every participant has an ownership *epoch*. A guide's roster holds a
record per participant: ``HELD`` at epoch e (it is in my group), ``GIVEN`` to peer
incarnation Q at epoch e (I committed it to Q) or ``LEFT`` at e. The participant belongs to
the guide named by the record with the highest epoch (:func:`owner_of`).

**What every guide knows.** Each guide keeps a ledger (mrtm.collab.ledger): per participant,
the highest key (epoch, holder) it knows, from its records, beats, offers and commits; beats
carry it to every live guide (mrtm.collab.team). Keys order facts: the higher epoch, then
(only after a partition can two facts share an epoch) the holder's id.

**Invariant.** For every participant, at every instant: (1) the records at the highest epoch,
over the live guides and the dead incarnations a live guide still listens to, all name the
same guide incarnation, and it is alive, or dead until its group is re-homed; (2) at most
one live guide has it HELD; (3) once no hand-over is in flight, exactly one live guide has it
HELD. An admission counts once it is *confirmed*: every live peer has acknowledged the ledger
version that holds it (``confirmed``); until then only this guide knows the visitor, and
nobody should be told they were admitted.

**Why it holds.** A new epoch is made by one guide in one step: the holder committing
(HELD e -> GIVEN(Q, e+1), the Commit only carries it), or a survivor re-homing (below), so
two records at one epoch name the same guide. The receiver adds only on a Commit whose key
is above every key it knows, that answers its own Take or Accept, for its current
incarnation; so duplicated, reordered or stale messages change nothing, and it acknowledges
every Commit that answers its own Take or Accept (forgetting a visitor keeps an Accept its
live owner may still commit; any other Commit is refused, unacked). Before the commit
nothing changes ownership: a Give without Accept before ``timeout`` is abandoned and the
owner keeps the participant; a Take is honoured only for the epoch it names. After the commit the owner resends Commit until Ack; it never rolls
back. A Context leads to a decision only when it answers an outstanding request, once; with
``keep_one`` the owner never commits its last member. A guide refuses a Give of a
participant whose language it does not speak (the matching already sends none, unless the
owner did not know its languages yet).

**Crashes.** A guide incarnation not heard for ``lease`` seconds, or superseded by a higher
incarnation (a restart comes back empty), is dead: it is *fenced* (nothing it sends is taken
in again) and announced in every beat. Re-homing waits until every death this guide knows
is *flushed*: every live peer has announced it, in a beat sent after fencing it that carries
what that peer knew. By then no live guide will take a late Commit of the dead, and every
fact any live guide had of its participants is in this ledger, as it is in every other that
got the same announcements. Each participant whose highest key names a dead incarnation is
then taken in at epoch + 1 by exactly one survivor, the dead holder's successor (a rule of
robot ids every guide computes alike, mrtm.collab.peers): above every epoch a live guide
knows; the dead one's own records no longer count, since every live guide has fenced it. If
the successor dies before its beats spread this, the next one does the same.

Assumed: the lease is a perfect failure detector (a live guide is heard within a lease),
guides know one another (each meets every guide it hears of), and a message arrives within a
lease of being sent or not at all (the signed team bus drops older ones). A partition longer
than the lease breaks the first: each side takes the other for dead and re-homes its group;
on healing the higher keys win (mrtm.collab.team) and every participant is in one group
again.
"""
from __future__ import annotations

import logging
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol

from mrtm.collab.ledger import LEFT, Ledger
from mrtm.collab.matching import DEFAULT_STRATEGY, GuideView, strategy
from mrtm.collab.messages import (GIVE, TAKE, Accept, Ack, Beat, Commit, Context,
                                  ContextRequest, Give, Message, Refuse, Take)
from mrtm.collab.peers import Peers
from mrtm.collab.roster import HELD, Roster
from mrtm.collab.rounds import Rounds
from mrtm.collab.team import TeamMember
from mrtm.core.errors import BadArguments
from mrtm.planner import DETAIL_THRESHOLD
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
    #: a participant handed over stays until it has heard something new (no ping-pong)
    settle_in: bool = True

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
    return None if owner == LEFT else owner


class Guide(TeamMember):
    """One guide incarnation's side of the exchange. Feed it ``handle(msg)`` and call
    ``tick()`` often; it calls ``send(msg)`` and reads time from ``clock()``."""

    def __init__(self, robot: str, send: Callable[[Message], None],
                 clock: Callable[[], float], context: ContextProvider,
                 config: GuideConfig = GuideConfig(), incarnation: int = 1):
        self.robot = robot
        self.inc = incarnation
        self.roster = Roster(robot, incarnation)
        self.config = config
        self.ledger = Ledger()
        self.peers = Peers(robot, incarnation)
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
        self._rounds = Rounds(self)
        self._pending: dict[str, int] = {}     # admitted, not yet confirmed: pid -> version
        self._arrived: dict[str, int] = {}     # settle_in: handed over -> items heard then
        self._serial = 0
        self._next_beat = clock()
        self.log: deque[str] = deque(maxlen=LOG_LENGTH)        # the latest roster changes
        self.received = 0               # participants taken in from others (or re-homed)
        self.fenced_drops = 0           # messages of dead incarnations dropped
        self._told_dead: dict[tuple[str, int], float] = {}   # ... and when told so

    # -- public ---------------------------------------------------------------------
    def admit(self, pid: str) -> None:
        """A new visitor joins this guide's group (from the receptionist), epoch 1; it is
        confirmed (``confirmed``) once every live peer knows it. One who left the tour
        (a returning visitor, known again by their return code) joins again above the
        epoch of their departure, which every guide's ledger then gives way to."""
        rec, key = self.roster.record(pid), self.ledger.get(pid)
        if (rec is not None and rec.state == HELD) or \
                (key is not None and tuple(key[1:]) != LEFT):
            raise BadArguments(f"{pid} is already known; it moves only by hand-over")
        epoch = 1 + max(key[0] if key is not None else 0, rec.epoch if rec is not None else 0)
        self._hold(pid, epoch, handed=False)
        self._pending[pid] = self.ledger.changed(pid)
        self._confirm()
        if pid in self._pending:        # tell the peers now: confirmed in a round trip
            for name, _ in self.peers.live():
                self._send(self._beat(name))

    def confirmed(self, pid: str) -> bool:
        """Whether an admission of this guide's would survive its death: every live peer
        (met or heard) has acknowledged it, or it was handed over. A guide that never knew
        another confirms at once (there is nobody to tell); one whose peers are all held
        dead confirms nothing until one is back."""
        return pid not in self._pending

    def pending(self) -> tuple[str, ...]:
        """The admissions not confirmed yet."""
        return tuple(sorted(self._pending))

    def dismiss(self, pid: str) -> bool:
        """The participant leaves the tour; False while it is in a hand-over or not held.
        The departure travels in the beats like any other fact."""
        if not self._free(pid):
            return False
        epoch = self.roster.epoch(pid) + 1
        self.roster._leave(pid, epoch)
        self._believe(pid, (epoch, *LEFT))
        self.log.append(f"left {pid} {epoch}")
        return True

    def forget(self, pid: str) -> bool:
        """Drop what this guide keeps of a participant it no longer holds (its tombstone,
        answered requests, and its ledger entry unless that names a live peer, which it
        would re-home were the peer to die; an Accept that peer may still commit stays
        answerable): False while held or in a hand-over it started."""
        rec = self.roster.record(pid)
        if (rec is not None and rec.state == HELD) or any(
                o.pid == pid for o in self._out.values()) or any(
                t.pid == pid for t, _, _ in self._takes.values()):
            return False
        self.roster._forget(pid)
        self._arrived.pop(pid, None)
        epoch, robot, inc = self.ledger.get(pid) or (0, "", 0)
        live = robot not in ("", self.robot) and robot in self.peers \
            and not self.peers.is_dead(robot, inc)
        if not live:
            self.ledger.forget(pid)
        # an Accept of ours its live owner may still answer with a Commit stays promised
        for tid in [t for t, (peer, p, e) in self._promised.items()
                    if p == pid and not (live and (peer, e) == (robot, epoch))]:
            del self._promised[tid]
        for tid in [t for t, a in self._accepted.items() if a.pid == pid
                    and t not in self._promised]:
            del self._accepted[tid]
        return True

    def learn(self, peer: str, inc: int, holdings) -> None:
        """Seed what a peer holds, as a Beat from it would (for start-up)."""
        self._heard(peer, inc)
        self._note_holdings(peer, inc, holdings)

    def meet(self, peer: str) -> None:
        """Greet a guide found in the registry (e.g. after a restart): a Beat to it. Until
        it is heard (within a lease, or it is forgotten) it counts as a live peer, so
        admissions wait for its word."""
        if peer != self.robot and peer not in self.peers:
            self.peers.add(peer, 0, self._clock())
        self._send(self._beat(peer))

    def start(self, peers, mode: str) -> None:
        """Begin an exchange with ``peers`` (one robot id or several): GIVE (A, I may give)
        or TAKE (B, I may take); one decision over every guide that answers."""
        if mode not in (GIVE, TAKE):
            raise BadArguments(f"mode {mode!r} is neither {GIVE!r} nor {TAKE!r}")
        self._rounds.start((peers,) if isinstance(peers, str) else tuple(peers), mode)

    def busy(self) -> bool:
        """True while a hand-over or a request is in flight."""
        return bool(self._out or self._takes or self._rounds.busy())

    def handle(self, msg: Message) -> None:
        """Process one received message (ignored unless it is for this incarnation)."""
        if msg.to != self.robot or msg.to_inc not in (0, self.inc) or msg.sender == self.robot:
            return
        if isinstance(msg, Beat) and (self.robot, self.inc) in msg.dead:
            self._reincarnate(msg.sender)
        if self.peers.is_dead(msg.sender, msg.sender_inc) and not self._healed(msg):
            self.fenced_drops += 1
            self._tell_dead(msg.sender, msg.sender_inc)
            return
        self._heard(msg.sender, msg.sender_inc)
        if isinstance(msg, Beat) and msg.acked_inc not in (0, self.inc):
            # its sender has not heard of this incarnation yet: its own group counts, not
            # what it relays nor its acknowledgements (they are another incarnation's)
            self._note_holdings(msg.sender, msg.sender_inc, msg.holdings)
        elif msg.to_inc != 0 or isinstance(msg, (Beat, ContextRequest)):
            handler = getattr(self, "_on_" + type(msg).__name__.lower(), None)
            if handler is not None:
                handler(msg)
        if isinstance(msg, Beat):
            self._settle()

    def tick(self) -> None:
        """Beats, resends, timeouts and lease expiry, as of ``clock()``."""
        now, cfg = self._clock(), self.config
        for name, peer in self.peers.items():
            if peer.alive and now - peer.heard > cfg.lease:
                if not peer.inc:
                    log.info("%s: %s, met, never answered", self.robot, name)
                    self.peers.drop(name)
                    continue
                log.warning("%s: lease of %s#%d expired", self.robot, name, peer.inc)
                self._fence(name, peer.inc)
        self._settle()
        if now >= self._next_beat:
            self._next_beat = now + cfg.beat
            for name, _ in self.peers.items():
                self._send(self._beat(name))
        for out in list(self._out.values()):
            if not out.committed and now >= out.deadline:
                log.info("%s: give %s to %s timed out; keeps it", self.robot, out.pid, out.peer)
                del self._out[out.tid]
            elif now >= out.next_send:
                out.next_send = now + cfg.retry
                self._resend(out)
        self._rounds.tick(now)
        for tid, (take, deadline, nxt) in list(self._takes.items()):
            if now >= deadline:
                del self._takes[tid]
            elif now >= nxt:
                self._takes[tid] = (take, deadline, now + cfg.retry)
                self._send(take)

    def _hold(self, pid: str, epoch: int, handed: bool = True) -> None:
        self.roster._hold(pid, epoch)
        self._believe(pid, (epoch, self.robot, self.inc))
        handed = handed and epoch > 1           # not an admission (a return's is above 1)
        self.received += handed
        if handed and self.config.settle_in:
            self._arrived[pid] = self._heard_count(pid)
        self.log.append(f"hold {pid} {epoch}")

    def _heard_count(self, pid: str) -> int:
        try:
            return len(self._context.view(self.robot, (pid,)).group[0].knowledge)
        except Exception:           # noqa: BLE001 - its data has not reached us: no hold
            return -1

    def _settled(self, pid: str) -> bool:
        """May be passed on: not handed over here, or has heard something since."""
        if pid not in self._arrived:
            return True
        if self._heard_count(pid) > self._arrived[pid]:
            del self._arrived[pid]
            return True
        return False

    # -- sending --------------------------------------------------------------------
    def _post(self, cls, to: str, **fields) -> Message:
        peer = self.peers.get(to)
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
        self._believe(out.pid, (out.epoch + 1, out.peer, out.peer_inc))
        self._arrived.pop(out.pid, None)
        self.log.append(f"give {out.pid} {out.peer}")
        self._resend(out)

    # -- handlers -------------------------------------------------------------------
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
        self._rounds.answer(msg)

    def _offer(self, pid: str, peer: str, peer_inc: int) -> None:
        now = self._clock()
        out = _Out(self._tid(), pid, peer, peer_inc, self.roster.epoch(pid), False,
                   now + self.config.timeout, now + self.config.retry,
                   self._context.export(peer, (pid,)))
        self._out[out.tid] = out
        self._resend(out)

    def _ask_take(self, owner: str, pid: str, epoch: int) -> None:
        now, cfg = self._clock(), self.config
        take = self._post(Take, owner, tid=self._tid(), pid=pid, epoch=epoch)
        self._takes[take.tid] = (take, now + cfg.timeout, now + cfg.retry)
        self._promised[take.tid] = (owner, pid, epoch)

    def _on_give(self, msg: Give) -> None:
        self._believe(msg.pid, (msg.epoch, msg.sender, msg.sender_inc))
        if msg.tid in self._accepted:
            self._send(self._accepted[msg.tid])
            return
        if (msg.epoch, msg.sender, msg.sender_inc) < self._key(msg.pid):
            self._post(Refuse, msg.sender, tid=msg.tid, pid=msg.pid, reason="stale")
            return
        if msg.delta:
            self._context.import_(msg.sender, msg.delta)
        if not self._speaks_to(msg.pid):
            self._post(Refuse, msg.sender, tid=msg.tid, pid=msg.pid, reason="language")
            return
        self._accepted[msg.tid] = self._post(Accept, msg.sender, tid=msg.tid, pid=msg.pid,
                                             epoch=msg.epoch)
        self._promised[msg.tid] = (msg.sender, msg.pid, msg.epoch)

    def _speaks_to(self, pid: str) -> bool:
        """Whether this guide speaks the language of ``pid`` (as its data says: an owner
        that did not know this guide's languages yet may offer one it cannot guide)."""
        try:
            view = self._context.view(self.robot, (pid,))
        except Exception:           # noqa: BLE001 - its data has not reached us: as asked
            return True
        return all(view.speaks_to(p) for p in view.group)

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
        if not self._settled(msg.pid):
            self._post(Refuse, msg.sender, tid=msg.tid, pid=msg.pid, reason="just arrived")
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
        if (msg.epoch, self.robot, self.inc) > self._key(msg.pid):
            self._hold(msg.pid, msg.epoch)
        self._post(Ack, msg.sender, tid=msg.tid, pid=msg.pid, epoch=msg.epoch)

    def _on_ack(self, msg: Ack) -> None:
        out = self._out.get(msg.tid)
        if out is not None and out.committed and (out.peer, out.peer_inc) == (
                msg.sender, msg.sender_inc):
            del self._out[msg.tid]
