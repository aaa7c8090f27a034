"""Matching participants to guides (paper §5.3.3): the strategies and the transfer choice.

A strategy is one registered ``Strategy`` (``STRATEGIES``, by name): its name and label, its
scorer, whether a move changes the others' scores, and when the evaluation's simulation
exchanges under it. Matching, the guides' settings, the simulation, the figures and
``mrtm-eval`` all read the registry; ``register`` adds one.

``benefit(strategy, participant, guide, contents)`` scores what ``guide`` can still offer
``participant``, over the topics both share (``participant.interests & guide.topics``):

* ``interests``: the number of those topics.
* ``own_knowledge``: the items (introductions and details alike) of those topics that the
  participant has not heard. What a guide told on its tours counts only through its
  hearers' knowledge (SWRL rule 2): the planner tells an item again to any interested
  participant who has not heard it (docs/scenario.md, R(t)).
* ``own_knowledge_paper``: own knowledge as the paper words it (§5.3.3: "remove from the
  matching interests topics and content known by the three parties ... content already
  covered by the robots during their tours and prior participant knowledge"): of those
  items, the ones neither the participant heard nor either guide covered on its tours
  (``GuideView.covered``).
* ``others_knowledge``: of those items, the ones the guide's planner would tell the group
  it would have with the participant in it (as ``mrtm.planner.told_items`` plans them):
  every introduction left, and the details at a stop only when enough of that group is
  interested and has not heard them (at least ``detail_threshold`` of it), so the rest of
  the group's interests and knowledge decide what the participant gets.

``choose_transfers(strategy, owner, peer, contents)`` moves the owner's participants one
at a time, each time the one with the largest gain ``benefit(peer) - benefit(owner)``
(then the smallest id), scored against the groups as the earlier moves left them (under
``others_knowledge`` who else is in a group changes what a participant hears). A
participant moves when its gain is more than ``transfer_cost``, or when the owner has
nothing left for it and the peer has (paper §5.3: a robot unable to deliver any more
interesting information hands the participant to one that can), so no cost strands a
participant; a tie stays. With ``keep_one=True`` (the default) the owner is never left
with an empty group: the move that would empty it is not made. The result is in the
order of the moves. Participants are compared by id; an unknown strategy, or a group
holding one id twice, is BadArguments. ``choose_moves(strategy, owner, peers, contents)``
does the same over several guides at once: each move is the largest gain over every peer,
so a participant goes straight to the guide that serves it best. A participant moves only
to a guide that speaks their language (``Participant.language``, ``GuideView.languages``)
and whose group, if it has one, is toured in it (``mrtm.core.languages.group_language``).

Under ``others_knowledge`` each group is kept as counts, per (topic, location) with
details, of its members still keen on them, with bit masks of the locations reaching each
count; a participant is a bit mask of where it lacks details. Scoring a participant is
then a few mask operations, and a move updates the counts of the mover's locations only:
choosing all the moves of a group of n is O(n^2) mask operations, not O(n^3) plans.
"""
from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from mrtm.core.errors import BadArguments
from mrtm.core.languages import DEFAULT, group_language
from mrtm.planner import DETAIL_THRESHOLD
from mrtm.planner.selection import exact_share
from mrtm.semantic.concepts import DETAILS, INTRODUCTION, Content, Participant

log = logging.getLogger(__name__)

__all__ = ["STRATEGIES", "Strategy", "register", "unregister", "strategy", "fixed_scorer",
           "GuideView", "benefit", "choose_transfers", "choose_moves", "gains", "EXCHANGES",
           "DEFAULT_STRATEGY"]

#: When the evaluation's simulation lets two guides exchange under a strategy: once, as a
#: new group starts its tour, or each time two guides are on one floor.
EXCHANGES = ("start", "floor")


@dataclass(frozen=True)
class Strategy:
    """A matching strategy. ``scorer(owner, peer, model)`` gives an object whose call on a
    participant of the owner is ``(benefit at owner, benefit at peer)`` as the groups are
    now, and whose ``move(p)`` moves p to the peer; ``group_dependent``: a move changes the
    others' scores (they are scored again after each); ``exchange``: one of EXCHANGES."""
    name: str
    label: str
    scorer: Callable
    group_dependent: bool = False
    exchange: str = "floor"

    def __post_init__(self):
        if self.exchange not in EXCHANGES:
            raise ValueError(f"strategy {self.name}: exchange is one of {EXCHANGES}")


