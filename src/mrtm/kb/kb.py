"""The knowledge base of one robot: facts kept closed under the ontology's rules.

The ontology's own OWL RL consequences come compiled and cached (``mrtm.kb.tbox``); every
update (a tour, a participant, some knowledge) goes through the incremental engine, which
holds the facts once; ``graph`` is an rdflib view of them for SPARQL (``mrtm.kb.store``).
Tours are logged by origin and sequence for the exchange (``mrtm.kb.tourlog``), and
``compact`` bounds what is kept (``mrtm.kb.summary``). Reads build the plain semantic
concepts of ``mrtm.semantic``.
"""
from __future__ import annotations

import logging
import secrets
import time
from collections.abc import Iterable
from pathlib import Path

from rdflib import BNode, Graph, Literal, URIRef

from mrtm.kb import summary
from mrtm.kb.delta import export_delta, import_delta
from mrtm.kb.engine import Engine
from mrtm.kb.errors import KbError, QueryError
from mrtm.kb import heap
from mrtm.kb.heap import HeapKeeper
from mrtm.kb.store import EngineStore
from mrtm.kb.summary import Summaries
from mrtm.kb.tbox import compile_ontology, parse_turtle
from mrtm.kb.tourlog import TourLog
from mrtm.kb.vocab import (DATA, GT, GUIDED_TOUR, HAS_TOUR_PARTICIPANT, ONTOLOGY_FILE, RDF,
                           TYPE, XSD)
from mrtm.semantic.concepts import (DETAILS, INTRODUCTION, Content, GuidedTour, Location,
                                    Participant, Robot, Topic)

log = logging.getLogger(__name__)

__all__ = ["KnowledgeBase", "PROFILE_FIELDS"]

PROFILE_FIELDS = {"name": GT.name, "age": GT.age, "picture": GT.picture,
                  "origin": GT.placeOfOrigin, "city": GT.city, "consent": GT.profileConsent,
                  "language": GT.language}
"""Participant.profile keys and the data properties they are stored in (``consent``:
"false" for a visitor who keeps their profile to themselves)."""
#: The profile keys that identify a visitor: all but their consent and the language they
#: are toured in (kept without consent, and after an erasure while they tour).
IDENTIFYING = tuple(k for k in PROFILE_FIELDS if k not in ("consent", "language"))

_GT = str(GT)
_KINDS = ((GT.Elevator, "elevator"), (GT.Floor, "floor"), (GT.Building, "building"),
          (GT.Office, "office"))


def _check_triple(t) -> tuple:
    if len(t) != 3:
        raise KbError(f"not a triple: {t!r}")
    s, p, o = t
    if not isinstance(s, (URIRef, BNode)) or not isinstance(p, URIRef) \
            or not isinstance(o, (URIRef, BNode, Literal)):
        shown = " ".join(x.n3() if hasattr(x, "n3") else repr(x) for x in (s, p, o))
        raise KbError(f"malformed triple {shown} : subject must be an IRI or "
                      f"blank node, predicate an IRI, object an RDF term")
    return (s, p, o)


