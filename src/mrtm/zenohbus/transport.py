"""The team bus over Zenoh (PyPI ``eclipse-zenoh``, peer mode, no router), for where LCM
multicast cannot reach: Wi-Fi that drops multicast, several subnets, a VPN.

``zenoh:?listen=tcp/0.0.0.0:7447&connect=tcp/10.1.0.2:7447,tcp/10.1.0.3:7447``

* ``listen``: endpoints this process accepts peers on; ``connect``: other robots' listen
  endpoints (comma-separated, ``tcp|udp|tls|quic/HOST:PORT``). Peers tell each other whom
  they know (gossip), so every process ends up linked to every other it can reach. An
  unreachable peer is no error: the connection is retried in the background.
* A robot's processes (its MRTM, its tour guide) share its config: the first listens on the
  port given, a later one finding it taken on the next free one of the ``PORT_RANGE`` ports
  after it (open them all), and connects to the first. Every process connects to the first
  ``ROBOT_PROCESSES`` ports of each robot in ``connect`` (a robot's MRTM and its guide), and
  Zenoh retries those links until they are up, after any cut. Other processes (a
  ``mrtm-team`` watcher) are linked by gossip, which Zenoh renews only when a new link
  brings news of them.
* ``tls=DIR`` links with TLS and mutual authentication (endpoints ``tls/HOST:PORT``): ``DIR``
  holds the team's CA certificate ``ca.pem`` and this robot's certificate and key,
  ``robot.pem`` and ``robot.key``, signed by that CA; a peer without a certificate of the
  team's CA is refused before it says a word (``mrtm-keygen tls`` makes them). TCP links
  carry the bus in clear, its signatures aside: on a network others share, use this.
* ``scout=multicast`` turns Zenoh's multicast scouting on (off by default: Zenoh is here for
  networks where multicast does not work). ``key=ROOT`` (default ``mrtm``) is the root of the
  key expressions, so that two teams can share one Zenoh network.

Channels and key expressions: channel ``C`` travels as the key ``ROOT/C``, one chunk (a
channel holds no ``/`` and none of Zenoh's special characters ``*$?#``). A subscription
pattern's literal prefix ``P`` (the regex up to its first special character) is declared as
``ROOT/P$*``, or ``ROOT/P`` when the whole pattern is literal, so Zenoh routes to a process
only what may match; the regex then selects exactly. Payloads are the same bytes as on LCM
(the LCM struct and its signature trailer).
"""
from __future__ import annotations

import atexit
import ipaddress
import json
import logging
import os
import queue
import re
import threading
from dataclasses import dataclass
from urllib.parse import parse_qs

from mrtm.core.errors import ConfigError
from mrtm.teambus.transport import (MAX_MESSAGE_BYTES, RECEIVE_QUEUE, BusCounters,
                                    BusError, deliver)
from mrtm.zenohbus.linger import clear_linger

__all__ = ["ZenohOptions", "ZenohTransport", "parse_url", "check_url", "open_transport",
           "key_of", "key_expr_of", "SCHEMES"]

log = logging.getLogger(__name__)

SCHEMES = ("zenoh",)
DEFAULT_ROOT = "mrtm"
_KEYS = ("listen", "connect", "scout", "key", "tls")
#: The files of a ``tls=DIR``: the team CA's certificate, the robot's certificate and key.
TLS_FILES = ("ca.pem", "robot.pem", "robot.key")
_ENDPOINT = re.compile(r"(tcp|udp|tls|quic)/(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9.-]+):(\d{1,5})")
_NOT_IN_KEY = re.compile(r"[/*$?#\s]")
#: Milliseconds ``open`` waits for the listed peers before going on without them.
CONNECT_WAIT_MS = 500
#: Batches a link's transmit queue holds (Zenoh's most; messages that find the link busy
#: share one): a burst waits there, not dropped.
TX_QUEUE_BATCHES = 16
#: Milliseconds a link may go unheard before Zenoh closes it (its default is 10 s; a
#: keep-alive goes every quarter of it). A link that outlives a cut waits for TCP's
#: retransmission, whose back-off doubles: after a 6 s cut the first packet through came
#: up to 6.4 s after the heal. A link closed within the cut is opened again on the next
#: connect retry (CONNECT_RETRY_MAX_MS): a robot is heard again within about 2 s of a heal.
LINK_LEASE_MS = 3000
#: The longest wait between two tries to open a link.
CONNECT_RETRY_MAX_MS = 2000
#: A robot's later processes listen on the next of this many ports after the given one.
PORT_RANGE = 9
#: The processes of a robot every other process links to by address (its MRTM and its tour
#: guide, on the robot's port and the next): Zenoh retries those links for ever, while a link
#: it found by gossip is not made again once lost unless a new link brings news of it.
ROBOT_PROCESSES = 2
_SPECIAL = set(".^$*+?{}[]|()\\")


