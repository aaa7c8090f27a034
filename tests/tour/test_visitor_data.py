"""A visitor's data erased across three guides on request, each saying so, and forgotten a
retention time after their tour with a guide ended; checked by asking each knowledge base
in SPARQL, as mrtm-kb would."""
import threading
import time

from mrtm.collab.status import PrivacyRequest
from mrtm.core.clock import ManualClock
from mrtm.kb import KnowledgeBase
from mrtm.planner import Floorplan
from mrtm.semantic.concepts import Participant
from mrtm.teambus import MemoryBus, channels
from mrtm.wire import collab_codec
from mrtm.wire.listeners import GuideLink
from mrtm.tour import GuideSettings, TourGuideApp
from test_two_guides import DATA

DANA = "v-0d4a0d4a"
NAMES = """PREFIX gt: <http://example.org/mrtm/guided_tour#>
PREFIX data: <http://example.org/mrtm/data#>
SELECT ?p ?v WHERE {{ data:{pid} ?p ?v .
  FILTER (?p IN (gt:name, gt:age, gt:placeOfOrigin, gt:city, gt:picture)) }}"""
ANYTHING = """PREFIX data: <http://example.org/mrtm/data#>
SELECT ?p ?v WHERE {{ data:{pid} ?p ?v }}"""


def _guide(bus, robot, clock=time.time, retention_s=3600.0):
    kb = KnowledgeBase(robot=robot)
    kb.load(DATA)
    places = Floorplan(kb.locations())
    transport = bus.transport()
    link = GuideLink(transport, robot)
    app = TourGuideApp(robot, kb, {"research"}, places, "Elevator-7", drive=lambda p: True,
                       say=lambda text, language: None, ask=lambda pid, key, q: "", send=link.send,
                       publish=link.publish, floor_of=lambda p: places.get(p).floor,
                       settings=GuideSettings(retention_s=retention_s), clock=clock)
    link.attach(app.handle, app.on_status, None, app.on_privacy)
    return app, transport


def test_an_erasure_request_reaches_three_guides_and_each_says_so():
    bus = MemoryBus()
    guides = [_guide(bus, f"cobot{i}") for i in (1, 2, 3)]
    a = guides[0][0]
    a.admit(Participant(DANA, frozenset({"research"}), profile={
        "name": "Dana", "age": "41", "origin": "Denmark", "city": "Aarhus"}))
    for other, _ in guides[1:]:      # the others learnt Dana's profile in an exchange
        other.kb.import_delta(a.kb.export_delta(other.robot, (DANA,)))
    for g, _ in guides:
        assert len(g.kb.query(NAMES.format(pid=DANA))) == 4
    operator = bus.transport()
    answers = []
    done = threading.Event()

    def on_answer(channel, data):
        got = collab_codec.decode_privacy(data)
        if got.kind == "forgot":
            answers.append(got)
            if len(answers) == 3:
                done.set()
    operator.subscribe(channels.PRIVACY, on_answer)
    operator.publish(channels.PRIVACY, collab_codec.encode_privacy(
        PrivacyRequest("forget", "f1", "operator", DANA)))
    assert done.wait(5)
    assert sorted((r.robot, r.held, r.visitor) for r in answers) == [
        ("cobot1", True, DANA), ("cobot2", True, DANA), ("cobot3", True, DANA)]
    for g, _ in guides:
        assert g.kb.query(NAMES.format(pid=DANA)) == []
    # Dana tours on with cobot1: her interests stay, nobody will ask her anything again
    assert DANA in a.members() and a.kb.participant(DANA).interests == {"research"}
    assert a.kb.participant(DANA).profile == {"consent": "false"}
    assert a.on_privacy(PrivacyRequest("who", "w1", "operator")).visitors == ()
    for _, t in guides:
        t.close()
    operator.close()


def test_a_visitor_is_forgotten_a_retention_time_after_their_tour_here_ended():
    clock = ManualClock(1000.0)
    app, transport = _guide(MemoryBus(), "cobot1", clock.now, retention_s=600.0)
    app.admit(Participant(DANA, frozenset({"research"}), profile={"name": "Dana"}))
    app.tick()
    assert app.on_privacy(PrivacyRequest("who", "w1", "op")).visitors == (DANA,)
    with app.lock:
        app.guide.dismiss(DANA)              # her tour with cobot1 is over
    app.tick()
    clock.advance(599.0)
    app.tick()
    assert app.kb.query(ANYTHING.format(pid=DANA))           # kept until the retention time
    clock.advance(2.0)
    assert app.visitor_data.tick() == [DANA]
    assert app.kb.query(ANYTHING.format(pid=DANA)) == []      # every fact naming her
    transport.close()


