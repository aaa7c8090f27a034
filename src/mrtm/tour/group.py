"""A guide's starting group from YAML: the visitors, their profile (the fields of
``mrtm.visitor_profile.PROFILE``, checked as registration checks them), what they know and,
for the simulated dialogue, the answers they give.

    participants:
      - {id: anna, name: Anna, interests: [research], knowledge: [], age: 34,
         answers: {origin: Spain, city: Madrid}}
"""
from __future__ import annotations

from pathlib import Path

import yaml

from mrtm.core.errors import BadArguments, ConfigError
from mrtm.semantic.concepts import Participant
from mrtm.visitor_profile import PERSONAL, PROFILE, check_field, picture_from_file

__all__ = ["load_group", "member_from_yaml"]

_FIELDS = tuple(f.name for f in PROFILE)


def member_from_yaml(item, where: str, folder: Path, extra=()) -> dict:
    """The profile of one visitor of a YAML file (a guide's group, a demo day's tour) by
    the fields of ``PROFILE``, checked (``picture``: an image file, relative to
    ``folder``); ConfigError naming ``where`` and the field, or a key neither a field, ``id``
    nor one of ``extra``."""
    if not isinstance(item, dict) or not isinstance(item.get("id"), str):
        raise ConfigError(f"{where}: needs an 'id'")
    unknown = set(item) - {"id", *extra, *_FIELDS}
    if unknown:
        raise ConfigError(f"{where}: unknown keys {sorted(unknown)}")
    try:
        return {k: check_field(k, picture_from_file(folder / str(item[k]))
                               if k == "picture" and item[k] else item[k])
                for k in _FIELDS if k in item}
    except BadArguments as exc:
        raise ConfigError(f"{where}: {exc}") from None


def load_group(path) -> tuple[list[Participant], dict[str, dict[str, str]]]:
    """``(participants, answers by participant id)``; ConfigError names file, entry and
    field."""
    path = Path(path)
    data = yaml.safe_load(path.read_text()) or {}
    items = data.get("participants") if isinstance(data, dict) else None
    if not isinstance(items, list):
        raise ConfigError(f"{path}: key 'participants' must be a list")
    people, answers = [], {}
    for i, item in enumerate(items):
        given = member_from_yaml(item, f"{path}: participants[{i}]", path.parent,
                                 ("knowledge", "answers"))
        profile = {k: given[k] for k in (*PERSONAL, "language") if given.get(k)}
        people.append(Participant(item["id"], frozenset(given.get("interests", ())),
                                  frozenset(item.get("knowledge", [])), profile))
        answers[item["id"]] = {k: str(v) for k, v in (item.get("answers") or {}).items()}
    return people, answers
