"""The team-bus wire format: catalogue calls, replies and announces as LCM structs.

Each catalogue method has its own request and reply struct (``lcmtypes/``, written by
mrtm-codegen), so every message is typed and lcm-spy decodes it. ``decode`` finds the
struct by the 8-byte LCM fingerprint that starts every message; anything else raises
``DecodeError`` with a reason the receiver counts.
"""
from __future__ import annotations

import hashlib
import io
import math
import struct

import mrtm_lcm
from mrtm import catalogue
from mrtm.catalogue import FIELD_TYPES, MappingError, Method, check_fields
from mrtm.core.calls import Reply, Request
from mrtm.core.errors import BadArguments, MrtmError
from mrtm.core.languages import SPOKEN
from mrtm.core.registry import Announce, Position
from mrtm.security.privacy import Unsealable, is_sealed, open_text, seal_text
from mrtm.timewin import from_iso, to_iso

__all__ = ["DecodeError", "Probe", "Ack", "decode", "encode_request", "encode_reply",
           "encode_ack", "encode_announce", "encode_probe", "wire_fingerprint", "check_lcm",
           "wire_fingerprints", "check_args", "Leaving", "ACCEPTED", "peek_header", "decode_exact",
           "MAX_ID", "seal_args", "open_args"]

#: Reply status of an ack: the provider took the request and is executing it.
ACCEPTED = -1
#: Longest request id (characters); a longer one cannot be a counter and is malformed.
MAX_ID = 128
#: Longest lease an announce may ask for; a longer (or NaN) one is malformed.
MAX_LEASE_S = 3600.0
_INT32 = (-2 ** 31, 2 ** 31 - 1)


class DecodeError(MrtmError, ValueError):
    """A message that cannot be taken; ``reason`` is the drop counter's key."""

    def __init__(self, reason: str, text: str, header=None):
        super().__init__(text)
        self.reason = reason
        #: the request header when the struct decoded but its arguments did not
        self.header = header


class Probe(tuple):
    """``(robot, utime)``: a robot asking everyone to announce now."""
    robot = property(lambda self: self[0])


class Ack(tuple):
    """``(request id, robot, status, error)`` on a caller's ack channel: status ACCEPTED
    (-1), the provider is executing the request; an error code, the request was refused
    before it reached a method (unknown interface or method, unreadable request): the
    call's final answer."""
    id = property(lambda self: self[0])
    robot = property(lambda self: self[1])
    status = property(lambda self: self[2])
    error = property(lambda self: self[3])

    @property
    def accepted(self) -> bool:
        return self.status == ACCEPTED


def _classes(m: Method):
    return getattr(mrtm_lcm, m.lcm_request), getattr(mrtm_lcm, m.lcm_reply)


def check_lcm(m: Method) -> None:
    """Raise MappingError naming the first field where the LCM structs and ``m`` differ."""
    try:
        req_cls, rep_cls = _classes(m)
    except AttributeError:
        raise MappingError(f"{m.qualname}: no LCM type mrtm_lcm.{m.lcm_request} "
                           "(regenerate the LCM types: make setup)") from None
    for part, cls, fields, head in (("request", req_cls, m.args, "mrtm_lcm.call_header_t"),
                                    ("reply", rep_cls, m.returns, "mrtm_lcm.reply_header_t")):
        check_fields(f"mrtm_lcm.{cls.__name__} ({part})",
                     dict(zip(cls.__slots__, cls.__typenames__)),
                     {"header": head, **{f.name: FIELD_TYPES[f.type][1] for f in fields}})


def wire_fingerprint(m: Method) -> str:
    """The catalogue signature and both LCM struct hashes of ``m``, as one short hash."""
    req_cls, rep_cls = _classes(m)
    raw = (catalogue.method_fingerprint(m).encode() + req_cls._get_packed_fingerprint()
           + rep_cls._get_packed_fingerprint())
    return hashlib.sha256(raw).hexdigest()[:16]


def wire_fingerprints(interfaces=None) -> dict[str, str]:
    """``qualname -> wire_fingerprint`` for the methods of ``interfaces`` (default all)."""
    return {m.qualname: wire_fingerprint(m) for m in catalogue.methods()
            if interfaces is None or m.interface in interfaces}


# -- encoding -----------------------------------------------------------------

