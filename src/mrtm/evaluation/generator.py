"""Test sets of the evaluation (paper §6.2): a building with content, robots, participants.

Every office of the nine-storey building (``mrtm.robot.building.generate``) gets content
as the paper's generator does: with probability 0.5 an introduction on a topic drawn
from the topic list, which has details with probability 0.5; and, independently, with
probability 0.5 an introduction on another topic, again with details with probability
0.5. Robots and participants draw their interests from the same topic list. Everything
comes from one ``random.Random(seed)``: a seed gives the same set on every machine.
Participants know nothing before the tour unless ``prior_knowledge`` > 0: then each
knows each item on their interests with that probability (drawn from a second stream of
the seed, so the rest of the set is the same).

A set is emitted as semantic concepts (:meth:`TestSet.contents`, ``robots``,
``participants``) for the simulation, and as Turtle of the Guided Tour ontology
(:meth:`TestSet.to_turtle`) for the knowledge base.
"""
from __future__ import annotations

import logging
import random
from dataclasses import dataclass, field

from rdflib import Graph, Literal

from mrtm.kb.synthetic import counts
from mrtm.kb.vocab import DATA, GT, RDF, RDFS
from mrtm.robot.building import START_PLACE, Building, elevator_name, generate
from mrtm.semantic.concepts import DETAILS, INTRODUCTION, Content, Participant, Robot

log = logging.getLogger(__name__)

__all__ = ["TOPICS", "SetConfig", "TestSet", "generate_set", "generate_sets", "building_for",
           "individuals"]

TOPICS = ("architecture", "history", "people", "research")
"""The Guided Tour ontology's subjects, the default topic list."""


@dataclass(frozen=True)
class SetConfig:
    """Parameters of the generator; the defaults are the evaluation's default setting."""
    robots: int = 2
    participants_per_robot: int = 5
    floors: int = 9
    offices_per_floor: int = 32
    topics: tuple[str, ...] = TOPICS
    robot_interests: int = 3
    participant_interests: int = 2
    p_content: float = 0.5
    p_details: float = 0.5
    p_second: float = 0.5
    prior_knowledge: float = 0.0

    def __post_init__(self):
        if self.robots < 1 or self.participants_per_robot < 0:
            raise ValueError("robots must be >= 1 and participants_per_robot >= 0")
        if not 1 <= self.floors <= 9:
            raise ValueError(f"floors must be 1..9 (office names hold one digit), got {self.floors}")
        if not 1 <= self.offices_per_floor <= 999:
            raise ValueError(f"offices_per_floor must be 1..999, got {self.offices_per_floor}")
        if len(set(self.topics)) != len(self.topics) or len(self.topics) < 2:
            raise ValueError("topics must be at least two distinct names")
        if not 0.0 <= self.prior_knowledge <= 1.0:
            raise ValueError(f"prior_knowledge must be 0..1, got {self.prior_knowledge}")
        for name in ("robot_interests", "participant_interests"):
            if not 1 <= getattr(self, name) <= len(self.topics):
                raise ValueError(f"{name} must be 1..{len(self.topics)}")

    def to_dict(self) -> dict:
        """The configuration as JSON-ready fields."""
        return {"robots": self.robots, "participants_per_robot": self.participants_per_robot,
                "floors": self.floors, "offices_per_floor": self.offices_per_floor,
                "topics": list(self.topics), "robot_interests": self.robot_interests,
                "participant_interests": self.participant_interests,
                "p_content": self.p_content, "p_details": self.p_details,
                "p_second": self.p_second, "prior_knowledge": self.prior_knowledge}


_BUILDINGS: dict[tuple[int, int], Building] = {}


def building_for(floors: int, offices_per_floor: int) -> Building:
    """The generated building graph of that size (built once per process)."""
    key = (floors, offices_per_floor)
    if key not in _BUILDINGS:
        _BUILDINGS[key] = Building.from_dict(generate(floors, offices_per_floor, extra=()),
                                             "generated")
    return _BUILDINGS[key]


