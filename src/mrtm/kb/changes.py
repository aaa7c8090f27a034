"""Content that changes while the robots run (plain Python).

A **change** adds, replaces or retires content items. An operator makes it
(``mrtm-kb publish``, or the Robot Guide Interface's form) and signs it with their own
identity (Ed25519, roster kind ``operator``); each guide checks that signature against the
team roster, so a change keeps its author's proof however many guides pass it on.

* A change is numbered per author: ``(author, seq)``, seq 1, 2, 3 ... A guide takes an
  author's changes in that order; its **version** is the last seq it took of each author
  (a version vector).
* Its Turtle holds whole items: every triple of each item it names replaces what the
  guide had of that item. ``retire`` names items no guide tells again. What a visitor heard
  of an item before it changed still counts as heard (tours name the item, not its text).
* Only deltas travel: a guide says what it has (``ContentHave``, every ``HAVE_EVERY_S`` and
  when its version moves), and whoever has more sends the changes beyond it. So a guide
  that was down, or a newcomer, catches up from any guide.

``ContentLog`` is one guide's side: the changes it took (kept, ``MAX_KEPT``, and written to
a file when one is given, checked again when read back), the version, and which changes to
send for a ``ContentHave``. ``apply_change`` puts one into a knowledge base.
"""
from __future__ import annotations

import json
import logging
import os
import threading
from collections import Counter
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Container, Iterable, Mapping

from rdflib import Literal, URIRef

from mrtm.core.ids import ID
from mrtm.core.languages import SPOKEN
from mrtm.kb.errors import KbError
from mrtm.kb.tbox import parse_turtle
from mrtm.kb.vocab import DATA, GT, RDF, RDFS

__all__ = ["ContentChange", "ContentHave", "ContentLog", "ChangeError", "check_items",
           "item_turtle",
           "apply_change", "roster_verifier", "MAX_TURTLE_BYTES", "HAVE_EVERY_S",
           "MAX_KEPT", "ITEM_PREDICATES"]

log = logging.getLogger(__name__)

#: The longest Turtle one change carries (a change travels as one team-bus message).
MAX_TURTLE_BYTES = 48 * 1024
#: The most items one change retires.
MAX_RETIRED = 256
#: Seconds between two ``ContentHave`` of a guide (and one on every change it takes).
HAVE_EVERY_S = 10.0
#: How many changes a guide keeps to pass on; one further behind restarts with the
#: building's current content file.
MAX_KEPT = 1000
#: Changes kept while an earlier one of the same author is missing.
MAX_PENDING = 64
#: The most changes sent for one ``ContentHave`` (the rest on its next one).
SEND_PER_HAVE = 16
#: What a change may say of an item: nothing else (not robots, visitors, tours or places).
ITEM_PREDICATES = frozenset({RDF.type, RDFS.label, GT.hasMetadata, GT.onLocation,
                             GT.tourInformation, GT.hasDetails})
_PREFIX = "mrtm-content-change/1"


class ChangeError(KbError):
    """A change that cannot be taken; the message names why."""


@dataclass(frozen=True)
class ContentChange:
    """``author``'s ``seq``-th change for ``team``, made at ``utime`` (µs since the epoch);
    ``signature``: the author's Ed25519 signature of ``body()``."""
    team: str
    author: str
    seq: int
    utime: int
    turtle: str = ""
    retire: tuple[str, ...] = ()
    signature: bytes = field(default=b"", repr=False)

    @property
    def key(self) -> tuple[str, int]:
        return self.author, self.seq

    def body(self) -> bytes:
        """What the author signs."""
        return json.dumps({"kind": _PREFIX, "team": self.team, "author": self.author,
                           "seq": self.seq, "utime": self.utime, "turtle": self.turtle,
                           "retire": list(self.retire)},
                          sort_keys=True, separators=(",", ":"), ensure_ascii=False).encode()

    def signed(self, identity) -> "ContentChange":
        """This change signed by ``identity`` (``mrtm.security.identity.Identity``), which
        must be its author."""
        if identity.name != self.author:
            raise ChangeError(f"{identity.name} cannot sign a change of {self.author}")
        return replace(self, signature=identity.key.sign(self.body()))

    def summary(self) -> str:
        return f"{self.author}#{self.seq}"


