"""Content changes (mrtm.kb.changes, mrtm.tour.content): what a change may say, whose
signature a guide takes, in which order, what it keeps and passes on; and a guide that
plans with a change from its next stop on, tells a new item and a changed text, and never
a retired one, while what a visitor heard before still counts."""
import json

import pytest

from mrtm.kb import KnowledgeBase
from mrtm.kb.vocab import GT, RDF
from mrtm.kb.changes import (MAX_TURTLE_BYTES, ChangeError, ContentChange, ContentHave,
                             ContentLog, apply_change, check_items, next_seq,
                             roster_verifier)
from mrtm.planner import Floorplan
from mrtm.security.identity import (Roster, RosterHolder, load_identity, load_roster,
                                    make_team)
from mrtm.semantic.concepts import Participant
from mrtm.teambus import MemoryBus
from mrtm.tour import TourGuideApp
from mrtm.tour.content import GuideContent
from mrtm.wire import collab_codec
from mrtm.wire.codec import DecodeError
from mrtm.wire.listeners import GuideLink

HEAD = """@prefix gt: <http://example.org/mrtm/guided_tour#> .
@prefix : <http://example.org/mrtm/data#> .
"""
BUILDING = HEAD + """
:Elevator-7 a gt:Elevator ; gt:floorNumber 7 ; gt:x 0.0 ; gt:y 0.0 .
:Office-7001 a gt:Office ; gt:floorNumber 7 ; gt:x 8.0 ; gt:y 0.0 .
:Office-7002 a gt:Office ; gt:floorNumber 7 ; gt:x 16.0 ; gt:y 0.0 .
:Office-7003 a gt:Office ; gt:floorNumber 7 ; gt:x 24.0 ; gt:y 0.0 .
:lab a gt:Content ; gt:hasMetadata gt:introduction , gt:research ;
    gt:onLocation :Office-7001 ; gt:tourInformation "The lab."@en ; gt:hasDetails :lab_arm .
:lab_arm a gt:Content ; gt:hasMetadata gt:details , gt:research ;
    gt:onLocation :Office-7001 ; gt:tourInformation "Its robot arm."@en .
:vision a gt:Content ; gt:hasMetadata gt:introduction , gt:research ;
    gt:onLocation :Office-7002 ; gt:tourInformation "The vision group."@en .
"""
NEW_ITEM = HEAD + """
:drones a gt:Content ; gt:hasMetadata gt:introduction , gt:research ;
    gt:onLocation :Office-7003 ; gt:tourInformation "The drone cage."@en ,
    "La jaula de drones."@es .
"""
PLACES = {"Elevator-7", "Office-7001", "Office-7002", "Office-7003"}


@pytest.fixture(scope="module")
def team(tmp_path_factory):
    folder = tmp_path_factory.mktemp("team")
    roster = make_team(folder, {"cobot1": ("companion", ("TourGuide",)),
                                "alice": ("operator", ()), "tank": ("receptionist", ())},
                       team="gates")
    return folder, roster


def _change(team, author="alice", seq=1, turtle=NEW_ITEM, retire=(), utime=1_000):
    folder, _ = team
    return ContentChange("gates", author, seq, utime, turtle, tuple(retire)).signed(
        load_identity(folder / f"{author}.id"))


def _log(team, path=None, holder=None):
    holder = holder or RosterHolder(load_roster(team[1]))
    return ContentLog("cobot1", roster_verifier(holder), path,
                      check=lambda c: check_items(c.turtle, PLACES, c.retire))


# -- what a change may say ------------------------------------------------------------

@pytest.mark.parametrize("turtle, message", [
    ("this is not turtle", "malformed Turtle"),
    (HEAD + ':cobot1 a gt:Companion .', "describes gt:Content items, not"),
    (HEAD + ':x a gt:Content ; gt:hasParticipant :ann .', "is not a property of a content"),
    (HEAD + '<http://elsewhere/x> a gt:Content .', "named in the data namespace"),
    (HEAD + ':x a gt:Content ; gt:onLocation :Office-7001 ; gt:hasMetadata gt:research ; '
            'gt:tourInformation "untagged" .', "tagged with one of the team's languages"),
    (HEAD + ':x a gt:Content ; gt:onLocation :Office-7001 ; gt:hasMetadata gt:research ; '
            'gt:tourInformation "hallo"@de .', "not 'de'"),
    (HEAD + ':x a gt:Content ; gt:hasMetadata gt:research ; gt:tourInformation "a"@en .',
     "x: an item needs gt:onLocation"),
    (HEAD + ':x a gt:Content ; gt:onLocation :Office-9999 ; gt:hasMetadata gt:research ; '
            'gt:tourInformation "a"@en .', "the building has no place 'Office-9999'"),
])
def test_a_change_that_is_not_whole_content_items_is_refused_by_name(turtle, message):
    with pytest.raises(ChangeError, match=message):
        check_items(turtle, PLACES)