@dataclass
class TestSet:
    """One generated test set: content by office, robots with groups, participants."""
    __test__ = False    # not a pytest class

    config: SetConfig
    seed: int
    contents: dict[str, Content] = field(default_factory=dict)
    robots: list[Robot] = field(default_factory=list)
    participants: dict[str, Participant] = field(default_factory=dict)
    start: str = START_PLACE

    @property
    def building(self) -> Building:
        """The building graph the content is placed in."""
        return building_for(self.config.floors, self.config.offices_per_floor)

    @property
    def known_topics(self) -> frozenset[str]:
        """The topics at least one robot of the set knows (and so can tell)."""
        return frozenset(t for r in self.robots for t in r.topics)

    def relevant(self, participant: str) -> frozenset[str]:
        """Content ids relevant to the participant as the paper measures it (§6.2, "in
        respect to the total content knowledge of the robots"): on a topic they are
        interested in that at least one robot of the set knows, and new to them."""
        return self.relevant_strict(participant, self.known_topics)

    def relevant_strict(self, participant: str, topics=None) -> frozenset[str]:
        """Content ids on a topic the participant is interested in, all of the building,
        whether or not a robot knows it (of ``topics`` only, when given), and new to them
        (not in their prior knowledge)."""
        p = self.participants[participant]
        interests = p.interests if topics is None else p.interests & topics
        return frozenset(c.id for c in self.contents.values()
                         if c.topic in interests and c.id not in p.knowledge)

    def to_graph(self) -> Graph:
        """The set as Guided Tour triples: places, content, robots, groups, profiles."""
        g = Graph()
        g.bind("gt", GT)
        g.bind("", DATA)
        b = DATA.Building
        g.add((b, RDF.type, GT.Building))
        for topic in self.config.topics:
            if topic not in TOPICS:
                g.add((GT[topic], RDF.type, GT.Subject))
        for f in range(1, self.config.floors + 1):
            floor = DATA[f"Floor-{f}"]
            g.add((floor, RDF.type, GT.Floor))
            g.add((floor, GT.floorNumber, Literal(f)))
            g.add((floor, GT.inBuilding, b))
        for p in self.building.places():
            if p.kind not in ("office", "elevator"):
                continue
            s = DATA[p.id]
            g.add((s, RDF.type, GT.Office if p.kind == "office" else GT.Elevator))
            g.add((s, GT.onFloor, DATA[f"Floor-{p.floor}"]))
            g.add((s, GT.floorNumber, Literal(p.floor)))
            g.add((s, GT.x, Literal(p.x)))
            g.add((s, GT.y, Literal(p.y)))
        for c in self.contents.values():
            s = DATA[c.id]
            g.add((s, RDF.type, GT.Content))
            g.add((s, GT.hasMetadata, GT[c.topic]))
            g.add((s, GT.hasMetadata, GT[c.level]))
            g.add((s, GT.onLocation, DATA[c.location]))
            for lang, text in c.texts:
                g.add((s, GT.tourInformation, Literal(text, lang=lang)))
            for d in c.details:
                g.add((s, GT.hasDetails, DATA[d]))
        for r in self.robots:
            s = DATA[r.id]
            g.add((s, RDF.type, GT.Companion))
            g.add((s, GT.atLocation, DATA[self.start]))
            for t in sorted(r.topics):
                g.add((s, GT.hasInterest, GT[t]))
            for pid in r.participants:
                g.add((s, GT.hasParticipant, DATA[pid]))
        for p in self.participants.values():
            u = DATA[p.id]
            g.add((u, RDF.type, GT.User))
            for t in sorted(p.interests):
                g.add((u, GT.hasInterest, GT[t]))
            g.add((u, GT.name, Literal(p.profile["name"])))
            g.add((u, GT.age, Literal(int(p.profile["age"]))))
            g.add((u, GT.placeOfOrigin, Literal(p.profile["origin"])))
        g.add((b, RDFS.label, Literal(f"Generated building, seed {self.seed}")))
        return g

    def to_turtle(self) -> str:
        """The set as Turtle, loadable by ``KnowledgeBase.load_turtle``."""
        return self.to_graph().serialize(format="turtle")


