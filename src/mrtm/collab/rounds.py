"""Exchange rounds: a guide asks one or several guides for their context and decides once.

``start(peers, mode)`` sends a ContextRequest to each; a Context counts only as the answer to
its own outstanding request (its ``rid``, from the guide asked, in the mode asked), once. The
round decides when every guide asked has answered, or at ``timeout`` over those that did
(none: no decision). The decision matches over every guide that answered
(``mrtm.collab.matching.choose_moves``):

* GIVE (A): this guide is the owner; each of its participants goes to the guide where it
  gains most, if any; the moves are offered (Give).
* TAKE (B): this guide may take; for each owner that answered, its participants are matched
  over every guide in the round (this one included, with what it takes from the owners
  before) and this guide asks for those whose best guide it is (Take).

A participant that arrived at its guide by a hand-over and has heard nothing there since is
not moved again when the guide's config says ``settle_in`` (the owner keeps it out of its
moves, and refuses a Take of it): a participant is passed on at most once more than the
times it heard something new, never back and forth on old information.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from mrtm.collab.matching import GuideView, choose_moves
from mrtm.collab.messages import GIVE, Context, ContextRequest

__all__ = ["Rounds"]


@dataclass
class _Round:
    mode: str
    deadline: float
    asked: dict = field(default_factory=dict)      # rid -> peer
    answers: dict = field(default_factory=dict)    # peer -> Context


class Rounds:
    """The outstanding rounds of ``guide`` (a mrtm.collab.protocol.Guide)."""

    def __init__(self, guide):
        self.guide = guide
        self._rounds: list[_Round] = []

    def busy(self) -> bool:
        return bool(self._rounds)

    def start(self, peers: tuple[str, ...], mode: str) -> None:
        g = self.guide
        rnd = _Round(mode, g._clock() + g.config.timeout)
        for peer in dict.fromkeys(p for p in peers if p != g.robot):
            rid = g._tid()
            rnd.asked[rid] = peer
            g._post(ContextRequest, peer, mode=mode, rid=rid)
        if rnd.asked:
            self._rounds.append(rnd)

    def answer(self, msg: Context) -> None:
        for rnd in self._rounds:
            if rnd.asked.get(msg.rid) == msg.sender and msg.mode == rnd.mode:
                del rnd.asked[msg.rid]
                rnd.answers[msg.sender] = msg
                if not rnd.asked:
                    self._decide(rnd)
                return

    def tick(self, now: float) -> None:
        for rnd in [r for r in self._rounds if now >= r.deadline]:
            rnd.asked.clear()
            self._decide(rnd)

    def forget_peer(self, peer: str) -> None:
        """A dead guide will not answer: its requests end (the round may decide)."""
        for rnd in list(self._rounds):
            for rid in [r for r, p in rnd.asked.items() if p == peer]:
                del rnd.asked[rid]
            rnd.answers.pop(peer, None)
            if not rnd.asked:
                self._decide(rnd)

    # -- the decision ---------------------------------------------------------------
    def _decide(self, rnd: _Round) -> None:
        self._rounds.remove(rnd)
        if not rnd.answers:
            return
        g, cfg = self.guide, self.guide.config
        ctx = g._context
        answers = sorted(rnd.answers.items())
        views = {peer: ctx.view(peer, tuple(p for p, _ in m.holdings)) for peer, m in answers}
        kw = dict(transfer_cost=cfg.transfer_cost, keep_one=cfg.keep_one,
                  detail_threshold=cfg.detail_threshold)
        if rnd.mode == GIVE:          # A.2: I am the owner
            members = g.roster.members()
            stay = frozenset(p for p in members if not g._settled(p))
            for pid, peer in choose_moves(cfg.strategy, ctx.view(g.robot, members),
                                          list(views.values()), ctx.contents, stay=stay,
                                          **kw):
                if g._free(pid):
                    g._offer(pid, peer, rnd.answers[peer].sender_inc)
            return
        me = ctx.view(g.robot, g.roster.members())       # B.2: I may take
        for owner, msg in answers:
            epochs = dict(msg.holdings)
            others = [v for p, v in views.items() if p != owner]
            theirs = views[owner]
            for pid, to in choose_moves(cfg.strategy, theirs, [me, *others], ctx.contents,
                                        **kw):
                if to != g.robot or g._key(pid) > (epochs[pid], owner, msg.sender_inc):
                    continue
                g._ask_take(owner, pid, epochs[pid])
                me = GuideView(me.robot, me.topics, me.group + tuple(
                    p for p in theirs.group if p.id == pid))
