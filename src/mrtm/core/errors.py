"""The one MRTM exception family; every error has a stable ``code`` carried in replies.

::

    MrtmError                 1  anything else that went wrong
    ├── UnknownInterface      2  interface not in the catalogue
    ├── UnknownMethod         3  interface known, method not
    ├── NoProvider            4  no robot available for Interface.method
    ├── Timeout               5  no reply before the deadline
    ├── ProviderFailed        6  the provider raised
    ├── BadArguments          7  malformed or missing arguments
    │   └── UnknownPlace      7  a place not in the building graph
    ├── CatalogueMismatch     8  the robot was built from a different catalogue
    ├── Busy                  9  the scheduler refused the booking
    │   └── Overlap          10  ... because it overlaps a booked task
    ├── UnknownTask          11  no task with that id
    └── NotFound             12  the thing asked for does not exist (a person the
        │                        directory does not know)
        └── Ambiguous        13  ... as one: several match, and the text offers them

Code 0 is reserved for OK and -1, on an ack, for "accepted, executing"
(``docs/protocol.md``). ``error_from_code(code, text)`` rebuilds the error on the caller
side; an unknown code gives a plain ``MrtmError`` that keeps the code.

Errors raised before anything travels (a bad config, key file, scenario, wire message,
mapping, knowledge-base input) are ``MrtmError`` too, each defined in its own room
(``ConfigError``, ``KeyFileError``, ``PlannerError``, ``DecodeError``, ``EnvelopeError``,
``MappingError``, ``KbError`` ...), so a main catches one root. ProviderFailed is for real
faults only: an expected outcome (a miss, a refusal, bad input) has its own code, and its
text is a sentence an app may show a visitor.
"""
from __future__ import annotations

import re

__all__ = ["OK", "MrtmError", "ConfigError", "UnknownInterface", "UnknownMethod", "NoProvider", "Timeout",
           "ProviderFailed", "BadArguments", "UnknownPlace", "CatalogueMismatch", "Busy",
           "Overlap", "UnknownTask", "NotFound", "Ambiguous", "error_from_code", "status_of",
           "name_of", "clip"]

OK = 0


class MrtmError(Exception):
    """Base of every MRTM error; ``code`` is the status sent in replies."""
    code = 1

    def __init__(self, text: str = "", code: int | None = None):
        super().__init__(text)
        self.text = text
        if code is not None:
            self.code = code

    def __str__(self) -> str:
        return self.text or type(self).__name__


class ConfigError(MrtmError, ValueError):
    """A file or value given at start-up (a config, a building, a group, a script) that
    cannot be used; the message names the file and the key. Never sent on the wire."""


class UnknownInterface(MrtmError):
    code = 2


class UnknownMethod(MrtmError):
    code = 3


class NoProvider(MrtmError):
    code = 4


class Timeout(MrtmError):
    code = 5


class ProviderFailed(MrtmError):
    code = 6


class BadArguments(MrtmError):
    code = 7


class UnknownPlace(BadArguments):
    """A place name that the building graph does not hold."""


class CatalogueMismatch(MrtmError):
    code = 8


class Busy(MrtmError):
    code = 9


class Overlap(Busy):
    """A booking overlaps ``conflict`` (the task id), when known."""
    code = 10

    def __init__(self, text: str = "", code: int | None = None, conflict: str | None = None):
        super().__init__(text, code)
        self.conflict = conflict


class UnknownTask(MrtmError):
    code = 11


class NotFound(MrtmError):
    """What was asked for does not exist (not a fault of the provider)."""
    code = 12


class Ambiguous(NotFound):
    """Several things match what was asked: the text offers them, each in double quotes,
    best first (``Did you mean "Manuel Ruiz" or "Manuela Veloso"?``)."""
    code = 13

    @classmethod
    def offering(cls, candidates) -> "Ambiguous":
        quoted = [f'"{c}"' for c in candidates]
        listed = ", ".join(quoted[:-1]) + " or " + quoted[-1] if len(quoted) > 1 else quoted[0]
        return cls(f"Did you mean {listed}?")

    @property
    def candidates(self) -> list[str]:
        """The candidates the text offers (also when it came from another robot)."""
        return re.findall(r'"([^"]+)"', self.text)


_BY_CODE: dict[int, type[MrtmError]] = {
    cls.code: cls for cls in (MrtmError, UnknownInterface, UnknownMethod, NoProvider, Timeout,
                              ProviderFailed, BadArguments, CatalogueMismatch, Busy, Overlap,
                              UnknownTask, NotFound, Ambiguous)}


def error_from_code(code: int, text: str = "") -> MrtmError:
    """The error a reply's ``status`` stands for; ValueError for 0 (OK is no error)."""
    if code == OK:
        raise ValueError("status 0 is OK, not an error")
    cls = _BY_CODE.get(code)
    if cls is None:
        return MrtmError(text, code=code)
    return cls(text)


def status_of(exc: BaseException) -> tuple[int, str]:
    """``(code, text)`` for a reply: an MrtmError keeps its code, anything else a provider
    raised is ProviderFailed with the exception's type and message."""
    if isinstance(exc, MrtmError):
        return exc.code, str(exc)
    return ProviderFailed.code, f"{type(exc).__name__}: {clip(str(exc))}"


def name_of(code: int) -> str:
    """The error name a status code stands for ("NotFound"); "OK", "accepted" for 0, -1."""
    if code == OK:
        return "OK"
    if code == -1:
        return "accepted"
    cls = _BY_CODE.get(code)
    return cls.__name__ if cls is not None else f"error {code}"


#: Longest value (a name, a channel, an argument) quoted in an error text or a log line.
CLIP = 80


def clip(value, limit: int = CLIP) -> str:
    """``value`` as text of at most ``limit`` characters, with how much was cut; values
    that visitors or other programs give are quoted through this."""
    text = value if isinstance(value, str) else repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text) - limit} more characters)"