@dataclass(frozen=True)
class ContentHave:
    """What ``robot`` has: the last seq of each author (``ask``: an operator's tool asking
    every guide to say what it has, wanting no change sent)."""
    robot: str
    version: tuple[tuple[str, int], ...] = ()
    ask: bool = False


def check_items(turtle: str, places: Container[str] | None = None,
                retire: Iterable[str] = ()) -> tuple[frozenset[str], list[tuple]]:
    """The ids of the items ``turtle`` describes and its triples; ChangeError naming the
    first problem: malformed Turtle, a subject that is not a content item in the data
    namespace, a property items do not have, an item without a place, a topic or a text,
    a text in a language the team does not speak, or (with ``places``) a place the
    building does not have."""
    if len(turtle.encode()) > MAX_TURTLE_BYTES:
        raise ChangeError(f"the change's Turtle is {len(turtle.encode())} bytes, over "
                          f"{MAX_TURTLE_BYTES}: split it into several changes")
    bad = [r for r in retire if not ID.fullmatch(str(r))]
    if bad:
        raise ChangeError(f"retire {str(bad[0])[:64]!r}: not a content item's id")
    try:
        graph = parse_turtle(None, data=turtle, name="the change")
    except KbError as exc:
        raise ChangeError(str(exc)) from None
    triples = list(graph)
    subjects = {s for s, _, _ in triples}
    items: dict[str, dict] = {}
    for s in sorted(subjects, key=str):
        ident = str(s)[len(DATA):] if isinstance(s, URIRef) and str(s).startswith(str(DATA)) \
            else ""
        if not ID.fullmatch(ident):
            raise ChangeError(f"{str(s)[:80]}: a change describes content items, named "
                              f"in the data namespace <{DATA}> (letters, digits, _ and -)")
        items[ident] = {"s": s}
    for s, p, o in triples:
        ident = str(s)[len(DATA):]
        if p not in ITEM_PREDICATES:
            raise ChangeError(f"{ident}: {p} is not a property of a content item (a change "
                              "says only: a gt:Content, rdfs:label, gt:hasMetadata, "
                              "gt:onLocation, gt:tourInformation, gt:hasDetails)")
        if p == RDF.type and o != GT.Content:
            raise ChangeError(f"{ident}: a change describes gt:Content items, not {o}")
        if p == GT.tourInformation:
            lang = getattr(o, "language", None) if isinstance(o, Literal) else "?"
            if lang not in SPOKEN:
                raise ChangeError(f"{ident}: its text must be a literal tagged with one of "
                                  f"the team's languages ({', '.join(SPOKEN)}), as "
                                  f"\"...\"@en, not {'untagged' if lang is None else lang!r}")
        items[ident].setdefault(p, []).append(o)
    for ident, facts in items.items():
        missing = [name for name, p in (("a gt:Content", RDF.type), ("gt:onLocation",
                   GT.onLocation), ("gt:hasMetadata", GT.hasMetadata),
                   ("gt:tourInformation", GT.tourInformation)) if p not in facts]
        if missing:
            raise ChangeError(f"{ident}: an item needs {', '.join(missing)} (a change "
                              "gives whole items)")
        where = [str(o)[len(DATA):] if str(o).startswith(str(DATA)) else str(o)
                 for o in facts[GT.onLocation]]
        if len(where) != 1:
            raise ChangeError(f"{ident}: an item is at one place, not {len(where)}")
        if places is not None and where[0] not in places:
            raise ChangeError(f"{ident}: the building has no place {where[0][:64]!r}")
    clash = sorted(set(items) & {str(r) for r in retire})
    if clash:
        raise ChangeError(f"{clash[0]}: both described and retired by the change")
    return frozenset(items), triples