@dataclass(frozen=True)
class ZenohOptions:
    listen: tuple[str, ...] = ()
    connect: tuple[str, ...] = ()
    scout: bool = False
    root: str = DEFAULT_ROOT
    #: the folder of TLS_FILES, "" for none (mutual TLS on tls/ endpoints)
    tls: str = ""


def parse_url(url: str) -> ZenohOptions:
    """The options of a ``zenoh:`` URL; ConfigError naming the bad part."""
    if not url.startswith("zenoh:"):
        raise ConfigError(f"not a zenoh: URL: {url!r}")
    rest = url[len("zenoh:"):]
    if rest.startswith("//"):
        rest = rest[2:]
    if rest and not rest.startswith("?"):
        raise ConfigError(f"{url!r}: a zenoh URL is zenoh:?listen=...&connect=..., with the "
                          "endpoints in its query")
    query = parse_qs(rest[1:], keep_blank_values=True, strict_parsing=False) if rest else {}
    for name in query:
        if name not in _KEYS:
            raise ConfigError(f"{url!r}: unknown option {name!r} (known: {', '.join(_KEYS)})")
    endpoints = {}
    for name in ("listen", "connect"):
        items = [e.strip() for v in query.get(name, []) for e in v.split(",") if e.strip()]
        for e in items:
            m = _ENDPOINT.fullmatch(e)
            if m is None or not 0 < int(m.group(3)) < 65536:
                raise ConfigError(f"{url!r}: {name} endpoint {e!r} is not PROTO/HOST:PORT "
                                  "(tcp/10.1.0.2:7447; tcp, udp, tls or quic)")
        endpoints[name] = tuple(items)
    scout = query.get("scout", ["off"])[-1]
    if scout not in ("off", "multicast"):
        raise ConfigError(f"{url!r}: scout is 'multicast' or 'off', not {scout!r}")
    root = query.get("key", [DEFAULT_ROOT])[-1]
    if not re.fullmatch(r"[A-Za-z0-9_-]+", root):
        raise ConfigError(f"{url!r}: key {root!r}: letters, digits, _ and - only")
    tls = query.get("tls", [""])[-1]
    if tls:
        missing = [f for f in TLS_FILES if not os.path.isfile(os.path.join(tls, f))]
        if missing:
            raise ConfigError(f"{url!r}: tls={tls}: no {', '.join(missing)} there (make "
                              "them with: mrtm-keygen tls)")
        plain = [e for e in endpoints["listen"] + endpoints["connect"]
                 if not e.startswith("tls/")]
        if plain:
            raise ConfigError(f"{url!r}: with tls, every endpoint is tls/HOST:PORT, not "
                              f"{plain[0]!r}")
    return ZenohOptions(endpoints["listen"], endpoints["connect"], scout == "multicast", root,
                        tls)


def check_url(url: str) -> None:
    parse_url(url)


def open_transport(url: str) -> "ZenohTransport":
    return ZenohTransport(url)


def key_of(root: str, channel: str) -> str:
    """The key a channel travels as; BusError when it cannot be one chunk of a key."""
    if not channel or _NOT_IN_KEY.search(channel):
        raise BusError(f"channel {channel[:80]!r} cannot travel on Zenoh (empty, or with "
                       "'/', '*', '$', '?', '#' or a space)")
    return f"{root}/{channel}"


def _literal_prefix(pattern: str) -> tuple[str, bool]:
    """``(prefix, whole)``: the literal start of a regex, and whether it is all literal."""
    out, i = [], 0
    while i < len(pattern):
        ch = pattern[i]
        if ch == "\\" and i + 1 < len(pattern) and not pattern[i + 1].isalnum():
            out.append(pattern[i + 1])
            i += 2
            continue
        if ch in _SPECIAL:
            return "".join(out), False
        out.append(ch)
        i += 1
    return "".join(out), True


