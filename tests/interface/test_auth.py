"""Operators: the secret, sessions, the login limiter, bearer tokens and cookies."""
import os
from email.message import Message

import pytest

from mrtm.security.keys import KeyFileError, generate_key
from mrtm.interface.auth import (LoginLimiter, OperatorSecret, Sessions, bearer_token,
                                 cleared_cookie, cookie_name, cookie_value, session_cookie)


class Clock:
    """Time that moves only when the test says so."""

    def __init__(self):
        self.now = 1000.0

    def __call__(self):
        return self.now


def test_the_secret_is_the_files_text(tmp_path):
    path = tmp_path / "operator.key"
    key = generate_key(path)
    secret = OperatorSecret.from_file(path)
    text = path.read_text()
    assert secret.matches(text) and secret.matches(text.strip()) and secret.matches(key.hex())
    assert secret.matches(text.strip().upper())                  # hex is hex
    assert secret.matches(key)                                   # raw bytes
    for wrong in ("", " ", key.hex()[:-2], key.hex() + "00", "x" * 64, "é" * 100,
                  "a" * 10_000):
        assert not secret.matches(wrong)


def test_an_unsafe_or_missing_secret_file_is_refused_by_name(tmp_path):
    path = tmp_path / "operator.key"
    with pytest.raises(KeyFileError, match=f"operator secret file {path}: cannot open.*"
                                           f"mrtm-keygen {path}"):
        OperatorSecret.from_file(path)
    generate_key(path)
    os.chmod(path, 0o644)
    with pytest.raises(KeyFileError, match=f"operator secret file {path} is readable .*"
                                           f"chmod 600 {path}"):
        OperatorSecret.from_file(path)


def test_sessions_open_expire_close_and_are_bounded():
    clock = Clock()
    sessions = Sessions(ttl_s=60, limit=3, clock=clock)
    a = sessions.open()
    assert sessions.valid(a) and len(a) >= 40
    assert not sessions.valid(a[:-1]) and not sessions.valid("") and not sessions.valid(None)
    clock.now += 59.9
    assert sessions.valid(a)
    clock.now += 0.1
    assert not sessions.valid(a) and len(sessions) == 0         # expired, and forgotten
    b, c = sessions.open(), sessions.open()
    assert b != c
    sessions.close(b)
    assert not sessions.valid(b) and sessions.valid(c)
    d, e, f = sessions.open(), sessions.open(), sessions.open()
    assert not sessions.valid(c) and all(map(sessions.valid, (d, e, f)))   # the oldest ends
    assert a not in repr(vars(sessions))                        # tokens kept as digests


def test_failed_logins_wait_per_address():
    clock = Clock()
    limiter = LoginLimiter(burst=3, every_s=10, addresses=2, clock=clock)
    for _ in range(3):
        assert limiter.wait("10.0.0.1") == 0
        limiter.failed("10.0.0.1")
    assert limiter.wait("10.0.0.1") == pytest.approx(10)
    assert limiter.wait("10.0.0.2") == 0                        # another address
    clock.now += 4
    assert limiter.wait("10.0.0.1") == pytest.approx(6)
    clock.now += 6
    assert limiter.wait("10.0.0.1") == 0                        # one more try ...
    limiter.failed("10.0.0.1")
    assert limiter.wait("10.0.0.1") == pytest.approx(10)        # ... and it waits again
    clock.now += 30
    assert limiter.wait("10.0.0.1") == 0


def test_the_limiter_tracks_few_addresses_and_a_new_one_takes_the_oldests_place():
    clock = Clock()
    limiter = LoginLimiter(burst=2, every_s=10, addresses=2, clock=clock)
    limiter.failed("a")
    limiter.failed("a")
    limiter.failed("b")
    assert limiter.wait("a") == 10 and limiter.wait("c") == 0  # a new address is heard
    limiter.failed("c")                                         # a, the oldest, forgotten
    assert len(limiter._buckets) == 2 and limiter.wait("a") == 0
    limiter.failed("c")
    assert limiter.wait("c") == 10 and limiter.wait("b") == 0


def headers(*pairs):
    m = Message()
    for name, value in pairs:
        m[name] = value
    return m


@pytest.mark.parametrize("value, token", [
    ("Bearer abc", "abc"), ("bearer  abc ", "abc"), ("Basic abc", None), ("Bearer", None),
    ("Bearer ", None), ("abc", None)])
def test_bearer_token(value, token):
    assert bearer_token(headers(("Authorization", value))) == token
    assert bearer_token(headers()) is None


def test_cookies():
    h = headers(("Cookie", "a=1; mrtm_session=tok; b=2"), ("Cookie", "c=3"))
    assert cookie_value(h, "mrtm_session") == "tok" and cookie_value(h, "c") == "3"
    assert cookie_value(h, "mrtm") is None and cookie_value(headers(), "a") is None
    plain = session_cookie("mrtm_session", "tok", False, 3600)
    assert plain == "mrtm_session=tok; Path=/; HttpOnly; SameSite=Strict; Max-Age=3600"
    name = cookie_name(secure=True)
    assert name.startswith("__Host-")
    assert session_cookie(name, "tok", True, 60).endswith("; Secure")
    assert "Max-Age=0" in cleared_cookie(name, True)
