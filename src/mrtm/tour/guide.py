"""TourGuideApp: one CoBot's guided tour, with the planner, the knowledge base and the
participant exchange.

Each round it selects a topic for its group as it is then (``mrtm.planner.select_topic``,
Fig. 7), plans the stops (``plan_delivery``: farthest from the guides covering the same
topic first; details when enough of the group is interested), drives to each stop, tells
its content and records one GuidedTour per item in the knowledge base. Between stops it
shares its status (topic, location, next stop); when its next stop is the next stop of a
guide with a lower id (string order), it takes another of its stops (``replan_next``); and, when another guide is on its floor
(``exchange_on: proximity``) or at the start of the tour (``start``), starts an exchange
(``mrtm.collab``): only deltas travel, a participant moves when the matching strategy says
the other guide serves them better, and is in exactly one group at every instant. Group
membership lives in the exchange's roster, not as ``hasParticipant`` (the paper's rule 1
would credit a newcomer with every tour the robot gave before they joined).

The dialogue carries over: a participant is asked for their country of origin only when
no guide has asked before, then for their city.

Visitors join by ``register`` (TourGuide.registerVisitor, from the receptionist or an
operator): their profile, and their picture, kept in ``records.pictures`` and named in
the profile by its key. Every item told is a ``TourRecord`` (``records``).
"""
from __future__ import annotations

import logging
import threading
import time
from datetime import datetime, timezone
from typing import Callable

from rdflib import Literal

from mrtm.collab.messages import Message
from mrtm.collab.protocol import Guide
from mrtm.kb import KnowledgeBase
from mrtm.kb.kb import PROFILE_FIELDS
from mrtm.kb.vocab import GT, RDF
from mrtm.core.errors import BadArguments, Busy, ConfigError
from mrtm.core.bids import offered
from mrtm.core.languages import DEFAULT, group_language
from mrtm.tour.history import ReturnHistory
from mrtm.tour.records import GuideRecords
from mrtm.tour.visitors import PICTURE_URN, picture_key
from mrtm.collab.status import GuideCommand, GuideStatus, Member, Picture, TourRecord
from mrtm.planner import Coverage, plan_delivery, replan_next, select_topic
from mrtm.semantic.concepts import GuidedTour, Participant, Robot
from mrtm.tour.context import KbContext
from mrtm.tour.privacy import VisitorData
from mrtm.tour.sentences import sentence
from mrtm.tour.settings import GuideSettings
from mrtm.security.returncodes import is_returning
from mrtm.semantic.labels import TopicLabels

__all__ = ["TourGuideApp", "QUESTIONS"]

log = logging.getLogger(__name__)

QUESTIONS = {"origin": "Where are you from?", "city": "Which city were you born in?"}
#: How long a guide whose every stop overlaps a lower id's next point waits before going.
OVERLAP_WAIT_S = 1.0
#: Real seconds a registration waits for every live guide to know the visitor (about two
#: beats), within TourGuide.registerVisitor's deadline of 5 s.
CONFIRM_WAIT_S = 3.0
#: How many of the latest told items ``TourGuideApp.told`` keeps.
TOLD_KEPT = 200


