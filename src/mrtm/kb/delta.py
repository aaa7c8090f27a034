"""Deltas: what a peer robot lacks, in a compact line format (paper §5.3).

A delta is UTF-8 text, one record a line, fields separated by spaces::

    MRTMD2 <sender> <peer> <origin>              header: who sends, to whom, its origin
    V <origin>=<seq> ...                         the sender's version vector
    T <origin>=<seq> <tour> <content> <guide> <timestamp> <participant>...   a tour record
                                                 (=<seq>: of the sender's origin)
    F <subject> <predicate> <object>             a profile fact (users, the sender robot)

A term is a bare id (the data namespace), ``gt:name`` (the ontology), ``<full IRI>``, or
an N-Triples literal (``"34"^^xsd:integer``). Each tour record has its origin and sequence
(``mrtm.kb.tourlog``); the sender ships the records beyond what it knows the peer has (the
peer's version vector: learnt from the vectors in the peer's own deltas, from what was
sent to it, or handed in as ``peer_has`` by a caller that asked the peer), so with nothing
new the cost does not depend on history, with k new records it is O(k), and a record
reaches each robot once whatever path it takes. A record is a tour with its participants,
or an amendment with the participants a known tour gained later (rule 1). A user's
profile facts go once (``hasProfileKnowledge``); a profile fact added later goes then.
With nothing new for a peer that already knows this vector the delta is empty (0 bytes).
Importing it makes the peer infer, through the same ontology and rules, the knowledge the
sender has of those participants.
"""
from __future__ import annotations

import logging
import re
from datetime import datetime

from rdflib import BNode, Literal, URIRef
from rdflib.util import from_n3

from mrtm.kb.errors import DeltaError, KbError
from mrtm.kb.vocab import (GT, GUIDED_TOUR, HAS_CONTENT, HAS_PARTICIPANT,
                           HAS_PROFILE_KNOWLEDGE, HAS_TOUR_GUIDE, HAS_TOUR_KNOWLEDGE,
                           HAS_TOUR_PARTICIPANT, RDF, RDFS, TIMESTAMP, TYPE, USER, XSD,
                           is_schema)

log = logging.getLogger(__name__)

__all__ = ["export_delta", "import_delta", "MAGIC"]

MAGIC = "MRTMD2"
_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"(?:\^\^\S+|@[A-Za-z0-9-]+)?|\S+')
_LITERAL = re.compile(r'"(?:[^"\\]|\\.)*"(?:\^\^\S+|@[A-Za-z0-9-]+)?')
_BARE = re.compile(r"^[A-Za-z0-9_.\-]+$")
_ROBOT_PRIVATE = {GT.hasActivity, GT.hasParticipant, GT.hasTourKnowledge,
                  GT.hasProfileKnowledge, GT.atLocation}
_PREFIXES = (("gt:", str(GT)), ("rdfs:", str(RDFS)))
_ANNOTATIONS = {RDF.type, RDFS.label, RDFS.comment}


def _encode(kb, term) -> str:
    if isinstance(term, Literal):
        lit = term.n3()
        if term.datatype is not None and str(term.datatype).startswith(str(XSD)):
            lit = lit.replace(f"<{term.datatype}>", "xsd:" + str(term.datatype)[len(str(XSD)):])
        return lit
    text = str(term)
    for prefix, ns in (("", kb.ns),) + _PREFIXES:
        if text.startswith(ns) and _BARE.match(text[len(ns):]):
            return prefix + text[len(ns):]
    return f"<{text}>"


def _decode(kb, token: str):
    if token.startswith('"'):
        if not _LITERAL.fullmatch(token):
            raise ValueError(f"unterminated or malformed literal {token!r}")
        lex, sep, dt = token.rpartition('"^^xsd:')
        if sep:
            if not _BARE.match(dt):
                raise ValueError(f"bad datatype xsd:{dt}")
            token = f'{lex}"^^<{XSD}{dt}>'
        term = from_n3(token)
        if not isinstance(term, Literal):
            raise ValueError(f"not a literal: {token!r}")
        return term
    if token.startswith("<") and token.endswith(">") and len(token) > 2:
        return URIRef(token[1:-1])
    for prefix, ns in _PREFIXES:
        if token.startswith(prefix) and _BARE.match(token[len(prefix):]):
            return URIRef(ns + token[len(prefix):])
    if _BARE.match(token):
        return URIRef(kb.ns + token)
    raise ValueError(f"not a term: {token!r}")