#: The strategy a guide and the exchange use unless told otherwise.
DEFAULT_STRATEGY = "own_knowledge"
_REGISTRY: dict[str, Strategy] = {}
#: The names of the registered strategies, in the order they were registered (one list,
#: kept up to date by ``register``: every module that imported it sees a new one).
STRATEGIES: list[str] = []


def register(s: Strategy) -> Strategy:
    """Add a strategy to the registry (every reader of STRATEGIES sees it)."""
    if s.name not in _REGISTRY:
        STRATEGIES.append(s.name)
    _REGISTRY[s.name] = s
    return s


def unregister(name: str) -> None:
    """Take a strategy out of the registry (a test's own, say)."""
    _REGISTRY.pop(name, None)
    if name in STRATEGIES:
        STRATEGIES.remove(name)


def strategy(name: str) -> Strategy:
    """The registered strategy ``name``; BadArguments naming the known ones."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise BadArguments(f"unknown matching strategy {name!r}; one of "
                           f"{', '.join(STRATEGIES)}") from None


@dataclass(frozen=True)
class GuideView:
    """What matching needs to know of a guide: its topics, its group and its languages."""
    robot: str
    topics: frozenset[str]            # topics the guide knows / talks about
    group: tuple[Participant, ...]    # its current participants
    covered: frozenset[str] = frozenset()   # content ids it told on its tours
    #: the languages it speaks to visitors (empty: the default)
    languages: tuple[str, ...] = ()

    def speaks(self) -> tuple[str, ...]:
        return self.languages or DEFAULT

    def speaks_to(self, p: Participant) -> bool:
        """Whether it speaks ``p``'s language."""
        return p.language in self.speaks()

    def language(self) -> str | None:
        """The language its group is toured in (mrtm.core.languages.group_language); None
        with no group."""
        return group_language([p.language for p in self.group], self.speaks()) \
            if self.group else None


def _check(name: str) -> Strategy:
    return strategy(name)


class _Model:
    """The content as stops would tell it: introductions by topic, and one *slot* (a
    bit) per (topic, location) with details."""

    def __init__(self, contents: Mapping[str, Content], detail_threshold: float):
        self.share = exact_share(detail_threshold)
        self.intros: dict[str, list[str]] = {}
        self.items: dict[str, list[Content]] = {}
        slots: dict[tuple[str, str], list[str]] = {}
        for c in contents.values():
            self.items.setdefault(c.topic, []).append(c)
            if c.level == INTRODUCTION:
                self.intros.setdefault(c.topic, []).append(c.id)
            elif c.level == DETAILS:
                slots.setdefault((c.topic, c.location), []).append(c.id)
        self.slots = list(slots.items())
        self.topic_mask: dict[str, int] = {}
        for bit, ((topic, _), _) in enumerate(self.slots):
            self.topic_mask[topic] = self.topic_mask.get(topic, 0) | 1 << bit
        self.all = (1 << len(self.slots)) - 1

    def threshold(self, size: int) -> int:
        """Keen members a stop's details need in a group of ``size``."""
        return math.ceil(self.share * size)

    def profile(self, p: Participant) -> "_Profile":
        heard = p.knowledge
        intros = {t: n for t in p.interests
                  if (n := sum(1 for c in self.intros.get(t, ()) if c not in heard))}
        weights: list[int] = []
        bits = []
        for bit, ((topic, _), details) in enumerate(self.slots):
            if topic not in p.interests:
                continue
            left = sum(1 for d in details if d not in heard)
            if left:
                bits.append(bit)
                while len(weights) < left:
                    weights.append(0)
                for w in range(left):
                    weights[w] |= 1 << bit
        return _Profile(p.id, intros, bits, weights[0] if weights else 0, tuple(weights))


@dataclass(frozen=True)
class _Profile:
    id: str
    intros: dict          # interesting topic -> introductions not heard
    bits: list            # slots where details are not heard
    slots: int            # the same as a mask
    weights: tuple        # weights[w]: slots with more than w details not heard