def key_expr_of(root: str, pattern: str) -> str:
    """The key expression that covers every channel a subscription pattern matches."""
    prefix, whole = _literal_prefix(pattern)
    if _NOT_IN_KEY.search(prefix):      # not a channel Zenoh can carry: narrow no further
        return f"{root}/*"
    if whole:
        return f"{root}/{prefix}" if prefix else f"{root}/*"
    return f"{root}/{prefix}$*" if prefix else f"{root}/*"


def _local(endpoint: str) -> str:
    """A listen endpoint as this host's other processes reach it."""
    proto, _, rest = endpoint.partition("/")
    host, _, port = rest.rpartition(":")
    try:
        if ipaddress.ip_address(host.strip("[]")).is_unspecified:
            host = "127.0.0.1"
    except ValueError:
        pass
    return f"{proto}/{host}:{port}"


def _shifted(endpoint: str, by: int) -> str:
    head, _, port = endpoint.rpartition(":")
    return f"{head}:{int(port) + by}"


def _config(zenoh, opts: ZenohOptions, listen: tuple[str, ...], connect: tuple[str, ...]):
    c = zenoh.Config()
    c.insert_json5("mode", '"peer"')
    c.insert_json5("listen/endpoints", json.dumps(list(listen)))
    c.insert_json5("connect/endpoints", json.dumps(list(connect)))
    c.insert_json5("connect/timeout_ms", str(CONNECT_WAIT_MS))
    c.insert_json5("connect/exit_on_failure", "false")
    c.insert_json5("connect/retry", "{period_init_ms: 250, "
                   f"period_max_ms: {CONNECT_RETRY_MAX_MS}, period_increase_factor: 2}}")
    c.insert_json5("transport/link/tx/lease", str(LINK_LEASE_MS))
    # puts drop rather than block (ZenohTransport.publish): a queue of 16 batches a link
    # (Zenoh's default is 2, allocated as needed) keeps a burst on a healthy link whole
    c.insert_json5("transport/link/tx/queue/size/data", str(TX_QUEUE_BATCHES))
    c.insert_json5("scouting/multicast/enabled", "true" if opts.scout else "false")
    if opts.tls:
        ca, cert, key = (json.dumps(os.path.abspath(os.path.join(opts.tls, f)))
                         for f in TLS_FILES)
        c.insert_json5("transport/link/tls", "{"
                       f"root_ca_certificate: {ca}, listen_certificate: {cert}, "
                       f"listen_private_key: {key}, connect_certificate: {cert}, "
                       f"connect_private_key: {key}, enable_mtls: true, "
                       "verify_name_on_connect: true}")
    return c


