"""Matching participants to guides (paper §5.3.3): three strategies and the transfer choice.

``benefit(strategy, participant, guide, contents)`` scores what ``guide`` can still offer
``participant``:

* ``interests``: the number of the participant's interests the guide knows,
  ``|participant.interests & guide.topics|``.
* ``own_knowledge``: the number of content items (introductions and details alike) on
  those matching topics that are known by none of the "three parties": not in the
  participant's knowledge and not in the guide's ``provided`` content (what it already
  told on its tours, so will not tell again). A topic with nothing left counts nothing.
* ``others_knowledge``: as ``own_knowledge``, and also not known by any *other* member of
  that guide's group (the union of their knowledge; the participant itself is left out of
  ``guide.group`` when it is in it), since the future content depends on all participants.

``choose_transfers(strategy, owner, peer, contents)`` scores every participant of the owner
against the groups as they are now (a snapshot: earlier choices of the same call do not
change the later scores). A participant moves when ``benefit(peer) - benefit(owner) >
transfer_cost``; a tie or a smaller gain stays. The result is sorted by gain, largest
first, then by participant id. With ``keep_one=True`` (the default) the owner is never left
with an empty group: when every member would move, the one with the smallest gain (then the
largest id) stays. Participants are compared by id; an unknown strategy is BadArguments.
"""
from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass

from mrtm.core.errors import BadArguments
from mrtm.semantic.concepts import Content, Participant

log = logging.getLogger(__name__)

__all__ = ["STRATEGIES", "GuideView", "benefit", "choose_transfers", "gains"]

STRATEGIES = ("interests", "own_knowledge", "others_knowledge")


@dataclass(frozen=True)
class GuideView:
    """What matching needs to know of a guide: its topics, what it told, its group."""
    robot: str
    topics: frozenset[str]            # topics the guide knows / talks about
    provided: frozenset[str]          # content ids this guide has already given on its tours
    group: tuple[Participant, ...]    # its current participants


def _check(strategy: str) -> None:
    if strategy not in STRATEGIES:
        raise BadArguments(f"unknown matching strategy {strategy!r}; one of {STRATEGIES}")


def benefit(strategy: str, participant: Participant, guide: GuideView,
            contents: Mapping[str, Content]) -> float:
    """How much ``guide`` can still give ``participant`` under ``strategy`` (see module)."""
    _check(strategy)
    topics = participant.interests & guide.topics
    if strategy == "interests":
        return float(len(topics))
    known = set(participant.knowledge) | set(guide.provided)
    if strategy == "others_knowledge":
        for other in guide.group:
            if other.id != participant.id:
                known |= other.knowledge
    return float(sum(1 for cid, c in contents.items()
                     if c.topic in topics and cid not in known))


def gains(strategy: str, owner: GuideView, peer: GuideView,
          contents: Mapping[str, Content]) -> dict[str, float]:
    """Participant id -> benefit at ``peer`` minus benefit at ``owner``, for owner's group."""
    _check(strategy)
    return {p.id: benefit(strategy, p, peer, contents) - benefit(strategy, p, owner, contents)
            for p in owner.group}


def choose_transfers(strategy: str, owner: GuideView, peer: GuideView,
                     contents: Mapping[str, Content], *, transfer_cost: float = 0.0,
                     keep_one: bool = True) -> list[str]:
    """Ids of ``owner``'s participants that should move to ``peer``, best gain first."""
    table = gains(strategy, owner, peer, contents)
    moving = sorted((pid for pid, g in table.items() if g > transfer_cost),
                    key=lambda pid: (-table[pid], pid))
    if keep_one and moving and len(moving) == len(table):
        stay = moving.pop()
        log.debug("%s keeps %s so that its group is not empty", owner.robot, stay)
    return moving
