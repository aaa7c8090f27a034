"""A guide's starting group from YAML: the visitors, their interests and, for the
simulated dialogue, the answers they give.

    participants:
      - {id: anna, name: Anna, interests: [research], knowledge: [], age: 34,
         answers: {origin: Spain, city: Madrid}}
"""
from __future__ import annotations

from pathlib import Path

import yaml

from mrtm.core.errors import ConfigError
from mrtm.semantic.concepts import Participant

__all__ = ["load_group"]

_PROFILE = ("name", "age", "picture", "origin", "city")
_KEYS = {"id", "interests", "knowledge", "answers", *_PROFILE}


def load_group(path) -> tuple[list[Participant], dict[str, dict[str, str]]]:
    """``(participants, answers by participant id)``; ValueError names file and entry."""
    path = Path(path)
    data = yaml.safe_load(path.read_text()) or {}
    items = data.get("participants") if isinstance(data, dict) else None
    if not isinstance(items, list):
        raise ConfigError(f"{path}: key 'participants' must be a list")
    people, answers = [], {}
    for i, item in enumerate(items):
        where = f"{path}: participants[{i}]"
        if not isinstance(item, dict) or not isinstance(item.get("id"), str):
            raise ConfigError(f"{where}: needs an 'id'")
        unknown = set(item) - _KEYS
        if unknown:
            raise ConfigError(f"{where}: unknown keys {sorted(unknown)}")
        profile = {k: str(item[k]) for k in _PROFILE if k in item}
        people.append(Participant(item["id"], frozenset(item.get("interests", [])),
                                  frozenset(item.get("knowledge", [])), profile))
        answers[item["id"]] = {k: str(v) for k, v in (item.get("answers") or {}).items()}
    return people, answers
