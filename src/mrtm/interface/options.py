"""How the Robot Guide Interface is served: address, host names, TLS, the operator secret.
A frozen value object, checked once at start-up; ``InterfaceConfigError`` names the option."""
from __future__ import annotations

import ssl
from dataclasses import dataclass

from mrtm.core.errors import MrtmError
from mrtm.interface.guard import LOOPBACK_NAMES, Refused, Site, is_loopback, split_host

__all__ = ["InterfaceConfigError", "ServeOptions"]

_UNSPECIFIED = ("", "0.0.0.0", "::")


class InterfaceConfigError(MrtmError):
    """Options under which the interface cannot be served safely; the message says which."""


@dataclass(frozen=True)
class ServeOptions:
    """``secret_file``: the operator secret (mrtm-keygen). ``names``: the host names
    browsers use besides loopback's. Beyond loopback, ``tls_cert`` (and ``tls_key`` unless
    the certificate file holds it) or ``trusted_network``. ``trusted_origins``: other
    origins (``scheme://host[:port]``) allowed to post, such as a relay in front of it."""
    secret_file: str
    host: str = "127.0.0.1"
    port: int = 8080
    names: tuple[str, ...] = ()
    tls_cert: str | None = None
    tls_key: str | None = None
    trusted_network: bool = False
    trusted_origins: tuple[str, ...] = ()

    def __post_init__(self):
        if not 0 <= self.port <= 65535:
            raise InterfaceConfigError(f"--port {self.port}: not a TCP port")
        if self.tls_key and not self.tls_cert:
            raise InterfaceConfigError("--tls-key needs --tls-cert")
        if not is_loopback(self.host) and not self.tls_cert and not self.trusted_network:
            raise InterfaceConfigError(
                f"--host {self.host or '(all)'} serves beyond loopback: give a certificate "
                f"(--tls-cert FILE [--tls-key FILE]) or say the network is trusted "
                f"(--trusted-network)")
        if self.host in _UNSPECIFIED and not self.names:
            raise InterfaceConfigError(
                f"--host {self.host or '(all)'}: name the host names the operators' browsers "
                f"use (--server-name NAME, one or more)")
        object.__setattr__(self, "names", tuple(_name(n) for n in self.names))
        object.__setattr__(self, "trusted_origins",
                           tuple(_origin(o) for o in self.trusted_origins))

    @property
    def scheme(self) -> str:
        return "https" if self.tls_cert else "http"

    def site(self) -> Site:
        names = set(LOOPBACK_NAMES) | set(self.names)
        if self.host not in _UNSPECIFIED:
            names.add(_name(self.host))
        return Site(frozenset(names), self.scheme, frozenset(self.trusted_origins))

    def tls_context(self) -> ssl.SSLContext | None:
        if not self.tls_cert:
            return None
        ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
        ctx.minimum_version = ssl.TLSVersion.TLSv1_2
        try:
            ctx.load_cert_chain(self.tls_cert, self.tls_key)
        except (OSError, ssl.SSLError) as exc:
            raise InterfaceConfigError(
                f"--tls-cert {self.tls_cert}" + (f" --tls-key {self.tls_key}" if self.tls_key
                                                  else "")
                + f": cannot load the certificate and its key: {exc}") from None
        return ctx

    def url(self, port: int) -> str:
        """The page's address as browsers should use it."""
        name = self.names[0] if self.names else self.host
        return f"{self.scheme}://{f'[{name}]' if ':' in name else name}:{port}/"


def _name(value: str) -> str:
    try:
        ipv6 = value.count(":") > 1 and not value.startswith("[")
        name, port = split_host(f"[{value}]" if ipv6 else value)
    except Refused:
        raise InterfaceConfigError(f"--server-name {value!r}: not a host name or address") \
            from None
    if port is not None:
        raise InterfaceConfigError(f"--server-name {value!r}: a name without a port")
    return name


def _origin(value: str) -> str:
    scheme, sep, authority = value.strip().lower().rstrip("/").partition("://")
    try:
        if not sep or scheme not in ("http", "https") or "/" in authority:
            raise Refused(400, "")
        split_host(authority)
    except Refused:
        raise InterfaceConfigError(f"--trusted-origin {value!r}: write it as "
                                   f"scheme://host[:port], e.g. https://guides.example:8443") \
            from None
    return f"{scheme}://{authority}"