class ZenohTransport:
    """A Zenoh session in peer mode on the options of ``url``; handlers run on one receive
    thread of this transport, one message at a time."""

    def __init__(self, url: str):
        import zenoh       # here, so that LCM-only processes never load it

        self.url = url
        self.options = parse_url(url)
        self.counters = BusCounters()
        self._zenoh = zenoh
        self._session = self._open()
        #: links whose socket was set not to linger (mrtm.zenohbus.linger: why)
        self.unlingered = 0
        self._links_listener = self._session.info.declare_link_events_listener(
            self._on_link, history=True)
        self._subs = []
        self._inbox: queue.Queue = queue.Queue(RECEIVE_QUEUE)
        self._closed = False
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._run, daemon=True, name="zenoh-rx")
        self._thread.start()
        # closed before the interpreter waits for its threads: zenoh's callback thread is
        # not a daemon and ends only with the session (an atexit close would come too late)
        getattr(threading, "_register_atexit", atexit.register)(self.close)

    def _open(self):
        """The session: listening on the given endpoints, or, when another process of this
        robot holds them, on the next free ports, connected to that process too."""
        zenoh, opts = self._zenoh, self.options
        robots = tuple(_shifted(e, i) for e in opts.connect for i in range(ROBOT_PROCESSES))
        for shift in range(PORT_RANGE + 1 if opts.listen else 1):
            listen = tuple(_shifted(e, shift) for e in opts.listen)
            own = tuple(_local(_shifted(e, i)) for e in opts.listen
                        for i in range(min(shift, ROBOT_PROCESSES)))
            connect = tuple(dict.fromkeys(robots + own))
            try:
                session = zenoh.open(_config(zenoh, opts, listen, connect))
            except zenoh.ZError as exc:
                if "already in use" in str(exc):
                    continue
                raise BusError(f"cannot open the Zenoh team bus {self.url!r}: {exc}") from None
            self.listening = listen
            if shift:
                log.info("zenoh: %s taken (another process of this robot): listening on %s",
                         ", ".join(opts.listen), ", ".join(listen))
            return session
        raise BusError(f"cannot open the Zenoh team bus {self.url!r}: {opts.listen[0]} and "
                       f"the {PORT_RANGE} ports after it are all taken")

    def _on_link(self, event) -> None:
        """A link came up (or went): its socket is set not to linger (mrtm.zenohbus.linger)."""
        if event.kind != self._zenoh.SampleKind.PUT:
            return
        src, dst = str(event.link.src), str(event.link.dst)
        try:
            if clear_linger(src, dst):
                self.unlingered += 1
            else:
                log.debug("zenoh link %s -> %s: no TCP socket of it to unlinger", src, dst)
        except Exception:  # on Zenoh's thread: never let it raise there
            log.exception("zenoh link %s -> %s: unlingering its socket", src, dst)

    # -- the transport contract -------------------------------------------------------

    def publish(self, channel: str, data: bytes) -> None:
        if self._closed:
            raise BusError(f"publish on {channel}: the Zenoh team bus is closed")
        key = key_of(self.options.root, channel)
        self.counters.count_sent(channel, len(data))
        try:
            # DROP: a message that finds the queue toward one peer full is lost to that
            # peer only, as a datagram is on LCM (the protocol resends what matters).
            # BLOCK would hold the publisher, and every robot it talks to, for as long as
            # the slowest peer takes (up to 5 s before Zenoh closes that link): measured
            # with one robot's link at 20 kbit/s, the others went 1.2 s unheard.
            # Not express: Zenoh batches what finds the link busy, so a burst takes a batch
            # or two of the queue. Express took a batch a message: with the CPU busy (the
            # whole suite on 2 cores) the link's thread fell 1 ms behind a burst of 40,
            # and what passed the 16 batches was dropped (1 run in 8). Measured the same
            # run on loopback: round trip p50 0.31 ms either way.
            self._session.put(key, bytes(data),
                              congestion_control=self._zenoh.CongestionControl.DROP)
        except self._zenoh.ZError as exc:
            raise BusError(f"publish on {channel}: {exc}") from None

    def subscribe(self, pattern: str, handler) -> None:
        regex = re.compile(pattern)
        entry = (regex, handler)
        inbox = self._inbox

        def on_sample(sample, entry=entry):
            if len(sample.payload) > MAX_MESSAGE_BYTES:   # not copied, queued nor verified
                self.counters.drop("oversized")
                return
            try:
                inbox.put_nowait((entry, str(sample.key_expr), sample.payload.to_bytes()))
            except queue.Full:                          # handlers this far behind: LCM's way
                self.counters.drop("queue_full")
        sub = self._session.declare_subscriber(key_expr_of(self.options.root, pattern),
                                               on_sample)
        with self._lock:
            self._subs.append(sub)

    def close(self) -> None:
        with self._lock:
            if self._closed:
                return
            self._closed = True
            subs, self._subs = self._subs + [self._links_listener], []
        for sub in subs:
            try:
                sub.undeclare()
            except self._zenoh.ZError:
                pass
        try:
            self._session.close()
        except self._zenoh.ZError:
            log.debug("zenoh session close", exc_info=True)
        self._inbox.put(None)          # (blocks while full: the receive loop drains it)
        if self._thread is not threading.current_thread():
            self._thread.join(2)

    # -- what it is linked to ---------------------------------------------------------

    def links(self) -> list[str]:
        """The remote endpoints this process has a link to now."""
        return sorted(str(link.dst) for link in self._session.info.links())

    def missing(self) -> list[str]:
        """The ``connect`` endpoints with no link now (by address and port)."""
        linked = {_addr(e) for e in self.links()}
        return [e for e in self.options.connect if _addr(e) not in linked]

    def _run(self) -> None:
        root = self.options.root + "/"
        while True:
            item = self._inbox.get()
            if item is None:
                return
            (regex, handler), key, data = item
            channel = key[len(root):] if key.startswith(root) else key
            if not regex.fullmatch(channel):
                continue
            deliver(handler, channel, data, self.counters)


def _addr(endpoint: str) -> str:
    """``HOST:PORT`` of an endpoint or link address, the protocol dropped."""
    return endpoint.partition("/")[2] if "/" in endpoint else endpoint
