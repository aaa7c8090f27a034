"""Two tour guides (TourGuideApp) on the in-memory bus: topics, deltas, a participant
moving to the guide that serves them better, and the dialogue carried over."""
import threading
import time
from pathlib import Path

import pytest

from mrtm.teambus import MemoryBus
from mrtm.kb import KnowledgeBase
from mrtm.wire.listeners import GuideLink
from mrtm.planner import Floorplan
from mrtm.collab.status import GuideCommand, Member, Picture, RecordWant, TourRecord
from mrtm.core.errors import BadArguments, Busy
from mrtm.visitor_profile import avatar
from mrtm.semantic.concepts import Participant
from mrtm.tour import GuideSettings, TourGuideApp
from mrtm.tour.visitors import registration

DATA = Path(__file__).with_name("two_guides.ttl")


def _guide(bus, robot, topics, settings, transcript, answers):
    kb = KnowledgeBase(robot=robot)
    kb.load(DATA)
    places = Floorplan(kb.locations())
    transport = bus.transport()
    link = GuideLink(transport, robot)        # as the guide node wires it
    app = TourGuideApp(
        robot, kb, topics, places, "Elevator-7",
        drive=lambda place: True,
        say=lambda text, language: transcript.append((robot, text)),
        ask=lambda pid, key, q: answers.get(pid, {}).get(key, ""),
        send=link.send, publish=link.publish,
        floor_of=lambda place: places.get(place).floor, settings=settings)
    link.attach(app.handle, app.on_status)
    return app, transport


ANSWERS = {"anna": {"origin": "Spain", "city": "Madrid"},
           "bob": {"origin": "Belgium", "city": "Ghent"},
           "carl": {"origin": "Chile", "city": "Santiago"},
           "dana": {"origin": "Denmark", "city": "Aarhus"}}


@pytest.fixture
def pair():
    bus = MemoryBus()
    transcript = []
    settings = GuideSettings(strategy="interests", exchange_on="start")
    a, ta = _guide(bus, "cobot1", {"research", "people"}, settings, transcript, ANSWERS)
    b, tb = _guide(bus, "cobot2", {"architecture"}, settings, transcript, ANSWERS)
    a.admit(Participant("anna", frozenset({"research"}), profile={"name": "Anna"}))
    a.admit(Participant("bob", frozenset({"architecture"}), profile={"name": "Bob"}))
    b.admit(Participant("carl", frozenset({"architecture"}), profile={"name": "Carl"}))
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            a.tick()
            b.tick()
            time.sleep(0.01)

    t = threading.Thread(target=ticker, daemon=True)
    t.start()
    yield a, b, transcript
    stop.set()
    ta.close()
    tb.close()


def _wait(cond, timeout=5.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.02)
    return False


def test_a_participant_moves_to_the_better_guide_and_both_agree_on_knowledge(pair):
    a, b, transcript = pair
    # cobot1 tells research first, with Bob still in its group
    a.publish_status(a.status())
    b.publish_status(b.status())
    assert _wait(lambda: "cobot2" in a.peers and "cobot1" in b.peers)
    a.converse()
    assert a.run_topic() == "research"
    told_bob = {r.content for r in a.records.told if "bob" in r.members}
    assert told_bob == {"lab_intro", "lab_projects", "vision_intro"}
    sent_before = a.context.bytes_sent
    b.maybe_exchange(at_start=True)         # cobot2 takes over (B) whoever fits it better
    assert _wait(lambda: "bob" in b.members() and "bob" not in a.members())
    assert a.members() == ("anna",) and set(b.members()) == {"bob", "carl"}
    assert a.context.bytes_sent > sent_before
    # both knowledge bases infer the same knowledge for Bob from the exchanged tours
    assert b.kb.knowledge("bob") == a.kb.knowledge("bob") == told_bob
    # a second exchange with nothing new sends no knowledge
    first_delta = a.context.deltas_sent[-1]
    assert first_delta > 0
    b._met.clear()
    b.maybe_exchange(at_start=True)
    assert _wait(lambda: not b.guide.busy() and not a.guide.busy())
    assert a.context.deltas_sent[-1] < first_delta
    assert a.context.deltas_sent[-1] <= 16


def test_the_dialogue_carries_over_between_guides(pair):
    a, b, transcript = pair
    a.publish_status(a.status())
    b.publish_status(b.status())
    assert _wait(lambda: "cobot2" in a.peers and "cobot1" in b.peers)
    a.converse()                             # cobot1 asks Bob his country
    assert ("cobot1", "Bob, where are you from?") in transcript
    b.maybe_exchange(at_start=True)
    assert _wait(lambda: "bob" in b.members())
    b.converse()                             # cobot2 knows the country: asks the city
    said_by_b = [text for robot, text in transcript if robot == "cobot2"]
    assert "Bob, which city were you born in?" in said_by_b
    assert "Bob, where are you from?" not in said_by_b
    assert b.kb.participant("bob").profile["origin"] == "Belgium"
    assert b.kb.participant("bob").profile["city"] == "Ghent"