def test_a_change_is_bounded_and_retires_ids_it_does_not_describe():
    with pytest.raises(ChangeError, match=f"over {MAX_TURTLE_BYTES}: split it"):
        check_items("#" * (MAX_TURTLE_BYTES + 1), PLACES)
    with pytest.raises(ChangeError, match="drones: both described and retired"):
        check_items(NEW_ITEM, PLACES, retire=("drones",))
    with pytest.raises(ChangeError, match="not a content item's id"):
        check_items(NEW_ITEM, PLACES, retire=("a b",))
    items, triples = check_items(NEW_ITEM, PLACES, retire=("vision",))
    assert items == {"drones"} and len(triples) == 6


# -- whose change a guide takes, and in which order ------------------------------------

def test_only_an_operator_of_the_roster_signs_a_change(team):
    log = _log(team)
    assert log.offer(_change(team, author="tank")) == []          # a receptionist
    forged = ContentChange("gates", "alice", 1, 1_000, NEW_ITEM, (), bytes(64))
    assert log.offer(forged) == []
    other = _change(team)
    other = ContentChange("other-team", "alice", 1, other.utime, other.turtle, (),
                          other.signature)
    assert log.offer(other) == []
    assert dict(log.refused) == {"not_operator": 1, "bad_signature": 1, "other_team": 1}
    assert log.offer(_change(team)) and log.version == {"alice": 1}


def test_without_a_roster_no_change_is_taken(team):
    log = ContentLog("cobot1", roster_verifier(None))
    assert log.offer(_change(team)) == [] and dict(log.refused) == {"no_roster": 1}


def test_a_revoked_operator_is_refused_at_once(team):
    folder, roster_path = team
    holder = RosterHolder(load_roster(roster_path))
    log = _log(team, holder=holder)
    assert log.offer(_change(team, seq=1))
    authority = load_identity(folder / "authority.key")
    members = {n: m for n, m in holder.roster.members().items() if n != "alice"}
    newer = Roster.make("gates", 2, authority.key, members)
    assert holder.offer(newer.to_json())
    assert log.offer(_change(team, seq=2)) == [] and log.refused["not_operator"] == 1


def test_an_authors_changes_are_taken_in_order_once(team):
    log = _log(team)
    c1, c2, c3 = (_change(team, seq=n, turtle=NEW_ITEM.replace("drone cage", f"cage {n}"))
                  for n in (1, 2, 3))
    assert log.offer(c3) == [] and log.offer(c2) == []           # held back: 1 is missing
    assert [c.seq for c in log.offer(c1)] == [1, 2, 3]
    assert log.offer(c2) == [] and log.version == {"alice": 3}   # once
    assert log.taken == 3


def test_a_different_change_under_a_taken_number_is_a_conflict(team):
    log = _log(team)
    log.offer(_change(team))
    assert log.offer(_change(team, retire=("vision",))) == []
    assert log.refused["conflict"] == 1


def test_a_change_whose_items_are_not_content_is_refused_when_checked(team):
    log = _log(team)
    bad = _change(team, turtle=NEW_ITEM.replace("Office-7003", "Office-9999"))
    assert log.offer(bad) == [] and log.refused["malformed"] == 1 and log.version == {}


def test_only_what_a_guide_lacks_is_sent_and_it_says_when_it_is_behind(team):
    log = _log(team)
    for n in (1, 2, 3):
        log.offer(_change(team, seq=n, turtle=NEW_ITEM.replace("cage", f"cage {n}")))
    assert [c.seq for c in log.beyond(ContentHave("cobot2", (("alice", 1),)))] == [2, 3]
    assert log.beyond(ContentHave("cobot2", (("alice", 3),))) == []
    assert log.beyond(ContentHave("op", (), ask=True)) == []      # an ask wants no change
    assert log.behind(ContentHave("cobot2", (("alice", 4),)))
    assert not log.behind(ContentHave("cobot2", (("alice", 3),)))
    assert next_seq("alice", [log.have(), ContentHave("cobot2", (("alice", 5),))]) == 6
    assert next_seq("bob", [log.have()]) == 1