class _Group:
    """A guide's group as keen counts per slot, and masks of the slots reaching a count."""

    def __init__(self, model: _Model, view: GuideView, profiles):
        self.model = model
        self.topics = view.topics
        self.topic_mask = 0
        for t in view.topics:
            self.topic_mask |= model.topic_mask.get(t, 0)
        self.keen = [0] * len(model.slots)
        self.at_least = [model.all]          # at_least[k]: slots with k or more keen
        self.members: dict[str, _Profile] = {}
        for prof in profiles:
            if prof.id in self.members:
                raise BadArguments(f"participant {prof.id!r} is twice in the group of "
                                   f"{view.robot!r}")
            self.add(prof)

    def add(self, prof: _Profile) -> None:
        if prof.id in self.members:          # a mover replaces the group's stale view of it
            self.remove(self.members[prof.id])
        self.members[prof.id] = prof
        for bit in prof.bits:
            k = self.keen[bit] = self.keen[bit] + 1
            if k == len(self.at_least):
                self.at_least.append(0)
            self.at_least[k] |= 1 << bit

    def remove(self, prof: _Profile) -> None:
        del self.members[prof.id]
        for bit in prof.bits:
            k = self.keen[bit]
            self.at_least[k] &= ~(1 << bit)
            self.keen[bit] = k - 1

    def _reach(self, k: int) -> int:
        if k <= 0:
            return self.model.all
        return self.at_least[k] if k < len(self.at_least) else 0

    def benefit(self, prof: _Profile) -> int:
        """Items this guide would tell ``prof`` with it in the group (in place of a member
        of the same id)."""
        same = self.members.get(prof.id)
        mine = same.slots if same is not None else 0
        need = self.model.threshold(len(self.members) + (same is None))
        # a slot of prof's is told when its keen count, with prof for the same-id member
        # (or added), reaches the threshold
        told = ((self._reach(need) & mine) | (self._reach(need - 1) & ~mine)) & self.topic_mask
        total = sum(n for t, n in prof.intros.items() if t in self.topics)
        return total + sum((w & told).bit_count() for w in prof.weights)


def _interests(participant: Participant, guide: GuideView, model: _Model) -> int:
    return len(participant.interests & guide.topics)


def _unheard(participant: Participant, guide: GuideView, model: _Model) -> int:
    return sum(1 for t in participant.interests & guide.topics
               for c in model.items.get(t, ()) if c.id not in participant.knowledge)


class _Fixed:
    """Scores that depend on the participant and the guide only (not on the groups)."""

    def __init__(self, score, owner: GuideView, peer: GuideView, model: _Model):
        self.score, self.owner, self.peer, self.model = score, owner, peer, model

    def __call__(self, p: Participant) -> tuple[int, int]:
        return self.score(p, self.owner, self.model), self.score(p, self.peer, self.model)

    def move(self, p: Participant) -> None:
        pass


def fixed_scorer(score: Callable[[Participant, GuideView, "_Model"], int]) -> Callable:
    """A scorer from a per-participant score (a strategy that is not group dependent)."""
    return lambda owner, peer, model: _Fixed(score, owner, peer, model)


class _Uncovered:
    """Own knowledge, the paper's rule: items unheard and covered by neither guide."""

    def __init__(self, owner: GuideView, peer: GuideView, model: _Model):
        self.owner, self.peer, self.model = owner, peer, model
        self.covered = owner.covered | peer.covered

    def _score(self, p: Participant, guide: GuideView) -> int:
        return sum(1 for t in p.interests & guide.topics for c in self.model.items.get(t, ())
                   if c.id not in p.knowledge and c.id not in self.covered)

    def __call__(self, p: Participant) -> tuple[int, int]:
        return self._score(p, self.owner), self._score(p, self.peer)

    def move(self, p: Participant) -> None:
        pass


class _Keen:
    """Others' knowledge: what each guide's planner would tell the group it would have."""

    def __init__(self, owner: GuideView, peer: GuideView, model: _Model):
        mine = [model.profile(p) for p in owner.group]
        self.here = _Group(model, owner, mine)
        self.profiles = {prof.id: prof for prof in mine}
        self.there = _Group(model, peer, (model.profile(p) for p in peer.group))

    def __call__(self, p: Participant) -> tuple[int, int]:
        prof = self.profiles[p.id]
        return self.here.benefit(prof), self.there.benefit(prof)

    def move(self, p: Participant) -> None:
        prof = self.profiles[p.id]
        self.here.remove(prof)
        self.there.add(prof)

    def leave(self, p: Participant) -> None:
        """``p`` moved to another guide than this scorer's peer."""
        self.here.remove(self.profiles[p.id])


