"""An operator's command, from the JSON body of ``POST /api/command`` (plain Python): a
change to a running guide (``GuideCommand``: remove, set_topics) or a visitor to add to
its tour (``NewVisitor``: admit, which goes as TourGuide.registerVisitor)."""
from __future__ import annotations

import itertools
from dataclasses import dataclass

from mrtm.collab.status import COMMANDS, GuideCommand, Member
from mrtm.core.errors import BadArguments

__all__ = ["CommandError", "NewVisitor", "parse_command", "parse_content"]

_ids = itertools.count(1)


class CommandError(BadArguments, ValueError):
    """A command the interface cannot send; the message says why."""


@dataclass(frozen=True)
class NewVisitor:
    """A visitor an operator adds to guide ``robot``'s tour; without ``consent`` only the
    interests go to the guide."""
    robot: str
    name: str = ""
    age: str = ""
    origin: str = ""
    interests: tuple[str, ...] = ()
    consent: bool = False
    id: str = ""


def _words(value, field: str) -> tuple[str, ...]:
    """A list of strings, or one comma-separated string (as a form's input gives)."""
    if isinstance(value, str):
        return tuple(t.strip() for t in value.split(",") if t.strip())
    if not isinstance(value, list) or not all(isinstance(t, str) for t in value):
        raise CommandError(f"'{field}' must be a list of strings or a comma-separated string")
    return tuple(t.strip() for t in value if t.strip())


def parse_command(body) -> GuideCommand | NewVisitor:
    """``{"robot": ..., "command": "admit"|"remove"|"set_topics", "participant": {...},
    "topics": [...]}``; CommandError names what is wrong. ``admit``'s participant: name,
    age, origin, interests, consent (an id is made for them: a pseudonym); ``remove``'s:
    its id."""
    if not isinstance(body, dict):
        raise CommandError("a JSON object is expected")
    robot, command = body.get("robot"), body.get("command")
    if not isinstance(robot, str) or not robot:
        raise CommandError("'robot' is required")
    if command not in ("admit", *COMMANDS):
        raise CommandError(f"'command' must be one of {', '.join(('admit', *COMMANDS))}")
    p = body.get("participant") or {}
    if command in ("admit", "remove") and not isinstance(p, dict):
        raise CommandError("'participant' must be an object")
    if command == "admit":
        consent = p.get("consent", False)
        if not isinstance(consent, bool):
            raise CommandError("'participant.consent' must be true or false")
        return NewVisitor(robot, str(p.get("name", "")), str(p.get("age", "")),
                          str(p.get("origin", "")),
                          _words(p.get("interests") or [], "participant.interests"),
                          consent, f"ui-{next(_ids)}")
    member = None
    if command == "remove":
        pid = str(p.get("id", "")).strip()
        if not pid or not pid.replace("_", "").replace("-", "").isalnum():
            raise CommandError("'participant.id' is required: letters, digits, _ and -")
        member = Member(pid)
    topics = _words(body.get("topics") or [], "topics")
    if command == "set_topics" and not topics:
        raise CommandError("'topics' must list at least one topic")
    return GuideCommand(robot, command, member, topics, f"ui-{next(_ids)}")


def parse_content(body) -> tuple[str, tuple[str, ...]]:
    """``{"item": {"id", "place", "topic", "level", "texts": {LANG: TEXT}, "label"},
    "retire": [ID, ...]}`` (either, or both) as a content change's Turtle and the ids it
    retires; CommandError names what is wrong."""
    from mrtm.kb.changes import ChangeError, item_turtle
    if not isinstance(body, dict):
        raise CommandError("a JSON object is expected")
    item, retire = body.get("item"), _words(body.get("retire") or [], "retire")
    if not item and not retire:
        raise CommandError("nothing to publish: give an 'item', ids to 'retire', or both")
    turtle = ""
    if item:
        if not isinstance(item, dict) or not isinstance(item.get("texts", {}), dict):
            raise CommandError("'item' must be an object, its 'texts' an object of "
                               "language: text")
        try:
            turtle = item_turtle(item.get("id"), item.get("place"), item.get("topic"),
                                 item.get("level", "introduction"), item.get("texts", {}),
                                 str(item.get("label", "")))
        except ChangeError as exc:
            raise CommandError(str(exc)) from None
    return turtle, retire
