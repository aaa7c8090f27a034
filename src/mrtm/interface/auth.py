"""Who is an operator of the Robot Guide Interface (plain Python).

An operator holds the secret in the interface's secret file (``mrtm-keygen``, mode 0600):
a browser exchanges it for a session cookie at the login page, a script sends it as a
bearer token (``Authorization: Bearer <the file's text>``). Secrets are compared with
``hmac.compare_digest``; sessions are random tokens kept only as their SHA-256; failed
logins are rate-limited per client address.
"""
from __future__ import annotations

import hashlib
import hmac
import secrets
import threading
import time
from collections import OrderedDict

from mrtm.security.keys import MAX_KEY_FILE, load_key, parse_key

__all__ = ["OperatorSecret", "Sessions", "LoginLimiter", "bearer_token", "cookie_value",
           "session_cookie", "cleared_cookie", "cookie_name"]


class OperatorSecret:
    """The operator secret; ``matches(text)`` says whether ``text`` is it."""

    def __init__(self, key: bytes):
        self._key = key

    @classmethod
    def from_file(cls, path) -> "OperatorSecret":
        """KeyFileError (naming the file and the fix) if it is missing, unsafe or short."""
        return cls(load_key(path, "operator secret file"))

    def matches(self, given: str | bytes) -> bool:
        data = given.encode("utf-8", "replace") if isinstance(given, str) else given
        if not data or len(data) > MAX_KEY_FILE:
            return False
        return hmac.compare_digest(parse_key(data), self._key)


class Sessions:
    """Operators' sessions: ``open()`` a token, ``valid(token)`` until ``ttl_s`` has passed,
    ``close(token)``. At most ``limit`` are kept; a new one beyond it ends the oldest."""

    def __init__(self, ttl_s: float = 12 * 3600.0, limit: int = 256, clock=time.monotonic):
        self.ttl_s, self.limit, self._clock = ttl_s, limit, clock
        self._until: OrderedDict[bytes, float] = OrderedDict()   # oldest first
        self._lock = threading.Lock()

    @staticmethod
    def _digest(token: str) -> bytes:
        return hashlib.sha256(token.encode("utf-8", "replace")).digest()

    def open(self) -> str:
        token = secrets.token_urlsafe(32)
        with self._lock:
            self._until[self._digest(token)] = self._clock() + self.ttl_s
            while len(self._until) > self.limit:
                self._until.popitem(last=False)
        return token

    def valid(self, token: str | None) -> bool:
        if not token:
            return False
        digest = self._digest(token)
        with self._lock:
            until = self._until.get(digest)
            if until is not None and self._clock() >= until:
                del self._until[digest]
                until = None
        return until is not None

    def close(self, token: str | None) -> None:
        if token:
            with self._lock:
                self._until.pop(self._digest(token), None)

    def __len__(self) -> int:
        return len(self._until)


class LoginLimiter:
    """Failed logins per client address, as a token bucket: ``burst`` at once, then one
    every ``every_s``. ``wait(address)`` is 0 when one more wrong try is answered as such,
    else the seconds to wait; ``failed(address)`` spends a try. The right secret is never
    refused (the server checks it first): behind a relay every client has one address, and
    a stranger's wrong tries must not lock the operators out; what guessing needs, the
    secret's 256 bits deny. At most ``addresses`` are tracked: a new one beyond them takes
    the place of the one that failed longest ago."""

    def __init__(self, burst: int = 5, every_s: float = 12.0, addresses: int = 1024,
                 clock=time.monotonic):
        self.burst, self.every_s, self.addresses, self._clock = burst, every_s, addresses, clock
        self._buckets: dict[str, tuple[float, float]] = {}      # address -> (tokens, at)
        self._lock = threading.Lock()

    def _tokens(self, address: str, now: float) -> float:
        tokens, at = self._buckets.get(address, (float(self.burst), now))
        return min(float(self.burst), tokens + (now - at) / self.every_s)

    def wait(self, address: str) -> float:
        now = self._clock()
        with self._lock:
            self._prune(now)
            tokens = self._tokens(address, now)
        return 0.0 if tokens >= 1.0 else (1.0 - tokens) * self.every_s

    def failed(self, address: str) -> None:
        now = self._clock()
        with self._lock:
            tokens = self._tokens(address, now)
            self._buckets.pop(address, None)
            if len(self._buckets) >= self.addresses:       # the oldest failure makes room
                del self._buckets[next(iter(self._buckets))]
            self._buckets[address] = (max(0.0, tokens - 1.0), now)

    def _prune(self, now: float) -> None:
        full = [a for a in self._buckets if self._tokens(a, now) >= self.burst]
        for a in full:
            del self._buckets[a]


def bearer_token(headers) -> str | None:
    """The token of ``Authorization: Bearer TOKEN``, or None."""
    value = headers.get("Authorization") or ""
    scheme, _, token = value.strip().partition(" ")
    if scheme.lower() != "bearer":
        return None
    return token.strip() or None


def cookie_name(secure: bool) -> str:
    """``__Host-`` cookies are refused by browsers unless Secure, Path=/ and host-only."""
    return "__Host-mrtm_session" if secure else "mrtm_session"


def cookie_value(headers, name: str) -> str | None:
    for header in headers.get_all("Cookie") or []:
        for part in header.split(";"):
            key, sep, value = part.strip().partition("=")
            if sep and key == name:
                return value
    return None


def session_cookie(name: str, token: str, secure: bool, max_age_s: float) -> str:
    attrs = f"{name}={token}; Path=/; HttpOnly; SameSite=Strict; Max-Age={int(max_age_s)}"
    return attrs + ("; Secure" if secure else "")


def cleared_cookie(name: str, secure: bool) -> str:
    return session_cookie(name, "", secure, 0)