def test_changes_kept_in_a_file_are_checked_again_when_read_back(team, tmp_path):
    path = tmp_path / "content.jsonl"
    log = _log(team, path)
    log.offer(_change(team, seq=1))
    log.offer(_change(team, seq=2, retire=("vision",), turtle=""))
    lines = path.read_text().splitlines()
    doc = json.loads(lines[1])
    doc["retire"] = ["lab"]                                       # tampered with
    path.write_text(lines[0] + "\n" + json.dumps(doc) + "\nnot json\n")
    again = _log(team, path)
    assert [c.seq for c in again.load()] == [1]
    assert again.refused["bad_signature"] == 1 and again.version == {"alice": 1}


def test_the_bus_form_round_trips_and_refuses_what_is_not_text(team):
    change = _change(team, retire=("vision",))
    assert collab_codec.decode_content(collab_codec.encode_content(change)) == change
    have = ContentHave("cobot1", (("alice", 3), ("bob", 1)))
    assert collab_codec.decode_content(collab_codec.encode_content(have)) == have
    bad = ContentChange("gates", "alice", 1, 1, "x", (), bytes(64))
    data = collab_codec.encode_content(bad).replace(b"x", b"\xff", 1)
    with pytest.raises(DecodeError, match="not UTF-8"):
        collab_codec.decode_content(data)
    short = collab_codec.encode_content(ContentChange("gates", "alice", 1, 1, "x", (), b"s"))
    with pytest.raises(DecodeError, match="bad author, team, seq, signature"):
        collab_codec.decode_content(short)


# -- a guide planning with the change ------------------------------------------------

def _guide(tmp_path, team, published):
    path = tmp_path / "building.ttl"
    path.write_text(BUILDING)
    kb = KnowledgeBase(robot="cobot1")
    kb.load(path)
    said = []
    link = GuideLink(MemoryBus().transport(), "cobot1")
    app = TourGuideApp("cobot1", kb, {"research"}, Floorplan(kb.locations()), "Elevator-7",
                       drive=lambda p: True, say=lambda text, lang: said.append(text),
                       ask=lambda pid, key, q: "", send=link.send, publish=link.publish,
                       floor_of=lambda p: 7, languages=("en", "es"))
    content = GuideContent(app, roster_verifier(RosterHolder(load_roster(team[1]))),
                           published.append)
    return app, content, said


def test_a_guide_tells_a_new_item_a_changed_text_and_never_a_retired_one(tmp_path, team):
    published = []
    app, content, said = _guide(tmp_path, team, published)
    app.register(Participant("ann", frozenset({"research"})))
    _, stops = app.plan()
    app.tell(stops[0])                                     # the lab, as it was
    assert said == ["The lab.", "Its robot arm."]
    changed = NEW_ITEM + """
:lab a gt:Content ; gt:hasMetadata gt:introduction , gt:research ;
    gt:onLocation :Office-7001 ; gt:tourInformation "The lab, rebuilt."@en .
"""
    content.handle(_change(team, turtle=changed, retire=("vision",)))
    assert app.content_changed and content.version() == {"alice": 1}
    assert published[-1] == ContentHave("cobot1", (("alice", 1),))   # it says it has it
    assert set(app.context.contents) == {"lab", "lab_arm", "drones"}
    # heard before the change: still heard, though its text changed
    assert {"lab", "lab_arm"} <= app.kb.participant("ann").knowledge
    app.register(Participant("bob", frozenset({"research"})))
    said.clear()
    _, stops = app.plan()
    for stop in stops:
        app.tell(stop)
    assert said == ["The lab, rebuilt.", "Its robot arm.", "The drone cage."] or \
        said == ["The drone cage.", "The lab, rebuilt.", "Its robot arm."]
    assert "The vision group." not in said
    assert app.offer({"research"}, "es") == 1000      # the new item has Spanish


def test_a_guide_plans_again_from_its_next_stop_when_the_content_changes(tmp_path, team):
    published = []
    app, content, said = _guide(tmp_path, team, published)
    app.register(Participant("ann", frozenset({"research"})))
    stops_told = []

    def drive(place):
        stops_told.append(place)
        if place == "Office-7001":      # on the way to the first stop, the vision group goes
            content.handle(_change(team, turtle=NEW_ITEM, retire=("vision",)))
        return True
    app.drive = drive
    app.run_topic()                   # the first stop, then a new plan
    assert stops_told == ["Office-7001"] and "The vision group." not in said
    app.run_topic()
    assert stops_told == ["Office-7001", "Office-7003"] and said[-1] == "The drone cage."