register(Strategy("interests", "Interests", fixed_scorer(_interests), exchange="start"))
register(Strategy("own_knowledge", "Own knowledge", fixed_scorer(_unheard)))
register(Strategy("others_knowledge", "Others knowledge", _Keen, group_dependent=True))
register(Strategy("own_knowledge_paper", "Own knowledge (paper's rule)", _Uncovered))


def _scores(name: str, owner: GuideView, peer: GuideView, contents,
            detail_threshold: float):
    return strategy_scorer(name, owner, peer, _Model(contents, detail_threshold))


def benefit(strategy: str, participant: Participant, guide: GuideView,
            contents: Mapping[str, Content], *,
            detail_threshold: float = DETAIL_THRESHOLD) -> float:
    """How much ``guide`` can still give ``participant`` under ``strategy`` (see module):
    its score at a guide whose group is ``guide.group`` with it in it."""
    me = GuideView(guide.robot, guide.topics,
                   tuple(q for q in guide.group if q.id != participant.id) + (participant,),
                   guide.covered)
    return float(_scores(strategy, me, me, contents, detail_threshold)(participant)[0])


def gains(strategy: str, owner: GuideView, peer: GuideView,
          contents: Mapping[str, Content], *,
          detail_threshold: float = DETAIL_THRESHOLD) -> dict[str, float]:
    """Participant id -> benefit at ``peer`` minus benefit at ``owner``, for owner's group."""
    score = _scores(strategy, owner, peer, contents, detail_threshold)
    return {p.id: float(b - a) for p in owner.group for a, b in [score(p)]}


def choose_transfers(strategy: str, owner: GuideView, peer: GuideView,
                     contents: Mapping[str, Content], *, transfer_cost: float = 0.0,
                     keep_one: bool = True,
                     detail_threshold: float = DETAIL_THRESHOLD) -> list[str]:
    """Ids of ``owner``'s participants that should move to ``peer``, in the order moved."""
    return [pid for pid, _ in choose_moves(strategy, owner, [peer], contents,
                                           transfer_cost=transfer_cost, keep_one=keep_one,
                                           detail_threshold=detail_threshold)]


def choose_moves(strategy: str, owner: GuideView, peers, contents: Mapping[str, Content], *,
                 transfer_cost: float = 0.0, keep_one: bool = True,
                 detail_threshold: float = DETAIL_THRESHOLD,
                 stay=frozenset()) -> list[tuple[str, str]]:
    """``(participant id, robot)`` moves of ``owner``'s participants to the guides of
    ``peers``, in the order made: each time the move with the largest gain over every
    peer (ties: participant id, then robot id), as ``choose_transfers`` does with one peer;
    the ids in ``stay`` count in the owner's group but never move."""
    _check(strategy)
    peers = [p for p in peers if p.robot != owner.robot]
    if not peers:
        return []
    model = _Model(contents, detail_threshold)
    scorers = [strategy_scorer(strategy, owner, p, model) for p in peers]
    # a participant goes only to a guide that speaks their language and whose group (once
    # it has one) is toured in it
    tongues = [peer.language() for peer in peers]
    fixed = None if _check(strategy).group_dependent else [
        {p.id: sc(p) for p in owner.group if p.id not in stay} for sc in scorers]
    moves: list[tuple[str, str]] = []
    staying = list(owner.group)
    while staying:
        best = None
        for p in staying:
            if p.id in stay:
                continue
            for k, sc in enumerate(scorers):
                if not peers[k].speaks_to(p) or tongues[k] not in (None, p.language):
                    continue
                now, then = fixed[k][p.id] if fixed is not None else sc(p)
                gain = then - now
                if gain > transfer_cost or (now == 0 and gain > 0):
                    rank = (-gain, p.id, peers[k].robot)
                    if best is None or rank < best[0]:
                        best = (rank, p, k)
        if best is None:
            break
        if keep_one and len(staying) == 1:
            log.debug("%s keeps %s so that its group is not empty", owner.robot, best[1].id)
            break
        _, p, k = best
        staying.remove(p)
        tongues[k] = tongues[k] or p.language
        for j, sc in enumerate(scorers):
            if j == k:
                sc.move(p)
            else:
                getattr(sc, "leave", lambda q: None)(p)
        moves.append((p.id, peers[k].robot))
    return moves


def strategy_scorer(name: str, owner: GuideView, peer: GuideView, model: "_Model"):
    """The scorer of strategy ``name`` between two guides (see ``Strategy``)."""
    return strategy(name).scorer(owner, peer, model)