def _to_lcm(m: Method, field: catalogue.Field, value):
    where = f"{m.qualname}: argument {field.name!r}"
    if field.type in ("string", "sealed"):
        if not isinstance(value, str):
            raise BadArguments(f"{where} must be a string, not {type(value).__name__}")
        return value
    if field.type == "int32":
        if isinstance(value, bool) or not isinstance(value, int) or \
                not _INT32[0] <= value <= _INT32[1]:
            raise BadArguments(f"{where} must be a 32-bit integer, not {value!r}")
        return value
    if field.type == "bool":
        if not isinstance(value, bool):
            raise BadArguments(f"{where} must be true or false, not {value!r}")
        return value
    if isinstance(value, str):   # time: ISO 8601 text is taken as it is, once checked
        try:
            from_iso(value)
        except ValueError as exc:
            raise BadArguments(f"{where}: {exc}") from None
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BadArguments(f"{where} must be a time (epoch seconds or ISO 8601), not {value!r}")
    return to_iso(float(value))


def _from_lcm(m: Method, field: catalogue.Field, value):
    if field.type == "time":
        try:
            return from_iso(value)
        except ValueError as exc:
            raise BadArguments(f"{m.qualname}: argument {field.name!r}: {exc}") from None
    return value


def check_args(m: Method, args) -> None:
    """BadArguments naming the first missing, unknown or ill-typed argument."""
    names = [f.name for f in m.args]
    for name in args:
        if name not in names:
            raise BadArguments(f"{m.qualname} takes no argument {name!r} "
                               f"(it takes: {', '.join(names) or 'none'})")
    for f in m.args:
        if f.name not in args:
            raise BadArguments(f"{m.qualname}: argument {f.name!r} is missing")
        _to_lcm(m, f, args[f.name])


def unsealed_args(m: Method, args) -> tuple[str, ...]:
    """The names of ``m``'s ``sealed`` arguments that hold a value in clear."""
    return tuple(f.name for f in m.args
                 if f.type == "sealed" and args.get(f.name) and not is_sealed(args[f.name]))


def _sealed_aad(m: Method, name: str, args) -> bytes:
    """What a sealed argument is bound to: its method and name, and the call's string
    arguments (the visitor's id, their tour), so it cannot be moved to another visitor."""
    parts = [m.qualname, name, *(str(args[f.name]) for f in m.args if f.type == "string")]
    return "|".join(parts).encode("utf-8", "surrogatepass")


def seal_args(m: Method, args, sealer) -> dict:
    """``args`` with every non-empty ``sealed`` argument sealed (one already sealed stays
    as it is); unchanged without a sealer (a team bus without a key)."""
    if sealer is None:
        return dict(args)
    return {k: seal_text(sealer, v, _sealed_aad(m, k, args))
            if v and any(f.name == k and f.type == "sealed" for f in m.args) and not is_sealed(v)
            else v for k, v in args.items()}


def open_args(m: Method, args, sealer) -> dict:
    """``args`` with every sealed argument opened (a plain one, from a caller on this robot
    or a team bus without a key, is taken as it is); BadArguments naming the argument that
    does not open with ``sealer`` (or arrived sealed where there is no key)."""
    out = dict(args)
    for f in m.args:
        value = args.get(f.name)
        if f.type != "sealed" or not is_sealed(value):
            continue
        if sealer is None:
            raise BadArguments(f"{m.qualname}: argument {f.name!r} is sealed and this robot "
                               "has no team key to open it")
        try:
            out[f.name] = open_text(sealer, value, _sealed_aad(m, f.name, args))
        except Unsealable as exc:
            raise BadArguments(f"{m.qualname}: argument {f.name!r}: {exc}") from None
    return out


def encode_request(req: Request, fingerprint: str, sealer=None) -> bytes:
    """The request struct; with ``sealer`` its ``sealed`` arguments are sealed."""
    m = catalogue.method(req.interface, req.method)
    check_args(m, req.args)
    args = seal_args(m, req.args, sealer)
    msg = _classes(m)[0]()
    h = msg.header
    h.id, h.caller, h.target = req.id, req.caller, req.target
    h.iface, h.method, h.fingerprint = req.interface, req.method, fingerprint
    h.deadline_utime = int(min(req.deadline, 2 ** 62 / 1e6) * 1e6)
    for f in m.args:
        setattr(msg, f.name, _to_lcm(m, f, args[f.name]))
    return msg.encode()


def encode_reply(m: Method, reply: Reply) -> bytes:
    msg = _classes(m)[1]()
    _fill_reply_header(msg.header, reply.id, reply.robot, reply.status, reply.error)
    for f in m.returns:
        if reply.ok and f.name in reply.result:
            setattr(msg, f.name, _to_lcm(m, f, reply.result[f.name]))
    return msg.encode()


def encode_ack(request_id: str, robot: str, status: int = ACCEPTED, error: str = "") -> bytes:
    """A bare ``reply_header_t`` for the caller's ack channel: ACCEPTED, or the error code
    of a request refused before it reached a method."""
    h = mrtm_lcm.reply_header_t()
    _fill_reply_header(h, request_id, robot, status, error)
    return h.encode()