def test_a_guide_plans_topics_until_nothing_is_left(pair):
    a, b, transcript = pair
    topics = []
    while (t := a.run_topic()) is not None:
        topics.append(t)
    # cobot1 knows research and people; nobody in its group cares for people, and
    # architecture (Bob's) is not a topic cobot1 knows
    assert topics == ["research"]
    assert a.kb.knowledge("anna") == {"lab_intro", "lab_projects", "vision_intro"}
    assert a.plan() == (None, ())
    members = {m.id: m for m in a.status().group}
    assert members["anna"].coverage == 1.0 and members["anna"].name == "Anna"
    assert members["bob"].coverage == 0.0 and members["bob"].interests == ("architecture",)


def _registered(visitor, consent=True, **profile):
    """TourGuide.registerVisitor's arguments, as the guide's node has them opened."""
    args = {"taskId": "cobot1:ab12cd-1", "visitor": visitor, "name": "", "age": "",
            "origin": "", "interests": "", "picture": "", "language": "", "consent": consent,
            **profile}
    return registration(args)


def test_a_registered_visitor_joins_and_operator_commands_change_the_guide(pair):
    a, b, transcript = pair
    assert a.register(*_registered("eve", name="Eve", age="29", interests="people")) == \
        "Elevator-7"                  # where to meet the group: the guide is there
    assert "eve" in a.members()
    eve = a.kb.participant("eve")
    # toured in the group's language, as she named none
    assert eve.profile == {"name": "Eve", "age": "29", "language": "en"}
    assert eve.interests == {"people"}
    # registered again (an operator correcting it): one profile, replaced
    a.register(*_registered("eve", name="Eve", origin="Peru", interests="people,research"))
    eve = a.kb.participant("eve")
    assert eve.profile == {"name": "Eve", "origin": "Peru", "language": "en"}
    assert eve.interests == {"people", "research"} and a.members().count("eve") == 1
    a.publish_status(a.status())           # the guides meet: cobot2 hears whom cobot1 holds
    b.publish_status(b.status())
    assert _wait(lambda: "anna" in b.guide.ledger)
    with pytest.raises(BadArguments, match="already known"):      # cobot1's visitor
        b.register(*_registered("anna", interests="research"))
    for bad, problem in (({"age": "old"}, "age"), ({"interests": "a b"}, "interests"),
                         ({"picture": "http://x/a.png"}, "picture"), ({"visitor": "a b"},
                                                                     "visitor")):
        with pytest.raises(BadArguments, match=problem):
            _registered(**{"visitor": "fay", **bad})
    assert a.command(GuideCommand("cobot1", "remove", Member("bob"))) == "removed bob"
    assert "bob" not in a.members()
    assert a.command(GuideCommand("cobot1", "set_topics", topics=("people",))) == "topics now people"
    assert a.kb.robot("cobot1").topics == {"people"}
    assert a.run_topic() == "people"


def test_a_registration_is_answered_once_every_live_guide_knows_the_visitor(pair):
    a, b, _ = pair
    a.publish_status(a.status())           # the guides meet
    b.publish_status(b.status())
    assert _wait(lambda: "anna" in b.guide.ledger)
    a.register(*_registered("gil", interests="people"))
    assert "gil" in a.status().joining and "gil" not in b.guide.ledger
    a.confirm("gil", timeout_s=5.0)
    assert "gil" in b.guide.ledger          # cobot2 would re-home gil were cobot1 to die
    assert "gil" not in a.status().joining
    assert "gil" in [m.id for m in a.status().group]


def test_a_registration_no_live_guide_acknowledges_is_withdrawn_with_busy():
    bus = MemoryBus()
    settings = GuideSettings(strategy="interests", exchange_on="start")
    a, ta = _guide(bus, "cobot1", {"research"}, settings, [], {})
    b, tb = _guide(bus, "cobot2", {"architecture"}, settings, [], {})
    a.on_status(b.status())                 # cobot1 knows cobot2, which never answers
    tb.close()
    a.register(*_registered("hal", interests="research"))
    with pytest.raises(Busy, match="hal's admission .* within 0.3 s .*cobot2"):
        a.confirm("hal", timeout_s=0.3)
    assert "hal" not in a.members() and a.status().joining == ()
    ta.close()
    tb.close()


def test_on_an_overlap_the_higher_id_takes_another_stop(pair):
    a, b, transcript = pair
    from mrtm.collab.status import GuideStatus
    from mrtm.planner import Stop
    stops = [Stop("Office-7001", ("lab_intro",), False), Stop("Office-7002", ("vision_intro",), False)]
    b.on_status(GuideStatus("cobot1", next_location="Office-7001", floor=7))
    assert b._next_stop(list(stops)).location == "Office-7002"    # cobot2 > cobot1: re-plans
    a.on_status(GuideStatus("cobot2", next_location="Office-7001", floor=7))
    assert a._next_stop(list(stops)).location == "Office-7001"    # the lower id keeps its path