def item_turtle(ident: str, place: str, topic: str, level: str, texts: Mapping[str, str],
                label: str = "") -> str:
    """One item as Turtle (what the interface's content form sends): serialised by rdflib,
    so that no text can end a literal. ChangeError names a field that cannot be one."""
    from rdflib import Graph
    from mrtm.semantic.concepts import LEVELS
    for name, value in (("id", ident), ("place", place), ("topic", topic)):
        if not isinstance(value, str) or not ID.fullmatch(value):
            raise ChangeError(f"the item's {name} {str(value)[:64]!r}: letters, digits, _ "
                              "and - only")
    if level not in LEVELS:
        raise ChangeError(f"the item's level {str(level)[:32]!r} is not one of "
                          f"{', '.join(LEVELS)}")
    said = {lang: text.strip() for lang, text in texts.items()
            if isinstance(text, str) and text.strip()}
    if not said:
        raise ChangeError("the item needs a text in at least one language")
    g = Graph()
    g.bind("gt", GT)
    g.bind("", DATA)
    s = DATA[ident]
    g.add((s, RDF.type, GT.Content))
    g.add((s, GT.onLocation, DATA[place]))
    g.add((s, GT.hasMetadata, GT[topic]))
    g.add((s, GT.hasMetadata, GT[level]))
    if label.strip():
        g.add((s, RDFS.label, Literal(label.strip())))
    for lang, text in sorted(said.items()):
        if lang not in SPOKEN:
            raise ChangeError(f"a text in {lang[:16]!r}: the team speaks "
                              f"{', '.join(SPOKEN)}")
        g.add((s, GT.tourInformation, Literal(text, lang=lang)))
    return g.serialize(format="turtle")


def apply_change(kb, change: ContentChange, places: Container[str] | None = None
                 ) -> tuple[frozenset[str], frozenset[str]]:
    """Put ``change`` into ``kb``: each item it describes replaces what ``kb`` asserted of
    it, each item it retires loses what ``kb`` asserted of it (so it has no place and is no
    longer content the guide tells). Returns (described, retired that ``kb`` had)."""
    items, triples = check_items(change.turtle, places, change.retire)
    gone = []
    retired = set()
    asserted = kb.engine.asserted
    for ident in sorted(items | set(change.retire)):
        s = kb.iri(ident)
        had = [t for t in kb.engine.match(s, None, None) if t in asserted]
        if ident in change.retire and had:
            retired.add(ident)
        gone += had
    if gone:
        kb.remove(gone)
    if triples:
        kb.add(triples)
    return items, frozenset(retired)


def roster_verifier(holder) -> Callable[[ContentChange], str | None]:
    """``verify(change)``: why the roster in ``holder`` (``RosterHolder``; None: no roster)
    refuses it, or None."""
    def verify(change: ContentChange) -> str | None:
        if holder is None:
            return "no_roster"
        roster = holder.roster
        if change.team != roster.team:
            return "other_team"
        entry = roster.entry(change.author)
        if entry is None or entry.kind != "operator":
            return "not_operator"
        from mrtm.security.identity import signature_ok
        return None if signature_ok(entry.key, change.signature, change.body()) \
            else "bad_signature"
    return verify


#: What each refusal means, for logs and errors.
REFUSALS = {
    "no_roster": "this team has no roster, so no operator to sign content changes "
                 "(mrtm-keygen roster)",
    "other_team": "the change is for another team",
    "not_operator": "its author is not an operator in the team roster (or was revoked)",
    "bad_signature": "its signature is not its author's",
    "malformed": "its items are not valid content",
    "conflict": "another change of the same author and number was taken before",
}