def test_a_guide_sends_what_another_lacks_and_asks_when_behind(tmp_path, team):
    published = []
    app, content, _ = _guide(tmp_path, team, published)
    content.handle(_change(team, seq=1))
    published.clear()
    content.handle(ContentHave("cobot2", ()))
    assert [type(m).__name__ for m in published] == ["ContentChange"]
    published.clear()
    content.handle(ContentHave("cobot2", (("alice", 2),)))         # ahead: ask for it
    assert published == [ContentHave("cobot1", (("alice", 1),))]
    published.clear()
    content.handle(ContentHave("alice", (), ask=True))
    assert published == [ContentHave("cobot1", (("alice", 1),))]


def test_apply_change_replaces_whole_items(tmp_path, team):
    kb = KnowledgeBase(robot="cobot1")
    kb.load_turtle(BUILDING)
    shorter = HEAD + """:lab a gt:Content ; gt:hasMetadata gt:introduction , gt:research ;
    gt:onLocation :Office-7002 ; gt:tourInformation "Moved."@en ."""
    described, retired = apply_change(kb, _change(team, turtle=shorter, retire=("nothing",)))
    assert described == {"lab"} and retired == frozenset()
    lab = {c.id: c for c in kb.contents()}["lab"]
    assert lab.location == "Office-7002" and lab.texts == (("en", "Moved."),)
    assert lab.details == ()                          # not said again: not kept


def test_a_retired_item_once_told_is_no_longer_content_but_still_heard(tmp_path, team):
    published = []
    app, content, said = _guide(tmp_path, team, published)
    app.register(Participant("ann", frozenset({"research"})))
    _, stops = app.plan()
    app.tell(next(s for s in stops if s.location == "Office-7001"))
    # lab_arm stays a gt:Content by inference (told on a tour; the lab's details); it is
    # retired when it has no place
    content.handle(_change(team, turtle="", retire=("lab_arm",)))
    assert "lab_arm" not in app.context.contents
    assert "lab_arm" in app.kb.participant("ann").knowledge
    assert (app.kb.iri("lab_arm"), RDF.type, GT.Content) in app.kb.engine.facts


def test_a_publisher_needs_an_operator_a_roster_and_a_guide_that_answers(team):
    from mrtm.tools.content import ContentPublisher
    folder, roster_path = team
    holder = RosterHolder(load_roster(roster_path))
    transport = MemoryBus().transport()
    with pytest.raises(ChangeError, match="no roster, so no operator"):
        ContentPublisher(transport, load_identity(folder / "alice.id"), None)
    with pytest.raises(ChangeError, match="as tank: its author is not an operator"):
        ContentPublisher(transport, load_identity(folder / "tank.id"), holder)
    publisher = ContentPublisher(transport, load_identity(folder / "alice.id"), holder,
                                 PLACES)
    with pytest.raises(ChangeError, match="the building has no place 'Office-9999'"):
        publisher.publish(NEW_ITEM.replace("Office-7003", "Office-9999"))
    with pytest.raises(ChangeError, match="no guide answered on the team bus within 0.3 s"):
        publisher.publish(NEW_ITEM, wait_s=0.3)


def test_the_forms_item_is_serialised_so_no_text_ends_its_literal():
    from mrtm.interface.commands import CommandError, parse_content
    hostile = 'x" ; gt:onLocation :Office-7002 . :evil a gt:Content ; gt:tourInformation "'
    turtle, retire = parse_content({"item": {
        "id": "drone_cage", "place": "Office-7004", "topic": "research",
        "texts": {"en": hostile, "es": "La jaula.", "fr": " "}}, "retire": "old_a, old_b"})
    items, triples = check_items(turtle, PLACES | {"Office-7004"}, retire)
    assert items == {"drone_cage"} and retire == ("old_a", "old_b")
    texts = {str(o) for _, p, o in triples if p == GT.tourInformation}
    assert texts == {hostile, "La jaula."}                   # the empty French text left out
    for body, message in (({}, "nothing to publish"),
                          ({"item": {"id": "a b", "place": "P", "topic": "t",
                                     "texts": {"en": "x"}}}, "id 'a b': letters"),
                          ({"item": {"id": "a", "place": "P", "topic": "t", "level": "x",
                                     "texts": {"en": "x"}}}, "level 'x' is not one of"),
                          ({"item": {"id": "a", "place": "P", "topic": "t", "texts": {}}},
                           "a text in at least one language"),
                          ({"item": {"id": "a", "place": "P", "topic": "t",
                                     "texts": {"de": "hallo"}}}, "a text in 'de'")):
        with pytest.raises(CommandError, match=message):
            parse_content(body)