def peek_header(data: bytes):
    """The ``call_header_t`` at the start of a request struct, known or of another build
    (LCM writes a nested struct without its fingerprint, right after the outer one), or
    None when the bytes are another known type or do not start like a request. Lets a
    refusal be addressed to a caller whose request cannot be decoded."""
    entries = _DECODERS.get(bytes(data[:8]), ())
    if len(data) < 8 or any(kind != "request" for kind, _, _ in entries):
        return None
    try:
        return mrtm_lcm.call_header_t._decode_one(_Exact(bytes(data[8:])))
    except (ValueError, struct.error, UnicodeDecodeError, IndexError, MemoryError,
            OverflowError):
        return None


def _fill_reply_header(h, rid, robot, status, error):
    h.id, h.robot, h.status, h.error = rid, robot, status, error[:1000]


def encode_announce(a: Announce, utime: int, leaving: bool = False) -> bytes:
    msg = mrtm_lcm.announce_t()
    msg.robot, msg.kind, msg.seq, msg.utime = a.robot_id, a.kind, a.seq, utime
    msg.lease_s = 0.0 if leaving else a.lease_s
    msg.available = a.available
    p = a.position
    msg.place, msg.floor, msg.x, msg.y = p.place, p.floor, p.x, p.y
    msg.catalogue_fp = a.catalogue_fingerprint
    msg.provides = sorted(a.provides)
    msg.n_provides = len(msg.provides)
    msg.methods = []
    for qualname, fp in sorted(a.fingerprints.items()):
        item = mrtm_lcm.method_fp_t()
        item.qualname, item.fingerprint = qualname, fp
        msg.methods.append(item)
    msg.n_methods = len(msg.methods)
    msg.superseded = list(a.superseded)
    msg.n_superseded = len(msg.superseded)
    msg.languages = list(a.languages)
    msg.n_languages = len(msg.languages)
    return msg.encode()


def encode_probe(robot: str, utime: int) -> bytes:
    msg = mrtm_lcm.probe_t()
    msg.robot, msg.utime = robot, utime
    return msg.encode()


# -- decoding -----------------------------------------------------------------

def _decoders():
    # LCM hashes field names and types, not struct names: methods with the same fields
    # (Escort.cancelTask, Navigation.cancelTask) share a fingerprint, so each fingerprint
    # maps to a list, told apart by the channel's Interface.method.
    table = {}
    for m in catalogue.methods():
        req_cls, rep_cls = _classes(m)
        table.setdefault(req_cls._get_packed_fingerprint(), []).append(("request", m, req_cls))
        table.setdefault(rep_cls._get_packed_fingerprint(), []).append(("reply", m, rep_cls))
    for kind, cls in (("announce", mrtm_lcm.announce_t), ("probe", mrtm_lcm.probe_t),
                      ("ack", mrtm_lcm.reply_header_t)):
        table.setdefault(cls._get_packed_fingerprint(), []).append((kind, None, cls))
    return table


_DECODERS = _decoders()


class _Exact(io.BytesIO):
    """A read buffer that fails a short read (LCM's generated Python decoders would take a
    truncated string as a shorter one)."""

    def read(self, n=-1):
        out = super().read(n)
        if n is not None and 0 <= n != len(out):
            raise struct.error(f"{n} bytes wanted at offset {self.tell() - len(out)}, "
                               f"{len(out)} left")
        return out


def decode_exact(cls, data: bytes):
    """``cls.decode(data)`` that also refuses a truncated message or trailing bytes
    (DecodeError "malformed"); the fingerprint must already be checked."""
    buf = _Exact(bytes(data))
    try:
        msg = cls.decode(buf)
    except (ValueError, struct.error, UnicodeDecodeError, IndexError, MemoryError,
            OverflowError) as exc:
        raise DecodeError("malformed", f"malformed {cls.__name__}: {exc}") from None
    if buf.tell() != len(data):
        raise DecodeError("malformed", f"malformed {cls.__name__}: "
                          f"{len(data) - buf.tell()} bytes after its end")
    return msg


def _pick(entries, channel: str | None):
    if len(entries) == 1 or channel is None:
        return entries[0]
    suffix = channel.split(".")[-2:]
    for entry in entries:
        m = entry[1]
        if m is not None and suffix == [m.interface, m.name]:
            return entry
    return entries[0]