class ContentLog:
    """One guide's changes: ``offer(change)`` checks one (``verify``) and returns the changes
    it makes ready to apply, in order (it, and those of its author it held back waiting for
    it). ``beyond(have)`` is what to send for a ``ContentHave``. ``path``: a file the changes
    are written to as they are taken (JSON lines), read back at start; ``check(change)``
    raises ChangeError for one whose items are not content. Thread-safe."""

    def __init__(self, robot: str, verify: Callable[[ContentChange], str | None],
                 path: str | os.PathLike | None = None,
                 check: Callable[[ContentChange], None] = lambda c: None):
        self.robot = robot
        self.verify = verify
        self.check = check
        self.path = Path(path) if path else None
        self.version: dict[str, int] = {}
        self.kept: dict[tuple[str, int], ContentChange] = {}
        self.pending: dict[tuple[str, int], ContentChange] = {}
        self.refused: Counter = Counter()
        self.taken = 0
        self._lock = threading.Lock()

    def load(self) -> list[ContentChange]:
        """The changes of ``path`` (each checked again, in order): to apply at start."""
        if self.path is None or not self.path.exists():
            return []
        out = []
        for n, line in enumerate(self.path.read_text(encoding="utf-8").splitlines(), 1):
            try:
                change = from_json(line)
            except (ValueError, KeyError, TypeError):
                log.error("%s: line %d is not a content change: skipped", self.path, n)
                continue
            out += self.offer(change, write=False)
        return out

    def offer(self, change: ContentChange, write: bool = True) -> list[ContentChange]:
        with self._lock:
            have = self.version.get(change.author, 0)
            if change.seq <= have or change.key in self.pending:
                old = self.kept.get(change.key) or self.pending.get(change.key)
                if old is not None and old.body() != change.body():
                    self._refuse(change, "conflict")
                return []
            reason = self.verify(change)
            if reason is None:
                try:
                    self.check(change)
                except ChangeError as exc:
                    reason = "malformed"
                    log.warning("content change %s refused: %s", change.summary(), exc)
            if reason is not None:
                self._refuse(change, reason)
                return []
            if change.seq > have + 1:
                if len(self.pending) < MAX_PENDING:
                    self.pending[change.key] = change
                return []
            ready = [change]
            while (nxt := self.pending.pop((change.author, ready[-1].seq + 1), None)):
                ready.append(nxt)
            for c in ready:
                self.version[c.author] = c.seq
                self.kept[c.key] = c
                self.taken += 1
            while len(self.kept) > MAX_KEPT:
                del self.kept[min(self.kept, key=lambda k: self.kept[k].utime)]
            if write and self.path is not None:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                with open(self.path, "a", encoding="utf-8") as f:
                    for c in ready:
                        f.write(to_json(c) + "\n")
            return ready

    def _refuse(self, change: ContentChange, reason: str) -> None:
        self.refused[reason] += 1
        if self.refused[reason] == 1 or reason == "not_operator":
            log.warning("content change %s refused: %s", change.summary()[:80],
                        REFUSALS[reason])

    def have(self, ask: bool = False) -> ContentHave:
        with self._lock:
            return ContentHave(self.robot, tuple(sorted(self.version.items())), ask)

    def beyond(self, have: ContentHave) -> list[ContentChange]:
        """The changes ``have``'s robot lacks that this guide keeps, oldest first (at most
        ``SEND_PER_HAVE``); none for an ``ask``."""
        if have.ask or have.robot == self.robot:
            return []
        theirs = dict(have.version)
        with self._lock:
            out = sorted((c for k, c in self.kept.items() if c.seq > theirs.get(k[0], 0)),
                         key=lambda c: (c.author, c.seq))
        return out[:SEND_PER_HAVE]

    def behind(self, have: ContentHave) -> bool:
        """Whether ``have``'s robot has a change this guide lacks."""
        with self._lock:
            return any(seq > self.version.get(author, 0) for author, seq in have.version)


def to_json(change: ContentChange) -> str:
    return json.dumps({"team": change.team, "author": change.author, "seq": change.seq,
                       "utime": change.utime, "turtle": change.turtle,
                       "retire": list(change.retire), "signature": change.signature.hex()},
                      ensure_ascii=False, sort_keys=True)


def from_json(text: str) -> ContentChange:
    d = json.loads(text)
    return ContentChange(str(d["team"]), str(d["author"]), int(d["seq"]), int(d["utime"]),
                         str(d["turtle"]), tuple(str(r) for r in d["retire"]),
                         bytes.fromhex(d["signature"]))


def next_seq(author: str, haves: Iterable[ContentHave]) -> int:
    """The seq ``author``'s next change takes, from what the guides said they have."""
    return 1 + max((seq for h in haves for a, seq in h.version if a == author), default=0)


def version_text(version: Mapping[str, int] | Iterable[tuple[str, int]]) -> str:
    items = version.items() if isinstance(version, Mapping) else version
    return ", ".join(f"{a}#{s}" for a, s in sorted(items)) or "none"
