"""A group is toured in its language: only the items with a text in it, said in it; a
guide takes no visitor in a language it does not speak, and a visitor who names none is
toured in the group's. In the exchange a participant moves only to a guide that speaks
their language and whose group is toured in it."""
import pytest

from mrtm.collab.matching import GuideView, choose_moves
from mrtm.core.errors import BadArguments
from mrtm.core.languages import group_language
from mrtm.kb import KnowledgeBase
from mrtm.planner import Floorplan
from mrtm.semantic.concepts import Content, Participant
from mrtm.teambus import MemoryBus
from mrtm.tour import TourGuideApp
from mrtm.wire.listeners import GuideLink

TTL = """
@prefix gt: <http://example.org/mrtm/guided_tour#> .
@prefix : <http://example.org/mrtm/data#> .
:Floor-7 a gt:Floor ; gt:floorNumber 7 .
:Elevator-7 a gt:Elevator ; gt:onFloor :Floor-7 ; gt:x 0.0 ; gt:y 0.0 .
:Office-7001 a gt:Office ; gt:onFloor :Floor-7 ; gt:x 8.0 ; gt:y 0.0 .
:Office-7002 a gt:Office ; gt:onFloor :Floor-7 ; gt:x 16.0 ; gt:y 0.0 .
:Lab a gt:Content ; gt:hasMetadata gt:introduction , gt:research ; gt:onLocation :Office-7001 ;
    gt:tourInformation "The lab." , "El laboratorio."@es , "Le laboratoire."@fr .
:Robots a gt:Content ; gt:hasMetadata gt:introduction , gt:research ; gt:onLocation :Office-7002 ;
    gt:tourInformation "The robots."@en .
"""


def _guide(tmp_path, languages=("en", "es")):
    path = tmp_path / "content.ttl"
    path.write_text(TTL)
    kb = KnowledgeBase(robot="cobot1")
    kb.load(path)
    said = []
    link = GuideLink(MemoryBus().transport(), "cobot1")
    app = TourGuideApp("cobot1", kb, {"research"}, Floorplan(kb.locations()), "Elevator-7",
                       drive=lambda p: True, say=lambda text, lang: said.append((lang, text)),
                       ask=lambda pid, key, q: "", send=link.send, publish=link.publish,
                       floor_of=lambda p: 7, languages=languages)
    return app, said


def test_the_knowledge_base_reads_one_text_a_language(tmp_path):
    app, _ = _guide(tmp_path)
    lab, robots = app.context.contents["Lab"], app.context.contents["Robots"]
    assert lab.texts == (("en", "The lab."), ("es", "El laboratorio."),
                         ("fr", "Le laboratoire."))       # untagged is English
    assert robots.languages == {"en"} and robots.text("es") is None
    assert lab.information == "The lab."


def test_a_spanish_group_hears_only_what_has_spanish_and_in_spanish(tmp_path):
    app, said = _guide(tmp_path)
    app.register(Participant("ana", frozenset({"research"}), profile={"language": "es"}))
    assert app.language() == "es"
    topic, stops = app.plan()
    assert topic == "research"
    assert [c for s in stops for c in s.contents] == ["Lab"]   # Robots has no Spanish text
    app.tell(stops[0])
    assert said == [("es", "El laboratorio.")]
    # what is not told in their language is not counted as theirs to hear
    assert app.coverage(app.kb.participant("ana")) == 1.0


def test_an_english_group_hears_both(tmp_path):
    app, said = _guide(tmp_path)
    app.register(Participant("bob", frozenset({"research"})))    # names none: the group's
    assert app.kb.participant("bob").profile["language"] == "en"
    _, stops = app.plan()
    assert sorted(c for s in stops for c in s.contents) == ["Lab", "Robots"]


def test_a_guide_takes_no_visitor_in_a_language_it_does_not_speak(tmp_path):
    app, _ = _guide(tmp_path, languages=("en", "es"))
    with pytest.raises(BadArguments, match="cobot1 speaks en, es, not 'fr'"):
        app.register(Participant("claire", frozenset({"research"}),
                                 profile={"language": "fr"}))
    assert app.members() == ()


def test_a_mixed_group_is_toured_in_the_language_most_chose():
    assert group_language(["es", "en", "es"], ("en", "es")) == "es"
    assert group_language(["es", "en"], ("en", "es")) == "en"     # a tie: the guide's first
    assert group_language([], ("fr", "en")) == "fr"


def _p(pid, language):
    return Participant(pid, frozenset({"research"}), profile={"language": language})


CONTENTS = {f"r{i}": Content(f"r{i}", "research", "introduction", f"o{i}") for i in range(4)}


def test_a_participant_moves_only_to_a_guide_touring_in_their_language():
    owner = GuideView("cobot1", frozenset(), (_p("ana", "es"), _p("bob", "en"), _p("cy", "en")),
                      languages=("en", "es"))
    french_only = GuideView("cobot2", frozenset({"research"}), (), languages=("fr",))
    assert choose_moves("own_knowledge", owner, [french_only], CONTENTS) == []
    english_group = GuideView("cobot3", frozenset({"research"}), (_p("dan", "en"),),
                              languages=("en", "es"))
    assert choose_moves("own_knowledge", owner, [english_group], CONTENTS) == [
        ("bob", "cobot3"), ("cy", "cobot3")]             # not ana: that group is English
    empty = GuideView("cobot4", frozenset({"research"}), (), languages=("es", "en"))
    # the first to go sets that group's language: one language a group
    assert choose_moves("own_knowledge", owner, [empty], CONTENTS) == [("ana", "cobot4")]


def test_generated_content_is_told_in_every_language_the_team_speaks():
    from mrtm.core.languages import SPOKEN
    from mrtm.evaluation.generator import SetConfig, generate_set
    test = generate_set(SetConfig(floors=2, offices_per_floor=4), seed=3)
    assert test.contents and all(c.languages == set(SPOKEN) for c in test.contents.values())
    kb = KnowledgeBase()
    kb.add(list(test.to_graph()))
    assert {c.id: c.texts for c in kb.contents()} == {
        c.id: c.texts for c in test.contents.values()}


def test_registration_keeps_the_language_without_consent_and_checks_it():
    from mrtm.tour.visitors import registration
    from mrtm.visitor_profile import profile_args
    args = profile_args("v-1", ["research"], False, name="Ana", language="es")
    assert args["language"] == "es" and args["name"] == ""
    visitor, _ = registration({"taskId": "t", **args})
    assert visitor.profile == {"consent": "false", "language": "es"} and visitor.language == "es"
    with pytest.raises(BadArguments, match="language is a language the team speaks"):
        registration({"taskId": "t", **profile_args("v-1", ["research"], True, language="de")})


def test_a_guide_refuses_a_participant_it_cannot_speak_to(tmp_path):
    """An owner that did not know the peer's languages yet may offer it one it cannot
    guide: the peer refuses the Give, and the participant stays with the owner."""
    from mrtm.collab.messages import Give, Refuse
    app, _ = _guide(tmp_path, languages=("fr",))
    sent = []
    app.guide._send = sent.append
    app.kb.add(app.kb.profile_triples(_p("ana", "es")))
    app.guide.handle(Give("cobot2", 7, "cobot1", app.guide.inc, "cobot2#7:1", "ana", 1, b""))
    assert [type(m) for m in sent] == [Refuse] and sent[0].reason == "language"
    app.kb.add(app.kb.profile_triples(_p("luc", "fr")))
    app.guide.handle(Give("cobot2", 7, "cobot1", app.guide.inc, "cobot2#7:2", "luc", 1, b""))
    assert type(sent[-1]).__name__ == "Accept"
