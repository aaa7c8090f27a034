"""The Robot Guide Interface's request checks, made as a well-kept web framework makes them.
Plain Python: request headers in, nothing or a ``Refused`` out.

* **Host** must name this site (``Site.names``): a DNS-rebinding page reaches the server
  under its own name and is refused.
* **Fetch metadata**: a request another site's page makes (``Sec-Fetch-Site`` cross-site or
  same-site, which includes another port of this host) is refused, but for a top-level GET
  navigation (a link to the page).
* **Origin**, when a browser sends it, must be this site's own (or a trusted origin); a
  state-changing request without it is served only to a script holding the bearer token.
* **Bodies**: a declared ``Content-Length`` (no chunked bodies), capped, with the expected
  ``Content-Type``: a cross-site ``text/plain`` POST needs no preflight, JSON does.
* ``SECURITY_HEADERS`` go on every response: no framing, no sniffing, no caching, and a
  content security policy that runs only the site's own script.
"""
from __future__ import annotations

import ipaddress
import re
from dataclasses import dataclass, field

from mrtm.core.errors import MrtmError

__all__ = ["Refused", "Site", "SECURITY_HEADERS", "LOOPBACK_NAMES", "is_loopback",
           "split_host", "check_host", "check_fetch_site", "check_origin", "check_body"]

#: Names that always reach a server bound to loopback (a rebinding page uses its own name).
LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")
_NAME = re.compile(r"[a-z0-9](?:[a-z0-9.-]{0,251}[a-z0-9])?")
_IPV6 = re.compile(r"[0-9a-f:.]{2,45}")
_DIGITS = re.compile(r"[0-9]{1,10}")
_DEFAULT_PORT = {"http": 80, "https": 443}

CSP = ("default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; "
       "connect-src 'self'; form-action 'self'; base-uri 'none'; frame-ancestors 'none'")
#: Sent with every response. Referrer-Policy stays same-origin: "no-referrer" would make a
#: browser send ``Origin: null`` with the site's own form posts.
SECURITY_HEADERS = (
    ("X-Frame-Options", "DENY"),
    ("Content-Security-Policy", CSP),
    ("X-Content-Type-Options", "nosniff"),
    ("Referrer-Policy", "same-origin"),
    ("Cross-Origin-Opener-Policy", "same-origin"),
    ("Cross-Origin-Resource-Policy", "same-origin"),
    ("Cache-Control", "no-store"),
)


class Refused(MrtmError):
    """A request the interface does not serve; ``status`` is the HTTP status it answers,
    ``headers`` any it adds (Retry-After, WWW-Authenticate, Allow)."""

    def __init__(self, status: int, text: str, headers: tuple[tuple[str, str], ...] = ()):
        super().__init__(text)
        self.status = status
        self.headers = headers


@dataclass(frozen=True)
class Site:
    """Who this site is: the host names it answers to (lower case, IPv6 without brackets),
    its scheme, and origins besides its own that may post to it (``scheme://host[:port]``)."""
    names: frozenset[str]
    scheme: str = "http"
    trusted_origins: frozenset[str] = field(default_factory=frozenset)


def is_loopback(host: str) -> bool:
    """Whether a bind address or host name stays on this machine."""
    if host.lower().rstrip(".") == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def split_host(value: str) -> tuple[str, int | None]:
    """``(name, port)`` of a Host header or an origin's authority; Refused if malformed."""
    value = value.strip().lower()
    if value.startswith("["):
        end = value.find("]")
        name, rest = value[1:end], value[end + 1:]
        if end < 0 or not _IPV6.fullmatch(name):
            raise Refused(400, f"malformed host {value!r}")
    else:
        name, sep, port = value.partition(":")
        rest = sep + port
        name = name.rstrip(".")
        if not _NAME.fullmatch(name):
            raise Refused(400, f"malformed host {value!r}")
    if not rest:
        return name, None
    if rest[0] != ":" or not _DIGITS.fullmatch(rest[1:]) or int(rest[1:]) > 65535:
        raise Refused(400, f"malformed port in host {value!r}")
    return name, int(rest[1:])


def _one(headers, name: str) -> str | None:
    values = headers.get_all(name) or []
    if len(values) > 1:
        raise Refused(400, f"more than one {name} header")
    return values[0] if values else None


def check_host(headers, site: Site) -> tuple[str, int | None]:
    """The request's ``(host name, port)``, if the Host header names this site."""
    value = _one(headers, "Host")
    if not value:
        raise Refused(400, "a Host header is required")
    name, port = split_host(value)
    if name not in site.names:
        raise Refused(400, f"host {name!r} is not a name of this site (DNS rebinding?)")
    return name, port


def check_fetch_site(method: str, headers) -> None:
    """Refuse what another site's page asks for, by the browser's fetch metadata."""
    where = (_one(headers, "Sec-Fetch-Site") or "").lower()
    if where in ("", "same-origin", "none"):
        return
    if (method == "GET" and (_one(headers, "Sec-Fetch-Mode") or "").lower() == "navigate"
            and (_one(headers, "Sec-Fetch-Dest") or "document").lower() == "document"):
        return
    raise Refused(403, f"a {where} request from another site's page")


def check_origin(headers, site: Site, host: tuple[str, int | None], *,
                 state_changing: bool, bearer: bool) -> None:
    """Origin, when sent, must be this site's (as reached: ``host``) or a trusted origin;
    a state-changing request without Origin is served only with the bearer token."""
    origin = _one(headers, "Origin")
    if origin is None:
        if state_changing and not bearer:
            raise Refused(403, "a state-changing request without an Origin header "
                               "(scripts send the bearer token instead)")
        return
    if origin.lower() in site.trusted_origins or _same_origin(origin, site.scheme, host):
        return
    raise Refused(403, f"Origin {origin!r} is not this site")


def _same_origin(origin: str, scheme: str, host: tuple[str, int | None]) -> bool:
    theirs, sep, authority = origin.lower().partition("://")
    if not sep or theirs != scheme or "/" in authority:
        return False
    try:
        name, port = split_host(authority)
    except Refused:
        return False
    default = _DEFAULT_PORT[scheme]
    return name == host[0] and (port or default) == (host[1] or default)


def check_body(headers, max_bytes: int, content_types: tuple[str, ...]) -> int:
    """The body's length, if declared, at most ``max_bytes`` and of an accepted type."""
    if _one(headers, "Transfer-Encoding") is not None:
        raise Refused(411, "chunked bodies are not accepted: send Content-Length")
    length = _one(headers, "Content-Length")
    if length is None:
        raise Refused(411, "Content-Length is required")
    if not _DIGITS.fullmatch(length.strip()):
        raise Refused(400, f"malformed Content-Length {length!r}")
    if int(length) > max_bytes:
        raise Refused(413, f"request body over {max_bytes} bytes")
    ctype = (_one(headers, "Content-Type") or "").split(";")[0].strip().lower()
    if ctype not in content_types:
        raise Refused(415, f"Content-Type must be {' or '.join(content_types)}, "
                           f"not {ctype or 'missing'}")
    return int(length)