def _profile(kb, subject, private=frozenset()) -> set:
    asserted, engine = kb.engine.asserted, kb.engine
    subject = engine.canonical(subject)       # so that the lookups below match by identity
    return {(subject, p, o) for p in engine.predicates(subject) if p not in private
            for o in engine.objects(subject, p)
            if (subject, p, o) in asserted and not isinstance(o, BNode)}


def _tour_lines(kb, p_iri, users: set, max_bytes):
    """T lines of the records the peer lacks (about ``max_bytes`` at most), the vector the
    peer has with them, and whether every record it lacked is in."""
    tours, facts = kb.tours_log, kb.engine.facts
    known = tours.peers.get(p_iri, {})
    lines, size, reached = [], 0, {}
    for origin, seq, (t, gained) in tours.after(known):
        if max_bytes is not None and size > max_bytes:
            # origins come in order: the ones before this are complete, this one reaches
            # its last record in, the later ones stay as the peer had them
            vector = {o: n if o < origin else min(n, reached.get(o, known.get(o, 0)))
                      for o, n in tours.have.items()}
            return lines, {o: n for o, n in vector.items() if n}, False
        reached[origin] = seq
        if (t, HAS_TOUR_GUIDE, p_iri) in facts:
            continue
        content, guide = kb._obj(t, HAS_CONTENT), kb._obj(t, HAS_TOUR_GUIDE)
        if content is None or guide is None:
            log.warning("tour %s lacks content or guide: not exported", t)
            continue
        people = kb.engine.objects(t, HAS_TOUR_PARTICIPANT)
        if gained:      # an amendment: the participants the tour gained (still there)
            people = [u for u in gained if u in people]
            if not people:
                continue
        stamp = kb._obj(t, TIMESTAMP)
        people = sorted(people, key=str)
        users.update(people)
        fields = ["T", f"{'' if origin == tours.origin else origin}={seq}",
                  _encode(kb, t), _encode(kb, content),
                  _encode(kb, guide), str(stamp) if stamp is not None else "-"]
        lines.append(" ".join(fields + [_encode(kb, u) for u in people]))
        size += len(lines[-1]) + 1
    return lines, dict(tours.have), True


def export_delta(kb, peer: str, participants=(), peer_has=None, max_bytes=None) -> bytes:
    """The delta of what ``peer`` lacks; from then on ``kb`` counts it as the peer's.
    With ``max_bytes``, tour records stop once about that many bytes are in (the
    profiles of their participants follow): the rest goes in the next delta."""
    if not _BARE.match(peer):
        raise KbError(f"peer id {peer!r} must be a bare id ([A-Za-z0-9_.-]+)")
    tours = kb.tours_log
    p_iri = kb.iri(peer)
    if peer_has is not None:
        tours.learn(p_iri, peer_has)
    me = kb.iri(kb.robot_id) if kb.robot_id else None
    facts = kb.engine.facts
    marks = []
    users = {kb.iri(u) for u in participants}
    if me is not None:
        users |= kb.engine.objects(me, HAS_PARTICIPANT)
    sent = kb.sent.setdefault(peer, {})
    pending = []
    lines, vector, complete = _tour_lines(kb, p_iri, users, max_bytes)
    subjects = [(me, _ROBOT_PRIVATE)] if me is not None else []
    subjects += [(u, frozenset()) for u in sorted(users, key=str) if u != p_iri]
    for subject, private in subjects:
        if subject not in sent and (p_iri, HAS_PROFILE_KNOWLEDGE, subject) in facts:
            continue
        new = _profile(kb, subject, private) - sent.get(subject, set())
        for s, p, o in sorted(new, key=lambda t: (str(t[1]), str(t[2]))):
            pred = "a" if p == TYPE else _encode(kb, p)
            lines.append(f"F {_encode(kb, s)} {pred} {_encode(kb, o)}")
        if new:
            pending.append((subject, new))
            if subject != me:
                marks.append((p_iri, HAS_PROFILE_KNOWLEDGE, subject))
    if not lines and (peer_has is not None or tours.told.get(p_iri) == tours.version):
        return b""
    if marks:
        kb.add(marks)
    for subject, new in pending:
        sent.setdefault(subject, set()).update(new)
    tours.learn(p_iri, vector)
    if complete:
        tours.told[p_iri] = tours.version
    header = f"{MAGIC} {kb.robot_id or '-'} {peer} {tours.origin}"
    vector_line = "V" + "".join(f" {o}={n}" for o, n in sorted(vector.items()))
    return ("\n".join([header, vector_line] + lines) + "\n").encode("utf-8")


def _record_key(token: str, sender_origin: str) -> tuple[str, int]:
    origin, sep, seq = token.rpartition("=")
    origin = origin or sender_origin
    if not sep or not _BARE.match(origin) or not seq.isdigit() or int(seq) < 1:
        raise ValueError(f"expected origin=sequence, got {token!r}")
    return origin, int(seq)


