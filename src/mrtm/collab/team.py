"""What the guides know of one another (mrtm.collab.protocol): beats, the ledger, deaths,
re-homing and confirmed admissions, as the half of ``Guide`` that is not hand-overs.

**Beats.** Every ``beat`` seconds a guide sends each peer its group (holdings), the ledger
entries that peer has not acknowledged (``since`` the version it acked), its ledger version,
the version of the peer's ledger it has taken in, and the deaths it announces. A fact one
guide knows so reaches every live guide; an entry naming the receiver is a relayed Commit,
taken only as the answer to its own Take or Accept. A beat from a peer that has not heard of
this incarnation yet counts for its sender's group only. A beat bringing new entries is
answered at once with a beat (its acknowledgement), and an admission is beaten to every
live peer at once: an admission is confirmed in a round trip, not a beat or two.

**Deaths.** An incarnation not heard for a lease, or superseded by a newer one, is fenced
(nothing it sends counts again) and announced until every live peer announces it too: it is
then *flushed*. Once every death known is flushed, the participants whose highest key names a
dead incarnation are re-homed at epoch + 1 by the dead holder's successor
(mrtm.collab.peers): the one survivor every guide computes alike from the same facts.

**Partitions.** A beat of a fenced incarnation that holds one of this guide's members at a
higher key shows a partition, not a death: the incarnation counts again. A guide that sees
itself announced dead goes on as a new incarnation, its group at the next epoch.
"""
from __future__ import annotations

import dataclasses
import logging

from mrtm.collab.ledger import LEFT, Key
from mrtm.collab.messages import Beat, Message
from mrtm.collab.roster import GIVEN, HELD, Roster
from mrtm.collab.rounds import Rounds

__all__ = ["TeamMember"]

log = logging.getLogger("mrtm.collab.protocol")


