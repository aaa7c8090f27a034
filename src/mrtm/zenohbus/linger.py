"""Zenoh's TCP links must not linger: one unreachable robot would silence the others.

Zenoh 1.10 sets ``SO_LINGER`` to 10 s on every TCP (and TLS) link's socket, a constant
fixed when the library is built (``TCP_LINGER_TIMEOUT``; a setting is proposed upstream).
When a link's lease runs out because its peer is unreachable (a robot cut off, or switched
off without a goodbye), its socket still holds data the peer never acknowledged, so the
``close`` that drops the link blocks the runtime thread calling it until the data goes
through or 10 s pass. Zenoh drops a peer's links on its receive runtime, which has two
threads, and one peer is usually two links (each side connects): both threads block, and
the process hears no robot at all, the live ones included, until the cut heals or 10 s
pass (``docs/limits.md`` has the figures).

The fix is the one the operating system offers: as each link comes up, its socket's
``SO_LINGER`` is cleared, so ``close`` returns at once and the kernel still sends what is
queued, in the background. The socket is found by the link's two addresses in
``/proc/self/net/tcp`` (and ``tcp6``), then among this process's descriptors by its inode;
the option is set on Zenoh's own descriptor with ``setsockopt`` (a Python socket object made
on a duplicate would change the blocking mode the duplicate shares with it).
"""
from __future__ import annotations

import ctypes
import ipaddress
import logging
import os
import socket
import struct

__all__ = ["address_of", "clear_linger", "socket_fd", "tcp_sockets"]

log = logging.getLogger(__name__)

_STREAMED = ("tcp", "tls")
_libc = ctypes.CDLL(None, use_errno=True)
#: ``struct linger`` with ``l_onoff = 0``: a plain close.
_NO_LINGER = ctypes.create_string_buffer(struct.pack("ii", 0, 0), 8)

Address = tuple[str, int]


def _host(text: str) -> str:
    ip = ipaddress.ip_address(text)
    if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
        ip = ip.ipv4_mapped
    return str(ip)


def address_of(locator: str) -> Address | None:
    """``(host, port)`` of a Zenoh link locator (``tcp/10.1.0.2:7447``, ``tls/[::1]:7447``),
    None for one that is not a TCP stream (udp, quic, unix sockets)."""
    proto, _, rest = locator.partition("/")
    if proto not in _STREAMED:
        return None
    host, _, port = rest.partition("?")[0].rpartition(":")
    try:
        return _host(host.strip("[]")), int(port)
    except ValueError:
        return None


def _proc_address(field: str) -> Address:
    """An address of ``/proc/net/tcp``: hex host (32-bit words in host byte order), hex port."""
    host, port = field.split(":")
    raw = bytes.fromhex(host)
    raw = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
    return _host(str(ipaddress.ip_address(raw))), int(port, 16)


def tcp_sockets() -> dict[tuple[Address, Address], int]:
    """``(local, remote) -> inode`` of the TCP sockets of this network namespace."""
    found = {}
    for table in ("/proc/self/net/tcp", "/proc/self/net/tcp6"):
        try:
            with open(table) as f:
                next(f)
                for line in f:
                    cols = line.split()
                    found[(_proc_address(cols[1]), _proc_address(cols[2]))] = int(cols[9])
        except FileNotFoundError:       # no IPv6 in this namespace
            continue
    return found


def _fd_of(inode: int) -> int | None:
    target = f"socket:[{inode}]"
    for name in os.listdir("/proc/self/fd"):
        try:
            if os.readlink(f"/proc/self/fd/{name}") == target:
                return int(name)
        except OSError:                 # closed since the listing
            continue
    return None


def socket_fd(src: str, dst: str) -> int | None:
    """This process's descriptor of the TCP socket from ``src`` to ``dst`` (link
    locators); None when it has none (the link is gone, or is not TCP)."""
    want = address_of(src), address_of(dst)
    if None in want:
        return None
    inode = tcp_sockets().get(want)
    return _fd_of(inode) if inode else None


def clear_linger(src: str, dst: str) -> bool:
    """Clear ``SO_LINGER`` on this process's TCP socket from ``src`` to ``dst`` (link
    locators); False when it has no such socket."""
    fd = socket_fd(src, dst)
    if fd is None:
        return False
    if _libc.setsockopt(fd, socket.SOL_SOCKET, socket.SO_LINGER, _NO_LINGER, 8) != 0:
        log.warning("zenoh link %s -> %s: SO_LINGER not cleared: %s", src, dst,
                    os.strerror(ctypes.get_errno()))
        return False
    return True
