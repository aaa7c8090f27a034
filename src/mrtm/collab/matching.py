"""Matching participants to guides (paper §5.3.3): three strategies and the transfer choice.

``benefit(strategy, participant, guide, contents)`` scores what ``guide`` can still offer
``participant``, over the topics both share (``participant.interests & guide.topics``):

* ``interests``: the number of those topics.
* ``own_knowledge``: the items (introductions and details alike) of those topics that the
  participant has not heard. What a guide told on its tours counts only through its
  hearers' knowledge (SWRL rule 2): the planner tells an item again to any interested
  participant who has not heard it (spec/plan-scenario.md, R(t)).
* ``others_knowledge``: of those items, the ones the guide's planner would tell the group
  it would have with the participant in it (``mrtm.planner.told_items``): details are
  told at a stop only when enough of that group is interested and has not heard them, so
  the rest of the group's interests and knowledge decide what the participant gets.

``choose_transfers(strategy, owner, peer, contents)`` moves the owner's participants one
at a time, each time the one with the largest gain ``benefit(peer) - benefit(owner)``
(then the smallest id), scored against the groups as the earlier moves left them (under
``others_knowledge`` who else is in a group changes what a participant hears). A
participant moves when its gain is more than ``transfer_cost``, or when the owner has
nothing left for it and the peer has (paper §5.3: a robot unable to deliver any more
interesting information hands the participant to one that can), so no cost strands a
participant; a tie stays. With ``keep_one=True`` (the default) the owner is never left
with an empty group: the move that would empty it is not made. The result is in the
order of the moves. Participants are compared by id; an unknown strategy is BadArguments.
"""
from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass

from mrtm.core.errors import BadArguments
from mrtm.planner import DETAIL_THRESHOLD, told_items
from mrtm.semantic.concepts import Content, Participant

log = logging.getLogger(__name__)

__all__ = ["STRATEGIES", "GuideView", "benefit", "choose_transfers", "gains"]

STRATEGIES = ("interests", "own_knowledge", "others_knowledge")


@dataclass(frozen=True)
class GuideView:
    """What matching needs to know of a guide: its topics and its group."""
    robot: str
    topics: frozenset[str]            # topics the guide knows / talks about
    group: tuple[Participant, ...]    # its current participants


def _check(strategy: str) -> None:
    if strategy not in STRATEGIES:
        raise BadArguments(f"unknown matching strategy {strategy!r}; one of {STRATEGIES}")


def benefit(strategy: str, participant: Participant, guide: GuideView,
            contents: Mapping[str, Content], *,
            detail_threshold: float = DETAIL_THRESHOLD) -> float:
    """How much ``guide`` can still give ``participant`` under ``strategy`` (see module)."""
    _check(strategy)
    return _benefit(strategy, participant, guide, _by_topic(contents), detail_threshold)


def _by_topic(contents: Mapping[str, Content]) -> dict[str, list[Content]]:
    table: dict[str, list[Content]] = {}
    for c in contents.values():
        table.setdefault(c.topic, []).append(c)
    return table


def _benefit(strategy: str, participant: Participant, guide: GuideView,
             by_topic: dict[str, list[Content]], detail_threshold: float) -> float:
    topics = participant.interests & guide.topics
    if strategy == "interests":
        return float(len(topics))
    total = 0
    group = None
    for topic in topics:
        unheard = [c for c in by_topic.get(topic, ()) if c.id not in participant.knowledge]
        if not unheard:
            continue
        if strategy == "own_knowledge":
            total += len(unheard)
            continue
        if group is None:
            group = [p for p in guide.group if p.id != participant.id] + [participant]
        told = told_items(topic, group, by_topic[topic], detail_threshold)
        total += sum(1 for c in unheard if c.id in told)
    return float(total)


def gains(strategy: str, owner: GuideView, peer: GuideView,
          contents: Mapping[str, Content], *,
          detail_threshold: float = DETAIL_THRESHOLD) -> dict[str, float]:
    """Participant id -> benefit at ``peer`` minus benefit at ``owner``, for owner's group."""
    _check(strategy)
    return _gains(strategy, owner, peer, _by_topic(contents), detail_threshold)


def _gains(strategy, owner, peer, by_topic, detail_threshold) -> dict[str, float]:
    return {p.id: _benefit(strategy, p, peer, by_topic, detail_threshold)
            - _benefit(strategy, p, owner, by_topic, detail_threshold) for p in owner.group}


def choose_transfers(strategy: str, owner: GuideView, peer: GuideView,
                     contents: Mapping[str, Content], *, transfer_cost: float = 0.0,
                     keep_one: bool = True,
                     detail_threshold: float = DETAIL_THRESHOLD) -> list[str]:
    """Ids of ``owner``'s participants that should move to ``peer``, in the order moved."""
    _check(strategy)
    by_topic = _by_topic(contents)
    # only others_knowledge depends on who else is in a group: the rest is scored once
    fixed = None if strategy == "others_knowledge" else {
        p.id: (_benefit(strategy, p, owner, by_topic, detail_threshold),
               _benefit(strategy, p, peer, by_topic, detail_threshold)) for p in owner.group}
    moved: list[str] = []
    staying, joined = list(owner.group), list(peer.group)
    while staying:
        here, there = GuideView(owner.robot, owner.topics, tuple(staying)), \
            GuideView(peer.robot, peer.topics, tuple(joined))
        best = None
        for p in staying:
            if fixed is not None:
                now, then = fixed[p.id]
            else:
                now = _benefit(strategy, p, here, by_topic, detail_threshold)
                then = _benefit(strategy, p, there, by_topic, detail_threshold)
            gain = then - now
            if gain > transfer_cost or (now == 0 and gain > 0):
                if best is None or (-gain, p.id) < (-best[0], best[1].id):
                    best = (gain, p)
        if best is None:
            break
        if keep_one and len(staying) == 1:
            log.debug("%s keeps %s so that its group is not empty", owner.robot, best[1].id)
            break
        staying.remove(best[1])
        joined.append(best[1])
        moved.append(best[1].id)
    return moved