class TeamMember:
    """Mixed into ``mrtm.collab.protocol.Guide``: its roster, ledger, peers, clock and
    hand-overs are the guide's."""

    def _heard(self, name: str, inc: int) -> bool:
        """Note a message from ``name#inc`` (not a dead incarnation); a newer incarnation
        supersedes the one known, which is dead. True if the incarnation is new here."""
        now = self._clock()
        peer = self.peers.get(name)
        fresh = peer is None or inc > peer.inc
        if fresh:
            if peer is None:
                peer = self.peers.add(name, inc, now)
            else:
                old = peer.inc
                peer.inc, peer.acked, peer.got = inc, 0, 0
                peer.deaths, peer.announcing = set(), frozenset()
                if old and old not in peer.dead:        # 0: met, not heard before
                    log.warning("%s: %s restarted (%d -> %d)", self.robot, name, old, inc)
                    self._fence(name, old)
        peer.heard = now
        return fresh

    def _healed(self, msg: Message) -> bool:
        """A beat of a fenced incarnation that shows a partition, not a death: it holds one
        of this guide's members at a higher key (a guide that really died cannot have
        re-homed them). The incarnation counts again."""
        if not isinstance(msg, Beat) or msg.sender_inc < self.peers.get(msg.sender).inc:
            return False
        mine = {p: self._key(p) for p in self.roster.members()}
        if not any(p in mine and (e, msg.sender, msg.sender_inc) > mine[p]
                   for p, e in msg.holdings):
            return False
        log.warning("%s: %s#%d is back after its lease ran out", self.robot, msg.sender,
                    msg.sender_inc)
        self.peers.revive(msg.sender, msg.sender_inc)
        return True

    def _tell_dead(self, name: str, inc: int) -> None:
        """The latest incarnation of a robot, fenced, still speaks: a partition, or a late
        message. Tell it it is held dead (at most once a beat), so that, alive, it goes on
        as a new incarnation."""
        now, peer = self._clock(), self.peers.get(name)
        if peer is None or inc != peer.inc or \
                now < self._told_dead.get((name, inc), -1.0) + self.config.beat:
            return                  # superseded by a newer incarnation: gone for good
        self._told_dead[(name, inc)] = now
        beat = self._beat(name)
        self._send(dataclasses.replace(beat, dead=tuple(sorted({*beat.dead, (name, inc)}))))

    def _reincarnate(self, by: str) -> None:
        """A peer holds this incarnation dead (a partition fooled it): its word no longer
        counts there, so this guide goes on as a new incarnation, keeping its group at the
        next epoch (where the peer's side re-homed it too, the holder's id decides)."""
        old, now = self.inc, self._clock()
        log.warning("%s#%d: %s holds it dead; it goes on as incarnation %d", self.robot,
                    old, by, old + 1)
        self.inc = self.peers.inc = old + 1
        self.peers.fenced.setdefault((self.robot, old), now)
        roster, self.roster = self.roster, Roster(self.robot, self.inc)
        for pid, rec in roster.records().items():
            if rec.state == HELD:
                self.roster._hold(pid, rec.epoch + 1)
                self._believe(pid, (rec.epoch + 1, self.robot, self.inc))
            elif rec.holder:
                self.roster._give(pid, rec.epoch, rec.holder, rec.holder_inc)
            else:
                self.roster._leave(pid, rec.epoch)
        self._out.clear()                   # what was committed travels in the ledger
        self._takes.clear()
        self._accepted.clear()
        self._promised.clear()
        self._rounds = Rounds(self)
        for _, peer in self.peers.items():
            peer.acked = 0
        self._pending = {p: self.ledger.changed(p) for p in self._pending}
        self.log.append(f"incarnation {self.inc}")

    def _fence(self, name: str, inc: int) -> None:
        """``name#inc`` is dead: nothing it sends counts again; its hand-overs end."""
        self.peers.fence(name, inc, self._clock())
        # what was committed to it is in the ledger under its name: re-homed with its group
        for tid in [t for t, o in self._out.items() if (o.peer, o.peer_inc) == (name, inc)]:
            del self._out[tid]
        self._takes = {t: v for t, v in self._takes.items()
                       if (v[0].to, v[0].to_inc) != (name, inc)}
        self._rounds.forget_peer(name)

    def _settle(self) -> None:
        """Once every death known is flushed: re-home what the dead held, as successor."""
        self._confirm()
        orphans = [(pid, key) for pid, key in self.ledger.items()
                   if key[1] and self.peers.is_dead(key[1], key[2])]
        for _, (_, robot, inc) in orphans:     # a death known only from a newer incarnation
            if (robot, inc) not in self.peers.fenced:
                self.peers.fence(robot, inc, self._clock())
        if not self.peers.fenced or not self.peers.all_flushed():
            return
        for pid, (epoch, robot, inc) in orphans:
            if self.peers.successor(robot) == self.robot:
                log.warning("%s re-homes %s from dead %s#%d", self.robot, pid, robot, inc)
                self._hold(pid, epoch + 1)
        self.peers.retire()

    def _confirm(self) -> None:
        """Admissions every live peer acknowledged, or handed over, are confirmed; with
        every peer known held dead (crashed, or a partition) none is: nobody would re-home
        the visitor."""
        if not self._pending:
            return
        live = self.peers.live()
        alone = not self.peers.items()          # no other guide ever heard, or met
        for pid, version in list(self._pending.items()):
            rec = self.roster.record(pid)
            if (rec is not None and rec.state == GIVEN) or alone or (
                    live and all(p.acked >= version for _, p in live)):
                del self._pending[pid]

    def _key(self, pid: str) -> Key:
        """The highest key known of ``pid``: the ledger's (which holds every record)."""
        return self.ledger.get(pid) or (0, *LEFT)

    def _believe(self, pid: str, key: Key) -> None:
        self.ledger.learn(pid, key)

    def _note_holdings(self, peer: str, inc: int, holdings) -> None:
        for pid, epoch in holdings:
            self._note(pid, (epoch, peer, inc))

    def _note(self, pid: str, key: Key) -> None:
        """A fact from a peer: believed; a member held at a lower key is dropped."""
        self._believe(pid, key)
        rec = self.roster.record(pid)
        if rec is not None and rec.state == HELD and self._key(pid) > (
                rec.epoch, self.robot, self.inc):
            epoch, robot, inc = self._key(pid)
            log.warning("%s: %s is %s's at epoch %d >= %d; drops it",
                        self.robot, pid, robot or "nobody's", epoch, rec.epoch)
            if robot:
                self.roster._give(pid, epoch, robot, inc)
            else:
                self.roster._leave(pid, epoch)
            self.log.append(f"superseded {pid} {epoch}")

    def _beat(self, name: str) -> Beat:
        peer = self.peers.get(name)
        acked, got, inc = (peer.acked, peer.got, peer.inc) if peer else (0, 0, 0)
        return Beat(self.robot, self.inc, name, 0, self.roster.holdings(),
                    self.ledger.version, got, inc, self.ledger.since(acked),
                    self.peers.announced())

    def _on_beat(self, msg: Beat) -> None:
        peer = self.peers.get(msg.sender)
        self._note_holdings(msg.sender, msg.sender_inc, msg.holdings)
        for pid, epoch, holder, inc in msg.entries:
            if (holder, inc) == (self.robot, self.inc):
                self._relayed_commit(pid, epoch)
            elif holder != self.robot or inc > self.inc:
                self._note(pid, (epoch, holder, inc))
            else:                   # a fact about an older incarnation of this guide
                self._believe(pid, (epoch, holder, inc))
        news = msg.version > peer.got
        peer.got = max(peer.got, msg.version)
        if msg.acked_inc == self.inc:
            peer.acked = max(peer.acked, msg.acked)
        if news and msg.entries:    # acknowledged at once (what its sender waits to confirm)
            self._send(self._beat(msg.sender))
        peer.announcing = frozenset(msg.dead)
        peer.deaths |= peer.announcing
        for robot, inc in msg.dead:   # a death of an incarnation never heard: taken as said
            known = self.peers.get(robot)
            if robot != self.robot and (known is None or known.inc < inc):
                self.peers.fence(robot, inc, self._clock())

    def _relayed_commit(self, pid: str, epoch: int) -> None:
        """A peer's ledger says ``pid`` is this guide's at ``epoch``: the Commit of a Take
        or Accept of ours reached it, not us. Taken as that Commit."""
        if (epoch, self.robot, self.inc) <= self._key(pid):
            return
        tids = [t for t, (_, p, e) in self._promised.items() if (p, e) == (pid, epoch - 1)]
        if not tids:
            self.unsolicited += 1
            log.warning("%s: a ledger gives it %s, which it never asked for", self.robot, pid)
            return
        for tid in tids:
            self._takes.pop(tid, None)
            self._accepted.pop(tid, None)
        self._hold(pid, epoch)