def decode(data: bytes, channel: str | None = None):
    """``(kind, value)``: ``("request", (Request, fingerprint))``, ``("reply", Reply)``,
    ``("ack", Ack)``, ``("announce", Announce | Leaving)``, ``("probe", Probe)``.
    ``channel`` tells apart methods whose structs have the same layout; a request also
    names its method in its header. DecodeError otherwise."""
    if len(data) < 8:
        raise DecodeError("truncated", f"message of {len(data)} bytes has no LCM fingerprint")
    entries = _DECODERS.get(bytes(data[:8]))
    if entries is None:
        raise DecodeError("unknown_type", "not an mrtm message (unknown LCM fingerprint)")
    kind, m, cls = _pick(entries, channel)
    msg = decode_exact(cls, data)
    if kind in ("request", "reply"):
        _check_utf8(kind, m, msg, data)
    if kind == "request":
        if len(entries) > 1 and channel is None:    # same layout: the header says which
            m = next((e[1] for e in entries
                      if (e[1].interface, e[1].name) == (msg.header.iface, msg.header.method)), m)
        return kind, _request(m, msg)
    if kind == "reply":
        h = msg.header
        result = {f.name: _reply_value(m, f, getattr(msg, f.name)) for f in m.returns} \
            if h.status == 0 else {}
        return kind, Reply(h.id, h.robot, h.status, h.error, result)
    if kind == "ack":
        if msg.status == 0 or msg.status < ACCEPTED:
            raise DecodeError("malformed", f"bare reply header with status {msg.status}")
        return kind, Ack((msg.id, msg.robot, msg.status, msg.error))
    if kind == "probe":
        return kind, Probe((msg.robot, msg.utime))
    return kind, _announce(msg)


def _check_utf8(kind: str, m: Method, msg, data: bytes) -> None:
    """Strings on the wire are UTF-8. LCM's Python decoders replace bytes that are not
    with U+FFFD, so a text holding one is checked against the bytes that came: the struct
    encoded again differs from them where a replacement was made. A request's argument
    found so is BadArguments naming it (answered); anything else is malformed."""
    h = msg.header
    texts = {f"header {name}": getattr(h, name) for name in h.__slots__
             if isinstance(getattr(h, name), str)}
    fields = m.args if kind == "request" else m.returns
    texts.update({f.name: getattr(msg, f.name) for f in fields
                  if isinstance(getattr(msg, f.name), str)})
    suspects = [name for name, text in texts.items() if "\ufffd" in text]
    if not suspects or msg.encode() == bytes(data):
        return
    args = [n for n in suspects if not n.startswith("header ")]
    if kind == "request" and args and len(suspects) == len(args):
        raise DecodeError("bad_arguments", f"{m.qualname}: argument {args[0]!r} is not "
                          "UTF-8 text", h)
    raise DecodeError("malformed", f"{m.qualname} {kind}: {suspects[0]} is not UTF-8 text",
                      h if kind == "request" else None)


def _reply_value(m, f, value):
    if f.type != "time":
        return value
    try:
        return from_iso(value)
    except ValueError:
        raise DecodeError("malformed", f"{m.qualname} reply: {f.name!r} is not a time") from None


def _request(m: Method, msg):
    h = msg.header
    if (h.iface, h.method) != (m.interface, m.name):
        raise DecodeError("malformed", f"{m.lcm_request} names {h.iface}.{h.method}", h)
    if not h.id or not h.caller or len(h.id) > MAX_ID:
        raise DecodeError("malformed", f"{m.qualname} request without caller, or without "
                          f"an id of 1 to {MAX_ID} characters", h)
    try:
        args = {f.name: _from_lcm(m, f, getattr(msg, f.name)) for f in m.args}
    except BadArguments as exc:
        raise DecodeError("bad_arguments", str(exc), h) from None
    req = Request(h.id, h.caller, h.target, h.iface, h.method, args, h.deadline_utime / 1e6)
    return req, h.fingerprint


def _announce(msg):
    if not msg.robot:
        raise DecodeError("malformed", "announce without a robot id")
    if msg.lease_s == 0:
        return Leaving(msg.robot)
    if not 0 < msg.lease_s <= MAX_LEASE_S:   # also refuses NaN
        raise DecodeError("malformed", f"announce of {msg.robot}: lease {msg.lease_s} s")
    if not (math.isfinite(msg.x) and math.isfinite(msg.y)):
        raise DecodeError("malformed", f"announce of {msg.robot}: a position that is not a "
                          "finite number")
    if any(code not in SPOKEN for code in msg.languages):
        raise DecodeError("malformed", f"announce of {msg.robot}: a language the team does "
                          "not speak")
    try:
        return Announce(msg.robot, msg.kind, frozenset(msg.provides), msg.available,
                        Position(msg.place, msg.floor, msg.x, msg.y), msg.seq,
                        float(msg.lease_s), {i.qualname: i.fingerprint for i in msg.methods},
                        msg.catalogue_fp, tuple(msg.superseded), tuple(msg.languages))
    except ValueError as exc:
        raise DecodeError("malformed", f"announce of {msg.robot}: {exc}") from None


class Leaving(str):
    """The id of a robot whose announce says it is leaving now (lease 0)."""
