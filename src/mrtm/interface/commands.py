"""An operator's command, from the JSON body of ``POST /api/command`` (plain Python)."""
from __future__ import annotations

import itertools

from mrtm.collab.status import COMMANDS, GuideCommand, Member
from mrtm.core.errors import BadArguments

__all__ = ["CommandError", "parse_command"]

_ids = itertools.count(1)


class CommandError(BadArguments, ValueError):
    """A command the interface cannot send; the message says why."""


def _words(value, field: str) -> tuple[str, ...]:
    """A list of strings, or one comma-separated string (as a form's input gives)."""
    if isinstance(value, str):
        return tuple(t.strip() for t in value.split(",") if t.strip())
    if not isinstance(value, list) or not all(isinstance(t, str) for t in value):
        raise CommandError(f"'{field}' must be a list of strings or a comma-separated string")
    return tuple(t.strip() for t in value if t.strip())


def parse_command(body) -> GuideCommand:
    """``{"robot": ..., "command": "admit"|"remove"|"set_topics", "participant": {...},
    "topics": [...]}`` as a GuideCommand; CommandError names what is wrong."""
    if not isinstance(body, dict):
        raise CommandError("a JSON object is expected")
    robot, command = body.get("robot"), body.get("command")
    if not isinstance(robot, str) or not robot:
        raise CommandError("'robot' is required")
    if command not in COMMANDS:
        raise CommandError(f"'command' must be one of {', '.join(COMMANDS)}")
    member = None
    if command in ("admit", "remove"):
        p = body.get("participant") or {}
        if not isinstance(p, dict):
            raise CommandError("'participant' must be an object")
        pid = str(p.get("id", "")).strip()
        if not pid or not pid.replace("_", "").replace("-", "").isalnum():
            raise CommandError("'participant.id' is required: letters, digits, _ and -")
        member = Member(pid, str(p.get("name", "")), str(p.get("age", "")),
                        str(p.get("origin", "")), str(p.get("city", "")),
                        _words(p.get("interests") or [], "participant.interests"))
    topics = _words(body.get("topics") or [], "topics")
    if command == "set_topics" and not topics:
        raise CommandError("'topics' must list at least one topic")
    return GuideCommand(robot, command, member, topics, f"ui-{next(_ids)}")
