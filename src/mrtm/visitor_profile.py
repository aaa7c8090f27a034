"""A visitor's profile: its fields (``PROFILE``, written once in
``mrtm.semantic.profile``), each checked by ``check_field``; as a receptionist or an operator hands
it to their guide (``profile_args``: without consent, nothing but the interests); and their
picture: a ``data:`` URI of a PNG, JPEG or SVG image of at most
``MAX_PICTURE_BYTES`` (a thumbnail: it travels on the team bus), from an image file or a
generated avatar. The guide checks what it gets (``mrtm.tour.visitors``)."""
from __future__ import annotations

import base64
import binascii
import hashlib
import re
from pathlib import Path

from mrtm.core.errors import BadArguments
from mrtm.core.languages import SPOKEN
from mrtm.semantic.profile import ALWAYS, PERSONAL, PROFILE, REGISTERED, ProfileField

__all__ = ["ProfileField", "PROFILE", "PERSONAL", "ALWAYS", "REGISTERED", "MAX_TEXT", "TOPIC",
           "check_field", "MAX_PICTURE_BYTES", "TYPES", "check_picture", "picture_image",
           "picture_from_file",
           "avatar", "profile_args"]


#: The longest text of a field.
MAX_TEXT = 100
#: A topic's name.
TOPIC = re.compile(r"[A-Za-z][A-Za-z0-9_-]{0,63}")
_BY_NAME = {f.name: f for f in PROFILE}

#: The largest image a picture may hold (bytes, before base64).
MAX_PICTURE_BYTES = 8192
#: The image types a picture may be, with how each file starts.
TYPES = {"image/png": b"\x89PNG\r\n\x1a\n", "image/jpeg": b"\xff\xd8\xff",
         "image/svg+xml": b"<svg"}
_SUFFIXES = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg",
             ".svg": "image/svg+xml"}
_COLOURS = ("#c33", "#36c", "#393", "#c80", "#939", "#077", "#a52", "#557")


def _uri(mime: str, data: bytes) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def check_picture(uri: str) -> str:
    """``uri`` when it is a picture (module docstring); BadArguments naming what is not."""
    head, comma, body = uri.partition(",")
    mime = head[len("data:"):-len(";base64")] if head.startswith("data:") and \
        head.endswith(";base64") else None
    if not comma or mime not in TYPES:
        raise BadArguments(f"a picture is a data: URI of {', '.join(TYPES)} in base64, not "
                           f"{uri[:40]!r}")
    try:
        data = base64.b64decode(body, validate=True)
    except (binascii.Error, ValueError):
        raise BadArguments("the picture's data is not base64") from None
    if len(data) > MAX_PICTURE_BYTES:
        raise BadArguments(f"a picture of {len(data)} bytes: at most {MAX_PICTURE_BYTES} "
                           "(a thumbnail)")
    if not data.lstrip().startswith(TYPES[mime]):
        raise BadArguments(f"the picture's data is not {mime}")
    return uri


def picture_image(uri: str) -> tuple[str, bytes]:
    """``(type, bytes)`` of a picture (``check_picture``), the type one of ``TYPES``'s own
    strings, never text from ``uri``."""
    check_picture(uri)
    head, _, body = uri.partition(",")
    mime = next(t for t in TYPES if head == f"data:{t};base64")
    return mime, base64.b64decode(body, validate=True)


def check_field(name: str, value):
    """``value`` of profile field ``name`` as it is kept (text with its spaces collapsed,
    years as digits, topics a tuple of names, a picture as is; ``""`` or ``()`` for none);
    BadArguments naming the field and what is wrong."""
    field = _BY_NAME.get(name)
    if field is None:
        raise BadArguments(f"{name!r} is not a profile field (one of {', '.join(_BY_NAME)})")
    if field.kind == "topics":
        items = value.split(",") if isinstance(value, str) else list(value or ())
        topics = tuple(t for t in (str(i).strip() for i in items) if t)
        bad = [t for t in topics if not TOPIC.fullmatch(t)]
        if bad:
            # (the value is a visitor's: never echoed, the error may travel unsealed)
            raise BadArguments(f"{name}: a topic name is a letter, then letters, digits, "
                               "_ or -")
        return topics
    text = "" if value is None else str(value)
    if field.kind == "language":
        if text and text not in SPOKEN:
            raise BadArguments(f"{name} is a language the team speaks: one of "
                               f"{', '.join(SPOKEN)}")
        return text
    if field.kind == "picture":
        if text:
            try:
                check_picture(text)
            except BadArguments as exc:
                raise BadArguments(f"{name}: {exc}") from None
        return text
    if field.kind == "years":
        text = text.strip()
        if text and (not text.isdigit() or not 0 < int(text) < 150):
            raise BadArguments(f"{name} must be a number of years")
        return str(int(text)) if text else ""
    text = " ".join(text.split())
    if len(text) > MAX_TEXT:
        raise BadArguments(f"{name} is longer than {MAX_TEXT} characters")
    return text


def picture_from_file(path) -> str:
    """The picture in an image file (PNG, JPEG or SVG by its suffix); BadArguments naming
    the file when it is none, or too large."""
    path = Path(path)
    mime = _SUFFIXES.get(path.suffix.lower())
    if mime is None:
        raise BadArguments(f"{path}: a picture is a {', '.join(_SUFFIXES)} file")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise BadArguments(f"{path}: {exc.strerror}") from None
    try:
        return check_picture(_uri(mime, data))
    except BadArguments as exc:
        raise BadArguments(f"{path}: {exc}") from None


def avatar(seed: str, name: str = "") -> str:
    """A generated avatar: a disc in a colour drawn from ``seed`` with the initials of
    ``name`` (of its first two words; a figure for a visitor without a name)."""
    digest = hashlib.sha256(seed.encode("utf-8", "surrogatepass")).digest()
    colour = _COLOURS[digest[0] % len(_COLOURS)]
    letters = "".join(next((ch for ch in w if ch.isalpha()), "")
                      for w in name.split()[:2]).upper()
    text = (f'<text x="32" y="41" font-family="sans-serif" font-size="26" fill="#fff" '
            f'text-anchor="middle">{letters}</text>') if letters else \
        ('<circle cx="32" cy="25" r="10" fill="#fff"/>'
         '<path d="M14 54a18 14 0 0 1 36 0" fill="#fff"/>')
    svg = (f'<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64" viewBox="0 0 64 64">'
           f'<circle cx="32" cy="32" r="32" fill="{colour}"/>{text}</svg>')
    return _uri("image/svg+xml", svg.encode("utf-8"))


def profile_args(visitor: str, interests, consent: bool, name: str = "", age: str = "",
                 origin: str = "", picture: str = "", language: str = "") -> dict:
    """TourGuide.registerVisitor's arguments but ``taskId`` for ``visitor`` (a pseudonym):
    their interests and language, and with their consent what else they gave, the picture
    an avatar when they gave none; without it nothing else of theirs."""
    given = {"name": name, "age": age, "origin": origin, "interests": ",".join(interests),
             "picture": picture or (avatar(visitor, name) if consent else ""),
             "language": language}
    if not consent:
        given = {k: v if k in ALWAYS else "" for k, v in given.items()}
    return {"visitor": visitor, **{k: given[k] for k in REGISTERED}, "consent": bool(consent)}