_ORIGINS = ("Spain", "Belgium", "USA", "Portugal", "Japan", "Brazil")


def _add(contents: dict, rng: random.Random, office: str, topic: str, cfg: SetConfig) -> None:
    n = len(contents)
    intro = f"C{n:05d}"
    details = ()
    if rng.random() < cfg.p_details:
        details = (f"C{n + 1:05d}",)
    contents[intro] = Content(intro, topic, INTRODUCTION, office,
                              _texts(INTRODUCTION, topic, office), details)
    for d in details:
        contents[d] = Content(d, topic, DETAILS, office, _texts(DETAILS, topic, office))


#: What a generated item says, in each language the team speaks (mrtm.core.languages).
_SAYS = {INTRODUCTION: {"en": "Introduction to {topic} at {office}.",
                        "es": "Introducción a {topic} en {office}.",
                        "fr": "Introduction à {topic} au {office}."},
         DETAILS: {"en": "Details on {topic} at {office}.",
                   "es": "Detalles sobre {topic} en {office}.",
                   "fr": "Détails sur {topic} au {office}."}}


def _texts(level: str, topic: str, office: str) -> tuple[tuple[str, str], ...]:
    return tuple((lang, says.format(topic=topic, office=office))
                 for lang, says in _SAYS[level].items())


def generate_set(config: SetConfig = SetConfig(), seed: int = 0) -> TestSet:
    """The test set of ``seed`` (see the module docstring)."""
    rng = random.Random(seed)
    cfg = config
    contents: dict[str, Content] = {}
    for f in range(1, cfg.floors + 1):
        for r in range(1, cfg.offices_per_floor + 1):
            office = f"Office-{f}{r:03d}"
            first, second = rng.sample(cfg.topics, 2)
            if rng.random() < cfg.p_content:
                _add(contents, rng, office, first, cfg)
            if rng.random() < cfg.p_second:
                _add(contents, rng, office, second, cfg)
    robots, people = [], {}
    for i in range(1, cfg.robots + 1):
        rid = f"cobot{i}"
        topics = frozenset(rng.sample(cfg.topics, cfg.robot_interests))
        group = []
        for j in range(1, cfg.participants_per_robot + 1):
            pid = f"visitor{i}_{j}"
            interests = frozenset(rng.sample(cfg.topics, cfg.participant_interests))
            profile = {"name": f"Visitor {i}.{j}", "age": str(rng.randint(8, 80)),
                       "origin": rng.choice(_ORIGINS)}
            people[pid] = Participant(pid, interests, frozenset(), profile)
            group.append(pid)
        robots.append(Robot(rid, topics=topics, location=elevator_name(1),
                            participants=tuple(group)))
    if cfg.prior_knowledge > 0:
        prior = random.Random(f"prior-{seed}")
        ordered = sorted(contents.values(), key=lambda c: c.id)
        for pid, p in people.items():
            known = frozenset(c.id for c in ordered if c.topic in p.interests
                              and prior.random() < cfg.prior_knowledge)
            people[pid] = Participant(pid, p.interests, known, p.profile)
    log.debug("set %d: %d content items, %d participants", seed, len(contents), len(people))
    return TestSet(cfg, seed, contents, robots, people)


def generate_sets(n: int, config: SetConfig = SetConfig(), seed: int = 0) -> list[TestSet]:
    """``n`` sets with seeds ``seed``, ``seed + 1``, ..."""
    return [generate_set(config, seed + k) for k in range(n)]


def individuals(graph: Graph) -> int:
    """Typed named individuals of a graph (as ``mrtm.kb.synthetic.counts`` counts them)."""
    return counts(graph)["individuals"]