def _parse(kb, data: bytes):
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DeltaError(f"delta is not UTF-8 (byte {exc.start})", line=None) from exc
    rows = text.splitlines()
    head = rows[0].split() if rows else []
    if len(head) != 4 or head[0] != MAGIC or not _BARE.match(head[3]):
        raise DeltaError(f"delta line 1: expected '{MAGIC} <sender> <peer> <origin>', got "
                         f"{rows[0]!r}" if rows else "delta line 1: empty", line=1)
    sender, peer = head[1], head[2]
    vector: dict[str, int] = {}
    tours, facts = [], []
    for n, row in enumerate(rows[1:], start=2):
        if not row.strip():
            continue
        tokens = _TOKEN.findall(row)
        try:
            if tokens[0] == "V":
                for token in tokens[1:]:
                    origin, seq = _record_key(token, head[3])
                    vector[origin] = seq
            elif tokens[0] == "T" and len(tokens) >= 6:
                key = _record_key(tokens[1], head[3])
                t, c, g = (_decode(kb, x) for x in tokens[2:5])
                stamp = tokens[5]
                if stamp != "-":
                    datetime.fromisoformat(stamp)
                people = [_decode(kb, x) for x in tokens[6:]]
                terms = [t, c, g] + people
                if not all(isinstance(x, URIRef) and not is_schema(x) for x in terms):
                    raise ValueError("tour, content, guide and participants must be IRIs")
                tours.append((key, t, c, g, stamp, people))
            elif tokens[0] == "F" and len(tokens) == 4:
                s = _decode(kb, tokens[1])
                p = TYPE if tokens[2] == "a" else _decode(kb, tokens[2])
                o = _decode(kb, tokens[3])
                if not isinstance(s, URIRef) or not isinstance(p, URIRef) or o is None:
                    raise ValueError("subject and predicate must be IRIs")
                if (p not in _ANNOTATIONS and is_schema(p)) or (p == TYPE and is_schema(o)):
                    raise ValueError("schema triples are not allowed in a delta")
                facts.append((s, p, o))
            else:
                raise ValueError("expected 'V origin=seq...', 'T origin=seq tour content guide "
                                 "timestamp participant...' or 'F subject predicate object'")
        except (ValueError, TypeError, KeyError, IndexError) as exc:
            raise DeltaError(f"delta line {n}: {exc}: {row!r}", line=n) from exc
    return sender, peer, vector, tours, facts


def import_delta(kb, data: bytes) -> list[tuple]:
    """Apply a delta; return the facts new to the closure. DeltaError leaves kb unchanged."""
    if not data or not data.strip():
        return []
    sender, peer, vector, tours, facts = _parse(kb, data)
    if kb.robot_id and peer != kb.robot_id:
        raise DeltaError(f"delta line 1: delta is for {peer!r}, this is {kb.robot_id!r}", line=1)
    log_ = kb.tours_log
    me = kb.iri(kb.robot_id) if kb.robot_id else None
    s_iri = kb.iri(sender) if sender != "-" else None
    triples = list(facts)
    records = []
    for key, t, c, g, stamp, people in tours:
        if log_.has(*key):
            continue            # had it already, by another path
        records.append((key, t, people))
        triples += [(t, TYPE, GUIDED_TOUR), (t, HAS_CONTENT, c),
                    (t, HAS_TOUR_GUIDE, g)]
        if stamp != "-":
            triples.append((t, TIMESTAMP, _stamp(stamp)))
        triples += [(t, HAS_TOUR_PARTICIPANT, u) for u in people]
        if me is not None:
            triples.append((me, HAS_TOUR_KNOWLEDGE, t))
    users = {s for s, p, o in facts if p == TYPE and o == USER}
    triples += [(r, HAS_PROFILE_KNOWLEDGE, u) for u in users for r in (me, s_iri)
                if r is not None and r != u]
    new = kb.add_records(triples, records)
    for origin, seq in vector.items():
        log_.grow(origin, seq)
    if s_iri is not None:
        log_.learn(s_iri, vector)
        if log_.covers(vector):
            log_.told[s_iri] = log_.version
        back = kb.sent.setdefault(sender, {})
        for fact in facts:
            back.setdefault(fact[0], set()).add(fact)
    log.debug("imported %d of %d tour records and %d profile facts from %s", len(records),
              len(tours), len(facts), sender)
    return new


def _stamp(text: str) -> Literal:
    return Literal(text, datatype=XSD.dateTime)