def test_a_forgotten_visitor_leaves_the_exchange_and_old_tours_are_compacted():
    clock = ManualClock(1_300_000_000.0)
    app, transport = _guide(MemoryBus(), "cobot1", clock.now, retention_s=600.0)
    app.admit(Participant(DANA, frozenset({"research"}), profile={"name": "Dana"}))
    app.admit(Participant("v-00000001", frozenset({"research"})))
    assert app.run_topic() == "research" and app.told_count > 0
    tours = """PREFIX gt: <http://example.org/mrtm/guided_tour#>
    SELECT ?t WHERE { ?t a gt:GuidedTour }"""
    told = len(app.kb.query(tours))
    assert told == app.told_count
    app.tick()
    with app.lock:
        assert not app.guide.forget(DANA)          # still in the group: nothing forgotten
        app.guide.dismiss(DANA)
        app.guide.dismiss("v-00000001")
    app.tick()
    clock.advance(601.0)
    assert sorted(app.visitor_data.tick()) == sorted([DANA, "v-00000001"])
    assert app.guide.roster.record(DANA) is None and DANA not in app.greeted
    assert app.kb.query(tours) and app.visitor_data.compactions == 0   # not an hour yet
    clock.advance(3600.0)
    app.tick()
    assert app.visitor_data.compactions == 1 and app.kb.query(tours) == []
    transport.close()


class Unplugged:
    """A transport on ``bus`` that carries nothing while ``up`` is False (a guide cut off,
    or down)."""

    def __init__(self, bus):
        self.t, self.up = bus.transport(), False
        self.counters = self.t.counters

    def publish(self, channel, data):
        if self.up:
            self.t.publish(channel, data)

    def subscribe(self, pattern, handler):
        self.t.subscribe(pattern, lambda ch, d: handler(ch, d) if self.up else None)

    def close(self):
        self.t.close()


def test_a_guide_away_during_an_erasure_brings_the_visitor_back_to_no_one():
    bus = MemoryBus()
    a, ta = _guide(bus, "cobot1")
    b, tb = _guide(bus, "cobot2")
    away = Unplugged(bus)
    kb = KnowledgeBase(robot="cobot3")
    kb.load(DATA)
    places = Floorplan(kb.locations())
    link = GuideLink(away, "cobot3")
    c = TourGuideApp("cobot3", kb, {"research"}, places, "Elevator-7", drive=lambda p: True,
                     say=lambda text, language: None, ask=lambda pid, key, q: "", send=link.send,
                     publish=link.publish, floor_of=lambda p: places.get(p).floor)
    link.attach(c.handle, c.on_status, None, c.on_privacy)
    for g in (a, b):
        g.visitor_data.publish = GuideLink(bus.transport(), g.robot).publish_privacy
    c.visitor_data.publish = link.publish_privacy
    dana = Participant(DANA, frozenset({"research"}), profile={
        "name": "Dana", "age": "41", "origin": "Denmark", "city": "Aarhus"})
    a.admit(dana)
    delta = a.kb.export_delta("cobot3", (DANA,))
    c.kb.import_delta(delta)                         # cobot3 learnt her before it went away
    for g in (a, b):                                 # the others know each other
        g.on_status(g.status())
        a.on_status(b.status()), b.on_status(a.status())
    operator = bus.transport()
    operator.publish(channels.PRIVACY, collab_codec.encode_privacy(
        PrivacyRequest("forget", "f1", "operator", DANA)))
    end = time.monotonic() + 5
    while (a.kb.holds_identity(DANA) or DANA not in b.visitor_data.erased) and \
            time.monotonic() < end:
        time.sleep(0.02)
    assert not a.kb.holds_identity(DANA) and c.kb.holds_identity(DANA)   # cobot3 was away
    # what cobot3 still holds, coming back in an exchange, is erased again at once
    b.kb.import_delta(c.kb.export_delta("cobot2", (DANA,)))
    assert b.kb.holds_identity(DANA)
    assert b.visitor_data.enforce() == [DANA] and not b.kb.holds_identity(DANA)
    # cobot3 is back: the first guide to hear it tells it whom they erased
    away.up = True
    link.publish(c.status())
    end = time.monotonic() + 5
    while c.kb.holds_identity(DANA) and time.monotonic() < end:
        time.sleep(0.02)
    assert not c.kb.holds_identity(DANA) and DANA in c.visitor_data.erased
    assert c.kb.query(NAMES.format(pid=DANA)) == []
    for t in (ta, tb, away, operator):
        t.close()


def test_the_visitors_held_are_found_from_the_profiles_held_not_by_asking_each_id():
    """enforce meets the erased with what is held: kb.identified() is exactly the ids for
    which holds_identity is true, however many visitors were erased."""
    app, _ = _guide(MemoryBus(), "cobot1")
    ids = [f"v-{i:016x}" for i in range(4)]
    for pid, profile in zip(ids, ({"name": "Dana"}, {"city": "Aarhus"}, {}, {"age": "41"})):
        app.admit(Participant(pid, frozenset({"research"}), profile=profile))
    app.kb.erase_profile(ids[3])
    assert app.kb.identified() == {p for p in ids if app.kb.holds_identity(p)} \
        == {ids[0], ids[1]}
    app.records.pictures.add(ids[2], "data:image/png;base64,AA==")
    app.visitor_data.erased.update((f"v-{i:016x}", time.time()) for i in range(10_000))
    assert app.visitor_data.enforce() == ids[:3]
    assert not app.kb.identified() and not app.records.pictures.visitors()