class TourGuideApp:
    """``drive(place) -> bool`` moves the robot (True on arrival); ``say(text, language)``
    speaks (a language code, mrtm.core.languages); ``languages`` are the ones it speaks;
    ``ask(pid, key, question) -> str`` is the visitor's answer; ``send(msg)`` and
    ``publish(status)`` reach the other guides; ``floor_of(place)`` and the planner's
    ``places`` (a ``Distances``: the deployed guide's are the building graph's, as its base
    drives) give the building, which must hold every content item's place.
    ``on_plan(places)``, if set, is told each topic's planned stops, from where the guide
    is (empty when nothing is left to tell); ``records.publish``, if set, gets every item
    told and the answers to others' wants (``mrtm.tour.records``). ``tour`` is the tour
    task the robot holds, as its behaviours say."""

    def __init__(self, robot: str, kb: KnowledgeBase, topics, places, start_place: str,
                 drive: Callable[[str], bool], say: Callable[[str], None],
                 ask: Callable[[str, str, str], str], send: Callable[[Message], None],
                 publish: Callable[[GuideStatus], None], floor_of: Callable[[str], int],
                 settings: GuideSettings = GuideSettings(),
                 clock: Callable[[], float] = time.time, incarnation: int | None = None,
                 languages: tuple[str, ...] = DEFAULT):
        self.robot = robot
        self.kb = kb
        self.languages = tuple(languages)
        for language in self.languages:
            sentence("topic", language, topic="")   # ConfigError now if not compiled
        self.labels = TopicLabels.load()         # topics named in the group's language
        self.topics = frozenset(topics)
        self.places = places
        self.location = start_place
        self.drive, self.say, self.ask = drive, say, ask
        self.publish_status = publish
        self.floor_of = floor_of
        self.settings = settings
        self.clock = clock
        self.lock = threading.RLock()
        r = kb.iri(robot)
        kb.add([(r, RDF.type, GT.Companion)]
               + [(r, GT.hasInterest, kb.topic_iri(t)) for t in sorted(self.topics)]
               + [(r, GT.language, Literal(lang)) for lang in self.languages])
        self.context = KbContext(kb)
        nowhere = sorted(f"{c.id} at {c.location}" for c in self.context.contents.values()
                         if c.location not in places)
        if nowhere:
            raise ConfigError(f"{robot}: content at places the building does not have: "
                              + ", ".join(nowhere[:5]) + (" ..." if len(nowhere) > 5 else ""))
        self.guide = Guide(robot, send, clock, self.context, settings.exchange_config(),
                           incarnation or int(time.time() * 1000))
        self.peers: dict[str, GuideStatus] = {}
        self.topic: str | None = None
        self.next_location = ""
        self.records = GuideRecords(robot)      # the latest items told; told_count: them all
        self.told_count = 0
        self.tour = ""
        self.greeted: set[str] = set()
        self.exchanges = 0
        self._met: set[tuple[str, int]] = set()               # (peer, floor) exchanged at
        self._planned_for: tuple[str, ...] = ()
        self._toured: set[str] = set()     # members whose tour has started
        self.stalled = False               # the last topic stopped: the robot could not drive
        self.on_plan: Callable[[list[str]], None] = lambda places: None
        self.visitor_data = VisitorData(self, settings.retention_s, clock)
        self.history = ReturnHistory(settings.return_retention_s)   # returning visitors'
        self.heard_before: dict[str, int] = {}      # items a returning visitor came with
        self.content_changed = False       # a content change came: plan again (tour.content)

    # -- visitors ---------------------------------------------------------------------
    def admit(self, participant: Participant) -> None:
        """A visitor joins this guide's group (from the receptionist)."""
        with self.lock:
            self.kb.add(self.kb.profile_triples(participant))
            self.guide.admit(participant.id)

    def register(self, visitor: Participant, picture: str = "") -> str:
        """A visitor handed to this guide (``mrtm.tour.visitors.registration``) joins its
        group; one already in it has their profile replaced. A visitor who names no language
        is toured in the group's. Where to meet the group now (where the guide is, or its
        next stop). BadArguments when another guide holds them, or for a language this
        guide does not speak."""
        language = visitor.profile.get("language") or self.language()
        if language not in self.languages:
            raise BadArguments(f"{self.robot} speaks {', '.join(self.languages)}, not "
                               f"{language!r}: a tour in it goes to a guide that does")
        visitor = Participant(visitor.id, visitor.interests, visitor.knowledge,
                              {**visitor.profile, "language": language})
        with self.lock:
            known = visitor.id in self.guide.roster.members()
            if not known:
                self.guide.admit(visitor.id)        # BadArguments when held elsewhere
            self.records.pictures.drop(visitor.id)
            if picture:
                key = self.records.pictures.add(visitor.id, picture)
                visitor = Participant(visitor.id, visitor.interests, visitor.knowledge,
                                      {**visitor.profile, "picture": PICTURE_URN + key})
            u = self.kb.iri(visitor.id)
            if known:
                self.kb.remove([(u, prop, o) for prop in (*PROFILE_FIELDS.values(), GT.hasInterest)
                                for o in list(self.kb.engine.objects(u, prop))])
            self.kb.add(self.kb.profile_triples(visitor))
            if not known and is_returning(visitor.id):
                self.heard_before[visitor.id] = self._remember(visitor.id)
            return self.next_location or self.location

    def _remember(self, pid: str) -> int:
        """A returning visitor knows what the team heard them hear on earlier visits (the
        items still in the building): recorded as those tours; how many."""
        now = self.clock()
        stamp = datetime.fromtimestamp(now, tz=timezone.utc).strftime("%Y-%m-%dT%H:%M:%S")
        earlier = [(cid, guide) for cid, guide in sorted(self.history.of(pid, now).items())
                   if cid in self.context.contents]
        for n, (cid, guide) in enumerate(earlier, 1):
            self.kb.record_tour(GuidedTour(f"{self.robot}_earlier_{pid}_{n}", cid, guide,
                                           (pid,), stamp))
        return len(earlier)

    def confirm(self, pid: str, timeout_s: float = CONFIRM_WAIT_S, poll_s: float = 0.02) -> None:
        """Return once the admission of ``pid`` would survive this guide's death (every
        live guide knows of it: ``Guide.confirmed``). Busy after ``timeout_s`` of real time,
        the admission withdrawn, so that nobody is told of a visitor only this guide knows."""
        end = time.monotonic() + timeout_s
        while True:
            with self.lock:
                if self.guide.confirmed(pid):
                    return
                if time.monotonic() >= end:
                    self.guide.dismiss(pid)
                    raise Busy(f"{self.robot} could not make {pid}'s admission known to "
                               f"the other guides within {timeout_s:g} s (live: "
                               f"{', '.join(r for r, _ in self.guide.peers.live()) or 'none'}"
                               "); ask again")
            time.sleep(poll_s)

    def on_record(self, record) -> None:
        """A guide record or want heard on the bus (``mrtm.tour.records``); an item another
        guide told a returning visitor goes into their history."""
        if isinstance(record, TourRecord) and record.robot != self.robot:
            self._heard(record.members, record.content, record.robot)
            with self.lock:
                self.records.heard.append(record)
            return
        self.records.handle(record, self.pictures_named() if isinstance(record, Picture)
                            else {})

    def _heard(self, members, content: str, guide: str) -> None:
        with self.lock:
            self.history.heard([p for p in members if p not in self.visitor_data.erased],
                               content, guide, self.clock())

    def pictures_named(self) -> dict[str, str]:
        """Picture key -> visitor, of the pictures this guide's group's profiles name."""
        return {key: p.id for p in self.group()
                if (key := picture_key(p.profile.get("picture", "")))}

    def members(self) -> tuple[str, ...]:
        with self.lock:
            return self.guide.roster.members()

    def present(self) -> set[str]:
        """The visitors still touring: this guide's group and, as last heard, the others'."""
        with self.lock:
            return set(self.guide.roster.members()) | {
                pid for s in self.peers.values() for pid in s.members}

    def forgotten(self, pid: str) -> None:
        """A visitor's data went (retention): the exchange and the greetings forget them."""
        with self.lock:
            self.guide.forget(pid)
            self.records.pictures.drop(pid)
            self.greeted.discard(pid)
            self._toured.discard(pid)
            self.heard_before.pop(pid, None)

    def group(self) -> list[Participant]:
        with self.lock:
            return [self.kb.participant(p) for p in self.guide.roster.members()]

    def language(self) -> str:
        """The language the group is toured in: the one most of its members chose (a tie:
        the first of this guide's languages among them); with no group, the guide's
        first."""
        return group_language([p.language for p in self.group()], self.languages)

    def converse(self) -> None:
        """Talk with the members met for the first time: ask what no guide asked yet."""
        for p in self.group():
            if p.id in self.greeted:
                continue
            self.greeted.add(p.id)
            if p.profile.get("consent") == "false":
                continue         # keeps their profile to themselves: nothing asked, kept
            name = p.profile.get("name", p.id)
            for key in ("origin", "city"):
                if key in p.profile:
                    continue
                language = self.language()
                self.say(sentence(key, language, name=name), language)
                answer = self.ask(p.id, key, QUESTIONS[key]).strip()
                if answer:
                    with self.lock:
                        self.kb.add([(self.kb.iri(p.id), PROFILE_FIELDS[key], _literal(answer))])
                break           # one question at a time: the next guide asks the next one

    # -- messages from the other guides -----------------------------------------------
    def handle(self, msg: Message) -> None:
        with self.lock:
            self.guide.handle(msg)
        if self.visitor_data.erased:        # an exchange may bring an erased visitor back
            self.visitor_data.enforce()

    def on_status(self, status: GuideStatus) -> None:
        if status.robot == self.robot:
            return
        with self.lock:
            before = self.peers.get(status.robot)
            new = before is None
            self.peers[status.robot] = status
            if new:
                self.guide.meet(status.robot)
        # heard again after half an exchange lease of silence: back from a cut, a restart
        if new or status.utime - before.utime > self.guide.config.lease * 5e5:
            self.visitor_data.met_again(status.robot)

    def tick(self) -> None:
        with self.lock:
            self.guide.tick()
        self.visitor_data.tick()

    def on_privacy(self, req):
        """An erasure request or a question about whom it holds: the answer."""
        return self.visitor_data.handle(req)

    # -- the tour ---------------------------------------------------------------------
    def status(self) -> GuideStatus:
        """What the others and the interface see: the group as far as it would survive
        this guide's death; visitors admitted since, not yet known to every live guide,
        as joining."""
        with self.lock:
            held = set(self.guide.roster.members())
            joining = tuple(p for p in self.guide.pending() if p in held)
            group = tuple(self._member(p) for p in self.group() if p.id not in joining)
        return GuideStatus(self.robot, int(self.clock() * 1e6), self.topic or "",
                           self.location, self.next_location, self.floor_of(self.location),
                           group, self.told_count, tuple(sorted(self.topics)),
                           self.transfers_in(), self.tour, joining)

    def coverage(self, p: Participant) -> float:
        """Share of the building's content on ``p``'s interests, told in their language,
        that ``p`` has heard."""
        relevant = {c.id for c in self.context.contents.values()
                    if c.topic in p.interests and p.language in c.languages}
        return len(relevant & p.knowledge) / len(relevant) if relevant else 1.0

    def offer(self, interests, language: str) -> int:
        """What this guide can tell a group of ``interests`` in ``language`` ('' its
        first): per mille of the building's content on them in that language that is on
        its topics; 0 for a language it does not speak, or nothing to tell."""
        language = language or self.languages[0]
        if language not in self.languages:
            return 0
        with self.lock:
            return offered(self.context.contents.values(), self.topics, interests, language)

    def _member(self, p: Participant) -> Member:
        pr = p.profile
        return Member(p.id, pr.get("name", ""), pr.get("age", ""), pr.get("origin", ""),
                      pr.get("city", ""), tuple(sorted(p.interests)), self.coverage(p),
                      pr.get("consent") != "false", picture_key(pr.get("picture", "")),
                      pr.get("language", ""))

    def transfers_in(self) -> int:
        """Participants this guide has received from other guides (or re-homed)."""
        return self.guide.received

    # -- operator commands (Robot Guide Interface) ------------------------------------
    def command(self, cmd: GuideCommand) -> str:
        """Apply an operator's change; returns what was done, for the log."""
        if cmd.command == "remove":
            with self.lock:
                done = self.guide.dismiss(cmd.participant.id)
            return f"removed {cmd.participant.id}" if done else \
                f"remove {cmd.participant.id} refused: not in this group or being handed over"
        self.set_topics(cmd.topics)
        return f"topics now {', '.join(sorted(self.topics))}"

    def set_topics(self, topics) -> None:
        with self.lock:
            r = self.kb.iri(self.robot)
            old = [(r, GT.hasInterest, self.kb.topic_iri(t)) for t in self.topics]
            self.topics = frozenset(topics)
            self.kb.remove(old)
            self.kb.add([(r, GT.hasInterest, self.kb.topic_iri(t)) for t in sorted(self.topics)])

    def _others(self) -> list[Coverage]:
        return [Coverage(s.robot, s.topic or None, s.location or None)
                for s in self.peers.values()]

    def maybe_exchange(self, at_start: bool = False) -> None:
        """One exchange round with every guide on this floor not met here yet (or every
        guide at the start): the matching weighs them all at once, so a visitor goes
        straight to the guide that serves them best."""
        on = self.settings.exchange_on
        if on == "never" or (at_start and on == "proximity") or (not at_start and on == "start"):
            return
        floor = self.floor_of(self.location)
        with self.lock:
            if self.guide.busy():
                return
            peers = [peer for peer, s in sorted(self.peers.items())
                     if at_start or (s.floor == floor and (peer, floor) not in self._met)]
            if not peers:
                return
            self._met |= {(peer, floor) for peer in peers}
            self.exchanges += 1
            log.info("%s: exchange with %s (%s)", self.robot, ", ".join(peers),
                     self.settings.mode)
            self.guide.start(peers, self.settings.mode)

    def exchange_now(self, everyone: bool = False) -> int:
        """An operator's exchange: with each guide on this floor, met here before or not
        (``everyone``: with every guide, as at the start); returns how many started."""
        with self.lock:
            before = self.exchanges
            self._met.clear()
            self.maybe_exchange(at_start=everyone)
            return self.exchanges - before

    def plan(self):
        """The topic and stops for the group as it is now (None when nothing is left), of
        the content told in the group's language; what other guides told its members
        lately counts as known (a visitor handed over while their last guide told an item
        after the exchange's delta left)."""
        group = self.group()
        with self.lock:                 # what others told them lately, and this KB lacks
            missed = self.records.unheard(group, self.context.contents)
            for r, pids in missed:
                pids = [p for p in pids if p not in self.visitor_data.erased]
                if pids:
                    self.kb.record_tour(_tour(f"{self.robot}_heard_{r.robot}_{r.seq}",
                                              r.content, r.robot, pids, r.utime / 1e6))
        group = self.group() if missed else group
        language = group_language([p.language for p in group], self.languages)
        with self.lock:
            contents = [c for c in self.context.contents.values() if language in c.languages]
        if not group:
            return None, ()
        me = Robot(self.robot, topics=self.topics, location=self.location)
        sel = select_topic(me, group, contents, self.places, self._others(),
                           detail_threshold=self.settings.detail_threshold)
        if sel.selected is None:
            return None, ()
        stops = plan_delivery(me, sel.selected, group, contents, self.places, self._others(),
                              detail_threshold=self.settings.detail_threshold)
        if not any(stop.contents for stop in stops):
            # what is left are details too few in the group care for (ContentGain 0)
            return None, ()
        return sel.selected, stops

    def run_topic(self) -> str | None:
        """Give one topic; returns it, or None when nothing interesting is left."""
        self.converse()
        joined = set(self.members()) - self._toured
        if joined:                        # a new group (or newcomers) starts its tour
            self._toured |= joined
            self.maybe_exchange(at_start=True)
        self.content_changed = False
        topic, stops = self.plan()
        self.topic = topic
        self.on_plan([self.location, *(s.location for s in stops)] if topic else [])
        if topic is None:
            self.publish_status(self.status())
            return None
        self.stalled = False
        language = self.language()
        self.say(sentence("topic", language, topic=self.labels.name(topic, language)),
                 language)
        remaining = list(stops)
        while remaining:
            stop = self._next_stop(remaining)
            remaining.remove(stop)
            self.next_location = stop.location
            self.publish_status(self.status())
            if not self.drive(stop.location):
                log.warning("%s: could not reach %s", self.robot, stop.location)
                self.stalled = True
                break
            self.location = stop.location
            self.tell(stop)
            self.maybe_exchange()
            self.converse()
            if set(self.members()) != set(self._planned_for) or self.content_changed:
                break                     # the group or the content changed: plan again
        self.next_location = ""
        return topic

    def _next_stop(self, remaining):
        """The next stop under the overlap rule: on the same next point as a guide with a
        lower id, this guide takes another of its stops (or waits once, then goes)."""
        for attempt in range(2):
            with self.lock:
                announced = {r: s.next_location or None for r, s in self.peers.items()}
            nxt = replan_next(self.robot, self.location, [s.location for s in remaining],
                              announced, self.places)
            if nxt is not None:
                return next(s for s in remaining if s.location == nxt)
            time.sleep(OVERLAP_WAIT_S)
        return remaining[0]

    def tell(self, stop) -> None:
        members = self.members()
        self._planned_for = members
        language = self.language()
        for cid in stop.contents:
            content = self.context.contents.get(cid)
            text = content.text(language) if content is not None else None
            if text is None:            # retired, or the group's language changed, since
                continue                # the plan
            self.say(text or sentence("item", language, item=cid), language)
            with self.lock:
                self.told_count += 1
                now = self.clock()
                tour_id = f"{self.robot}_tour_{self.told_count}_{int(now)}"
                self.kb.record_tour(_tour(tour_id, cid, self.robot, members, now))
            self.records.told_item(self.told_count, int(now * 1e6), self.location,
                                   content.topic, cid, members)
            self._heard(members, cid, self.robot)
        self.publish_status(self.status())

    def run(self, stop: threading.Event, idle_wait: float = 1.0) -> None:
        """Tour until ``stop``: exchange at the start, then topic after topic."""
        self._planned_for = self.members()
        self.publish_status(self.status())
        while not stop.is_set():
            if self.next_topic() is None or self.stalled:
                self.maybe_exchange()
                stop.wait(idle_wait)

    def next_topic(self) -> str | None:
        """Plan for the group as it is now and give one topic (see ``run_topic``)."""
        self._planned_for = self.members()
        return self.run_topic()


def _tour(tour_id, content, robot, members, now):
    stamp = datetime.fromtimestamp(now, tz=timezone.utc).strftime("%Y-%m-%dT%H:%M:%S")
    return GuidedTour(tour_id, content, robot, tuple(members), stamp)


def _literal(text: str):
    return Literal(text)
