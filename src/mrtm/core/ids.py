"""The one form of an id that becomes part of a channel name or a key: a robot's, a
caller's, a visitor's pseudonym."""
from __future__ import annotations

import re

__all__ = ["ID"]

#: Letters, digits, ``_`` and ``-``; 1 to 64 of them.
ID = re.compile(r"[A-Za-z0-9_-]{1,64}")