def test_details_too_few_care_for_end_the_tour_instead_of_looping(pair):
    a, b, transcript = pair
    # only Anna of Anna, Bob and Cora cares for research: once she has heard the
    # introductions, the details (lab_projects) are for 1 of 3 < 50%: nothing to deliver
    a.admit(Participant("cora", frozenset({"architecture"})))
    a.kb.add_knowledge("anna", "lab_intro")
    a.kb.add_knowledge("anna", "vision_intro")
    assert a.plan() == (None, ())
    assert a.run_topic() is None


def test_a_visitor_without_consent_is_asked_nothing_and_kept_as_interests(pair):
    a, b, transcript = pair
    a.register(*_registered("v-0d4a0d4a", consent=False, name="Dana", origin="Denmark",
                            interests="architecture", picture=avatar("x", "D")))
    a.converse()
    assert not any("v-0d4a0d4a" in line or "Dana" in line for _, line in transcript)
    kept = a.kb.participant("v-0d4a0d4a")
    # the interests and the language they are toured in, nothing of themselves
    assert kept.profile == {"consent": "false", "language": "en"}
    assert kept.interests == {"architecture"}
    shown = next(m for m in a.status().group if m.id == "v-0d4a0d4a")
    assert not shown.consent and shown.name == shown.origin == ""
    # what travels to another guide names nobody: no profile beyond the refusal and the
    # language
    a.publish_status(a.status())
    b.publish_status(b.status())
    assert _wait(lambda: "cobot2" in a.peers)
    delta = a.kb.export_delta("cobot2", ("v-0d4a0d4a",))
    assert b"profileConsent" in delta and b"name" not in delta.lower().replace(
        b"hasknowledge", b"")


def test_pictures_are_named_by_key_and_travel_only_on_request(pair):
    a, b, transcript = pair
    published = []
    a.records.publish = b.records.publish = published.append
    picture = avatar("v-00000001", "Fay")
    a.register(*_registered("v-00000001", name="Fay", interests="research",
                            picture=picture))
    key = next(m.picture for m in a.status().group if m.id == "v-00000001")
    assert key and a.records.pictures.get(key) == picture
    delta = a.kb.export_delta("cobot2", ("v-00000001",)).decode()
    assert key in delta and picture[30:60] not in delta     # an exchange carries the key
    # a guide that holds Fay's profile but not her picture asks any holder for it
    b.kb.add(b.kb.profile_triples(a.kb.participant("v-00000001")))
    b.guide.admit("v-00000002")            # (a stand-in for a hand-over: the roster)
    named = {key: "v-00000001"}
    b.records.handle(Picture("cobot1", key, picture), named)   # not asked for: not kept
    assert b.records.pictures.get(key) is None
    want = b.records.want(named)
    assert want == RecordWant("cobot2", pictures=(key,)) and b.records.want(named) is None
    a.records.handle(want, a.pictures_named())
    assert published[-1] == Picture("cobot1", key, picture)
    b.records.handle(published[-1], named)
    assert b.records.pictures.get(key) == picture
    b.records.handle(Picture("cobot1", "other", picture), named)     # named by nobody
    assert b.records.pictures.get("other") is None
    # every item told is a record; the ones after a number are sent again on request
    assert a.run_topic() == "research"
    told = [r for r in published if isinstance(r, TourRecord)]
    assert told and told[-1].seq == a.told_count and "v-00000001" in told[-1].members
    assert told[-1].topic == "research" and told[-1].place.startswith("Office-")
    published.clear()
    a.records.handle(RecordWant("interface", "cobot1", a.told_count - 1), {})
    assert published == [told[-1]]
    # erasure takes the picture with the profile
    from mrtm.collab.status import PrivacyRequest
    assert a.on_privacy(PrivacyRequest("forget", "f1", "operator", "v-00000001")).held
    assert a.records.pictures.get(key) is None


def test_what_another_guide_told_a_visitor_it_handed_over_is_not_told_again(pair):
    a, b, transcript = pair
    # cobot2 told Anna an item after the exchange's delta left (she was still walking with
    # it), and Dana, who joins cobot1 later: its record is heard before and after she comes
    now_us = int(time.time() * 1e6)
    a.on_record(TourRecord("cobot2", 41, now_us, "Office-7001", "research", "lab_intro",
                           ("anna", "dana")))
    a.admit(Participant("dana", frozenset({"research"}), profile={"name": "Dana"}))
    assert "lab_intro" not in a.kb.knowledge("anna")
    assert a.run_topic() == "research"
    told = [r for r in a.records.told]
    assert "lab_intro" not in {r.content for r in told}            # nobody of the group
    assert {"lab_projects", "vision_intro"} <= {r.content for r in told}
    assert {"anna", "dana"} <= {p for r in told for p in r.members}
    assert "lab_intro" in a.kb.knowledge("anna") and "lab_intro" in a.kb.knowledge("dana")
    assert "lab_intro" not in a.kb.knowledge("bob")                # not named by it
    # heard again (a guide's records sent again on a want): nothing new to record
    a.on_record(TourRecord("cobot2", 41, now_us, "Office-7001", "research", "lab_intro",
                           ("anna",)))
    assert a.records.unheard(a.group(), a.context.contents) == []
