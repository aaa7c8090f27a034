"""Key files (the team-bus key, the guide interface's operator secret): read one safely,
write a new one (``mrtm-keygen PATH``).

A key file holds at least MIN_KEY_BYTES bytes of key, either as hex text (a file whose
content, whitespace stripped, is an even number of hex digits) or raw bytes. It must be a
regular file that only its owner can read or write: ``chmod 600`` it. ``generate_key`` writes 32 random bytes as hex, mode 0600.
"""
from __future__ import annotations

import logging
import os
import secrets
import stat
import string
import tempfile
from pathlib import Path

from mrtm.security.signing import MIN_KEY_BYTES
from mrtm.core.errors import MrtmError

__all__ = ["KeyFileError", "load_key", "parse_key", "generate_key", "write_secret",
           "MAX_KEY_FILE"]

log = logging.getLogger(__name__)

#: A key file larger than this is not a key file.
MAX_KEY_FILE = 4096
_HEX = frozenset(string.hexdigits.encode())
#: Permission bits that make a key file unsafe: any access by its group or by others (a
#: group that reads the team key opens every visitor).
_UNSAFE = stat.S_IRWXG | stat.S_IRWXO


class KeyFileError(MrtmError, ValueError):
    """A key file that cannot be used; the message names the path and the fix."""


def load_key(path, what: str = "team key file", parse: bool = True) -> bytes:
    """The key in ``path``; KeyFileError if it is missing, unsafe, or too short.
    ``what`` names the file in the errors; ``parse=False``: the file's bytes as they are
    (a secret of another form, checked for its mode and size only)."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise KeyFileError(f"{what} {path}: cannot open: {exc.strerror} "
                           f"(make one with: mrtm-keygen {path})") from None
    try:
        st = os.fstat(fd)                # the file opened, not a name that may change
        if not stat.S_ISREG(st.st_mode):
            raise KeyFileError(f"{what} {path}: not a regular file")
        mode = stat.S_IMODE(st.st_mode)
        if mode & _UNSAFE:
            who = "readable or writable by other users" if mode & stat.S_IRWXO \
                else "readable or writable by its group"
            raise KeyFileError(f"{what} {path} is {who} (mode {mode:04o}): "
                               f"run chmod 600 {path}")
        data = _read(fd, MAX_KEY_FILE + 1)
    finally:
        os.close(fd)
    if len(data) > MAX_KEY_FILE:
        raise KeyFileError(f"{what} {path}: over {MAX_KEY_FILE} bytes, not a key file")
    if not parse:
        return data
    key = parse_key(data)
    if len(key) < MIN_KEY_BYTES:
        raise KeyFileError(f"{what} {path}: key of {len(key)} bytes, need at least "
                           f"{MIN_KEY_BYTES} (make a new one with: mrtm-keygen {path})")
    return key


def _read(fd: int, limit: int) -> bytes:
    chunks, size = [], 0
    while size < limit:
        chunk = os.read(fd, limit - size)
        if not chunk:
            break
        chunks.append(chunk)
        size += len(chunk)
    return b"".join(chunks)


def parse_key(data: bytes) -> bytes:
    """The key that ``data`` (a key file's content) holds: hex text decoded, else raw."""
    text = b"".join(data.split())
    if text and len(text) % 2 == 0 and _HEX.issuperset(text):
        return bytes.fromhex(text.decode("ascii"))
    return data


def generate_key(path, overwrite: bool = False) -> bytes:
    """Write 32 random bytes as hex to ``path`` (mode 0600) and return them.

    FileExistsError if ``path`` exists, unless ``overwrite`` (then replaced atomically)."""
    key = secrets.token_bytes(MIN_KEY_BYTES)
    write_secret(path, (key.hex() + "\n").encode("ascii"), overwrite)
    return key


def write_secret(path, data: bytes, overwrite: bool = False) -> None:
    """Write ``data`` to ``path`` with mode 0600 (never readable by others, not even
    briefly). FileExistsError if ``path`` exists, unless ``overwrite`` (replaced
    atomically)."""
    path = Path(path)
    if not overwrite:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        _write(fd, data)
        return
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")  # mode 0600
    try:
        _write(fd, data)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def _write(fd: int, text: bytes) -> None:
    with os.fdopen(fd, "wb") as f:
        os.fchmod(f.fileno(), 0o600)
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