class KnowledgeBase:
    """Ontology + data + inferred facts of one robot (``robot`` is its id, optional).

    ``engine`` holds the facts, indexed; ``graph`` answers SPARQL over them, with the
    peers' ``hasTourKnowledge`` (version vectors) and summarised participants.
    ``origin`` names the tour records this knowledge base makes (``mrtm.kb.tourlog``): by
    default the robot id and a random suffix, so a restarted robot starts a new sequence.
    ``last_update_ms`` is the time the last update spent in the engine. ``freeze_every``
    new facts the collector's view of the heap is settled (``mrtm.kb.heap``; None: never).
    """

    def __init__(self, ontology: str | Path | Iterable[str | Path] | None = None,
                 robot: str | None = None, data_namespace: str = str(DATA),
                 use_cache: bool = True, origin: str | None = None,
                 freeze_every: int | None = 10_000):
        if ontology is None:
            ontology = [ONTOLOGY_FILE]
        elif isinstance(ontology, (str, Path)):
            ontology = [ontology]
        started = time.perf_counter()
        self.ontology_files = [Path(p) for p in ontology]
        self.compiled = compile_ontology(self.ontology_files, use_cache=use_cache)
        self.ns = data_namespace
        self.robot_id = robot
        self.engine = Engine(self.compiled.rules)
        new = self.engine.load_base(self.compiled.closure, self.compiled.individuals)
        self.tours_log = TourLog(origin or f"{robot or 'kb'}.{secrets.token_hex(3)}")
        self.summaries = Summaries()
        self.heap = HeapKeeper(freeze_every)
        self._ids_of: dict[URIRef, str] = {}          # id_of, remembered
        # no namespace manager: it would make the graph part of a reference cycle, which
        # the frozen heap (mrtm.kb.heap) would never free; queries get their prefixes.
        self.graph = Graph(store=EngineStore(self.engine, (self.tours_log, self.summaries)))
        self._register(new)
        self.sent: dict[str, dict[URIRef, set]] = {}   # peer -> user -> profile triples sent
        if freeze_every is not None:
            heap.settle()       # once here, so that no later pause covers the whole heap
        self.last_update_ms = (time.perf_counter() - started) * 1000.0
        log.debug("knowledge base ready in %.1f ms (ontology from cache: %s)",
                  self.last_update_ms, self.compiled.from_cache)

    # -- ids ------------------------------------------------------------------
    def iri(self, ident: str) -> URIRef:
        """The IRI of an id: full IRIs stay, other ids are in the data namespace."""
        if isinstance(ident, URIRef) or "://" in ident or ident.startswith("urn:"):
            return URIRef(ident)
        return URIRef(self.ns + ident)

    def forget_ids(self) -> None:
        """Drop the remembered ids of terms (``id_of``), e.g. after a compaction."""
        self._ids_of.clear()

    def topic_iri(self, name: str) -> URIRef:
        """A topic's IRI: the ontology's subject of that name if there is one."""
        if (GT[name], RDF.type, GT.Subject) in self.engine.facts:
            return GT[name]
        return self.iri(name)

    def id_of(self, term) -> str:
        """The id of a term: its local name in the data or ontology namespace, else itself."""
        ident = self._ids_of.get(term)
        if ident is None:
            ident = text = str(term)
            for ns in (self.ns, _GT):
                if text.startswith(ns):
                    ident = text[len(ns):]
                    break
            if isinstance(term, URIRef):
                self._ids_of[term] = ident
        return ident

    # -- updates --------------------------------------------------------------
    def add(self, triples: Iterable[tuple]) -> list[tuple]:
        """Assert triples; return the facts new to the closure. KbError leaves it unchanged."""
        return self.add_records(triples)

    def add_records(self, triples: Iterable[tuple], records=()) -> list[tuple]:
        """``add``, where ``records`` are ((origin, seq), tour, participants) received from a
        peer (``import_delta``): logged under their own origin, not as new here."""
        checked = [_check_triple(t) for t in triples]
        started = time.perf_counter()
        back = self._dormant_facts(checked)
        new = self.engine.insert(back + checked)
        for t in back:
            self.summaries.dormant.pop(t[0], None)
        log_ = self.tours_log
        canon = self.engine.canonical
        given = {(canon(t), canon(HAS_TOUR_PARTICIPANT), canon(u))
                 for _, t, people in records for u in people}
        gained: dict[URIRef, list] = {}
        for f in new:
            if f[1] == HAS_TOUR_PARTICIPANT and f[0] in log_.key and f not in given:
                gained.setdefault(f[0], []).append(f[2])
        for (origin, seq), t, people in records:
            if t in log_.key:
                log_.add_amendment(t, people, origin, seq)
            else:
                log_.add_tour(t, origin, seq)
        for t in sorted(gained, key=str):
            log_.add_amendment(t, sorted(gained[t], key=str))
        self._register(new)
        self.heap.note(len(new))
        self.last_update_ms = (time.perf_counter() - started) * 1000.0
        return new

    def _register(self, new) -> None:
        for s, p, o in new:
            if p == TYPE and o == GUIDED_TOUR and s not in self.tours_log.key:
                self.tours_log.add_tour(s)

    def _dormant_facts(self, checked) -> list[tuple]:
        """The summaries of the summarised participants these triples name (restored)."""
        dormant = self.summaries.dormant
        if not dormant:
            return []
        named = {x for s, _, o in checked for x in (s, o) if x in dormant}
        return [t for u in sorted(named, key=str) for t in self.summaries.facts(u)]

    def remove(self, triples: Iterable[tuple], gone_terms=frozenset()) -> list[tuple]:
        """Retract asserted triples; return the facts that left the closure.
        ``gone_terms``: terms all of whose asserted facts are among the triples (see
        ``Engine.delete``; compaction and erasure remove whole tours and people)."""
        checked = [_check_triple(t) for t in triples]
        started = time.perf_counter()
        gone = self.engine.delete(checked, gone_terms)
        for s, p, o in gone:
            if p == TYPE and o == GUIDED_TOUR:
                self.tours_log.drop_tour(s)
        self.last_update_ms = (time.perf_counter() - started) * 1000.0
        return gone

    def add_graph(self, graph: Graph) -> list[tuple]:
        """Assert every triple of ``graph``."""
        return self.add(graph)

    def load(self, path: str | Path) -> list[tuple]:
        """Assert the triples of a Turtle file; KbSyntaxError names the line."""
        return self.add(parse_turtle(path))

    def load_turtle(self, text: str | bytes, name: str = "<string>") -> list[tuple]:
        """Assert the triples of Turtle text; KbSyntaxError names the line."""
        return self.add(parse_turtle(None, data=text, name=name))

    def query(self, sparql: str) -> list[tuple]:
        """Answer a SPARQL SELECT over the closed graph: rows of RDF terms (or None)."""
        try:
            result = self.graph.query(sparql, initNs={"gt": GT, "": URIRef(self.ns)})
        except Exception as exc:  # rdflib raises pyparsing and assorted errors for bad queries
            raise QueryError(f"cannot answer the query: {exc}") from exc
        if result.type != "SELECT":
            raise QueryError(f"only SELECT queries are answered, not {result.type}")
        return [tuple(row) for row in result]

    # -- semantic concepts ----------------------------------------------------
    def _obj(self, s, p):
        values = sorted(self.engine.objects(s, p), key=str)
        return values[0] if values else None

    def _ids(self, s, p) -> list[str]:
        return sorted(self.id_of(o) for o in self.engine.objects(s, p))

    def _instances(self, cls) -> list:
        return sorted((s for s in self.engine.subjects(RDF.type, cls)
                       if isinstance(s, URIRef)), key=str)

    def _is(self, s, cls) -> bool:
        return (s, RDF.type, cls) in self.engine.facts

    def location(self, term) -> Location:
        """The Location of an IRI (floor from floorNumber or its floor's number)."""
        floor = self._obj(term, GT.floorNumber)
        if floor is None:
            f = self._obj(term, GT.onFloor)
            floor = self._obj(f, GT.floorNumber) if f is not None else None
        kind = next((k for cls, k in _KINDS if self._is(term, cls)), "office")
        x, y = self._obj(term, GT.x), self._obj(term, GT.y)
        return Location(self.id_of(term), int(floor.toPython()) if floor is not None else 0,
                        float(x.toPython()) if x is not None else 0.0,
                        float(y.toPython()) if y is not None else 0.0, kind)

    def locations(self) -> list[Location]:
        """Every Location, sorted by id."""
        return [self.location(t) for t in self._instances(GT.Location)]

    def topics(self) -> list[Topic]:
        """Every Subject, sorted by name."""
        return sorted((Topic(self.id_of(t)) for t in self._instances(GT.Subject)),
                      key=lambda t: t.name)

    def content(self, term) -> Content:
        """The Content of an IRI."""
        meta = self.engine.objects(term, GT.hasMetadata)
        topics = sorted(self.id_of(m) for m in meta if self._is(m, GT.Subject))
        levels = sorted(self.id_of(m) for m in meta if self._is(m, GT.LevelOfDetail))
        if levels and levels[0] in (INTRODUCTION, DETAILS):
            level = levels[0]
        else:
            level = DETAILS if self.engine.subjects(GT.hasDetails, term) else INTRODUCTION
        loc = self._obj(term, GT.onLocation)
        # one text a language (untagged: English); none at all is an English item untold
        texts = {}
        for info in sorted(self.engine.objects(term, GT.tourInformation), key=str):
            texts.setdefault(getattr(info, "language", None) or "en", str(info))
        return Content(self.id_of(term), topics[0] if topics else "", level,
                       self.id_of(loc) if loc is not None else "",
                       tuple(texts.items()) or (("en", ""),),
                       tuple(self._ids(term, GT.hasDetails)))

    def contents(self) -> list[Content]:
        """Every Content with a place, sorted by id (an item told once stays a Content by
        inference from its tours; retired, it has no place: ``mrtm.kb.changes``)."""
        return [self.content(t) for t in self._instances(GT.Content)
                if self._obj(t, GT.onLocation) is not None]

    def languages(self, robot: str) -> tuple[str, ...]:
        """The languages a robot speaks to visitors, as its profile says (sorted; empty
        when it says none)."""
        return tuple(sorted(str(o) for o in self.engine.objects(self.iri(robot), GT.language)))

    def participant(self, ident: str) -> Participant:
        """The Participant (a User) of that id, with interests, knowledge and profile
        (summarised participants too)."""
        u = self.iri(ident)
        if u in self.summaries:
            facts = self.summaries.facts(u)
            values = {}
            for _, p, o in facts:
                values.setdefault(p, []).append(o)
            pick = lambda p: sorted(values.get(p, ()), key=str)     # noqa: E731
        else:
            pick = lambda p: sorted(self.engine.objects(u, p), key=str)   # noqa: E731
        profile = {key: str(pick(prop)[0]) for key, prop in PROFILE_FIELDS.items()
                   if pick(prop)}
        return Participant(self.id_of(u), frozenset(self.id_of(o) for o in pick(GT.hasInterest)),
                           frozenset(self.id_of(o) for o in pick(GT.hasKnowledge)), profile)

    def participants(self, robot: str | None = None) -> list[Participant]:
        """The participants of ``robot``'s group (hasParticipant), or every User."""
        if robot is None:
            users = self._instances(GT.User)
        else:
            users = sorted(self.engine.objects(self.iri(robot), GT.hasParticipant), key=str)
        return [self.participant(self.id_of(u)) for u in users]

    def robot(self, ident: str) -> Robot:
        """The Robot of that id; KbError if no MobileRobot has it."""
        r = self.iri(ident)
        if not self._is(r, GT.MobileRobot):
            raise KbError(f"no MobileRobot {ident!r} in the knowledge base")
        loc = self._obj(r, GT.atLocation)
        return Robot(self.id_of(r), "receptionist" if self._is(r, GT.Receptionist) else "companion",
                     frozenset(self._ids(r, GT.hasInterest)),
                     self.id_of(loc) if loc is not None else None,
                     tuple(self._ids(r, GT.hasParticipant)))

    def robots(self) -> list[Robot]:
        """Every MobileRobot, sorted by id."""
        return [self.robot(self.id_of(r)) for r in self._instances(GT.MobileRobot)]

    def tour(self, term) -> GuidedTour:
        """The GuidedTour of an IRI."""
        content, guide, stamp = (self._obj(term, p) for p in
                                 (GT.hasContent, GT.hasTourGuide, GT.timestamp))
        return GuidedTour(self.id_of(term), self.id_of(content) if content is not None else "",
                          self.id_of(guide) if guide is not None else "",
                          tuple(self._ids(term, GT.hasTourParticipant)),
                          str(stamp) if stamp is not None else "")

    def tours(self, robot: str | None = None) -> list[GuidedTour]:
        """Tours given by ``robot`` (or all), sorted by timestamp then id."""
        if robot is None:
            terms = self._instances(GT.GuidedTour)
        else:
            terms = self.engine.subjects(GT.hasTourGuide, self.iri(robot))
        return sorted((self.tour(t) for t in terms), key=lambda t: (t.timestamp, t.id))

    def covered(self, robot: str) -> frozenset[str]:
        """Content ids of the tours ``robot`` gave that this knowledge base holds (its own,
        and a peer's from the deltas; tours compacted away are gone)."""
        return frozenset(self.id_of(c) for t in self.engine.subjects(GT.hasTourGuide,
                                                                     self.iri(robot))
                         for c in self.engine.objects(t, GT.hasContent))

    def knowledge(self, participant: str) -> frozenset[str]:
        """Content ids the participant knows (hasKnowledge, inferred included; from the
        summary of a summarised participant)."""
        u = self.iri(participant)
        if u in self.summaries:
            return frozenset(self.id_of(c) for c in self.summaries.knowledge(u))
        return frozenset(self.id_of(o) for o in self.engine.objects(u, GT.hasKnowledge))

    # -- recording ------------------------------------------------------------
    def record_tour(self, tour: GuidedTour) -> list[tuple]:
        """Record a tour given by ``tour.guide``: the guide's activity, the content, the
        timestamp, the participants and the guide's own tour knowledge."""
        if not tour.content or not tour.guide:
            raise KbError(f"tour {tour.id!r}: content and guide are required")
        t, r = self.iri(tour.id), self.iri(tour.guide)
        triples = [(t, RDF.type, GT.GuidedTour), (t, GT.hasContent, self.iri(tour.content)),
                   (r, GT.hasActivity, t), (r, GT.hasTourKnowledge, t)]
        if tour.timestamp:
            triples.append((t, GT.timestamp, Literal(tour.timestamp, datatype=XSD.dateTime)))
        triples += [(t, GT.hasTourParticipant, self.iri(p)) for p in tour.participants]
        return self.add(triples)

    def profile_triples(self, participant: Participant) -> list[tuple]:
        """The triples stating a participant: User, interests, own knowledge, profile."""
        u = self.iri(participant.id)
        triples = [(u, RDF.type, GT.User)]
        triples += [(u, GT.hasInterest, self.topic_iri(i)) for i in sorted(participant.interests)]
        triples += [(u, GT.hasKnowledge, self.iri(c)) for c in sorted(participant.knowledge)]
        for key, value in sorted(participant.profile.items()):
            if key not in PROFILE_FIELDS:
                raise KbError(f"participant {participant.id!r}: unknown profile field {key!r} "
                              f"(known: {', '.join(PROFILE_FIELDS)})")
            dt = {"age": XSD.integer, "picture": XSD.anyURI, "consent": XSD.boolean}.get(key)
            triples.append((u, PROFILE_FIELDS[key], Literal(value, datatype=dt)))
        return triples

    def add_participant(self, robot: str, participant: Participant | str) -> list[tuple]:
        """Put a participant in ``robot``'s group (with its profile when one is given)."""
        if isinstance(participant, Participant):
            triples = self.profile_triples(participant)
            ident = participant.id
        else:
            triples, ident = [(self.iri(participant), RDF.type, GT.User)], participant
        triples.append((self.iri(robot), GT.hasParticipant, self.iri(ident)))
        return self.add(triples)

    def remove_participant(self, robot: str, participant: str) -> list[tuple]:
        """Take a participant out of ``robot``'s group."""
        return self.remove([(self.iri(robot), GT.hasParticipant, self.iri(participant))])

    def add_knowledge(self, participant: str, content: str) -> list[tuple]:
        """State that a participant knows a content item."""
        return self.add([(self.iri(participant), GT.hasKnowledge, self.iri(content))])

    # -- deltas ---------------------------------------------------------------
    def export_delta(self, peer: str, participants: Iterable[str] = (),
                     peer_has: dict[str, int] | None = None,
                     max_bytes: int | None = None) -> bytes:
        """What ``peer`` lacks, as a compact delta (see ``mrtm.kb.delta``); ``peer_has`` is
        the peer's version vector when the caller has it (the peer sent it); with
        ``max_bytes`` the tour records stop at about that size, the rest goes next time."""
        return export_delta(self, peer, participants, peer_has, max_bytes)

    def import_delta(self, data: bytes) -> list[tuple]:
        """Apply a delta from a peer; DeltaError names the line and leaves the KB unchanged."""
        return import_delta(self, data)

    def version_vector(self) -> dict[str, int]:
        """Origin -> highest tour-record sequence this knowledge base has."""
        return dict(self.tours_log.have)

    # -- bounded state --------------------------------------------------------
    def compact(self, before, present: Iterable[str] = (), forget_before=None,
                freeze_heap: bool = True) -> dict:
        """Drop tours older than ``before`` whose participants all left (``present``:
        those still in the building), keeping summaries of those participants; drop
        summaries last seen before ``forget_before``. See ``mrtm.kb.summary.compact``."""
        return summary.compact(self, before, present, forget_before, freeze_heap)

    def erase_profile(self, participant: str) -> int:
        """Erase what identifies a participant who is still touring (name, age, picture,
        origin, city), keeping their interests, language and knowledge, and mark that they
        keep their profile to themselves from now on. The number of facts that left."""
        u = self.iri(participant)
        facts = [(u, PROFILE_FIELDS[key], o) for key in IDENTIFYING
                 for o in list(self.engine.objects(u, PROFILE_FIELDS[key]))]
        gone = self.remove(facts) if facts else []
        if not any(True for _ in self.engine.objects(u, GT.profileConsent)):
            self.add([(u, GT.profileConsent, Literal("false", datatype=XSD.boolean))])
        return len(gone)

    def holds_identity(self, participant: str) -> bool:
        """Whether this knowledge base holds anything identifying the participant."""
        u = self.iri(participant)
        return any(True for key in IDENTIFYING
                   for _ in self.engine.objects(u, PROFILE_FIELDS[key]))

    def identified(self) -> set[str]:
        """The participants this knowledge base holds anything identifying of (as
        ``holds_identity``), found from the profile facts held, not from a list of ids."""
        return {self.id_of(s) for key in IDENTIFYING
                for s, _, _ in self.engine.match(p=PROFILE_FIELDS[key])}

    def forget_participant(self, participant: str) -> int:
        """Erase a participant: every fact naming it, its summary, what was sent of it.
        Returns the number of facts that left (its tours stay, without it)."""
        return summary.forget(self, participant)
