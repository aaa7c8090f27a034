"""The desk's conversation (mrtm.desk) with scripted visitors, against the real directory
(config/directory.yaml), a CoBot's real bookings and Tank's real speech, called in-process:
the Receptionist takes any object with ``call()``, here one that calls the behaviours
directly where the MRTM would route the call over the buses."""
import pytest

from mrtm.behaviours.cobot import CobotBehaviours
from mrtm.behaviours.directory import Directory
from mrtm.behaviours.speech import Speaker
from mrtm.core.clock import ManualClock
from mrtm.core.errors import NoProvider
from mrtm.desk.conversation import AGAIN, QUESTIONS, Receptionist
from mrtm.desk.receptionist import ScriptedVisitor
from mrtm.paths import config_path
from mrtm.robot.building import Building

TOPICS = ("architecture", "history", "people", "research")


class Team:
    """The behaviours the desk calls, by catalogue name; a behaviour nobody provides is a
    NoProvider, as the locator answers it."""

    def __init__(self, escort=True, guide=True):
        self.clock = ManualClock(1_000_000.0)
        self.cobot = CobotBehaviours("cobot1", Building.from_yaml(config_path("building.yaml")),
                                     self.clock, "Elevator-1")
        self.directory = Directory.load(config_path("directory.yaml"))
        self.speaker = Speaker("tank")
        self.calls = []
        self.table = {("Directory", "people2office"): self.directory.people2office,
                      ("Speech", "say"): self.speaker.say}
        if escort:
            self.table[("Escort", "escort")] = self.cobot.escort
            self.table[("Escort", "cancelTask")] = self.cobot.cancel_task
        if guide:
            self.table[("TourGuide", "startTour")] = self.cobot.start_tour

    def call(self, iface, method, args):
        self.calls.append((iface, method, args))
        if (iface, method) not in self.table:
            raise NoProvider(f"no robot available for {iface}.{method}")
        return self.table[(iface, method)](**args)


def serve(visitor, team=None):
    """``(outcome, transcript lines, notes, team)`` of one scripted visitor at the desk."""
    team = team or Team()
    script = ScriptedVisitor([visitor])
    script.begin(visitor)
    lines, notes = [], []
    desk = Receptionist(team, script.answer, lines.append, TOPICS, note=notes.append,
                        now=team.clock.now)
    return desk.serve(), lines, notes, team


def spoken(lines):
    return [line[len("TANK: "):] for line in lines if line.startswith("TANK: ")]


def test_a_full_name_finds_the_office_and_books_the_escort():
    outcome, lines, notes, team = serve({"name": "Alice", "wants": "visit",
                                         "person": "Manuela Veloso", "escort": True})
    assert outcome["result"] == "escorted" and outcome["office"] == "Office-7002"
    assert outcome["robot"] == "cobot1" and outcome["asked"] == ["Manuela Veloso"]
    assert "Manuela Veloso is in Office-7002." in spoken(lines)
    assert [t.kind for t in team.cobot.tasks()] == ["escort"] and not notes


@pytest.mark.parametrize("given, said", [("manuela", "Manuela"), ("VELOSO", "Veloso"),
                                         ("Manuela Velosso", "Manuela Velosso"),
                                         ("m. veloso", "M. Veloso")])
def test_a_first_name_surname_or_misspelling_is_enough(given, said):
    outcome, lines, _, _ = serve({"name": "Ed", "wants": "visit", "person": given,
                                  "escort": False})
    assert outcome["office"] == "Office-7002" and outcome["result"] == "declined"
    assert f"{said} is in Office-7002." in spoken(lines)


def test_a_miss_asks_again_whom_keeping_the_name_and_the_errand():
    outcome, lines, notes, _ = serve({"name": "Cleo", "wants": "visit",
                                      "person": ["Nemo", "simons"], "escort": False})
    assert outcome["result"] == "declined" and outcome["office"] == "Office-3001"
    assert outcome["name"] == "Cleo" and outcome["asked"] == ["Nemo", "simons"]
    said = spoken(lines)
    assert said.count(QUESTIONS["name"]) == 1 and said.count(QUESTIONS["wants"]) == 1
    assert said[said.index("I am sorry, I cannot find Nemo in the directory.") + 1] == \
        AGAIN["person"]
    assert "Very well, Cleo. Office-3001 is yours to find. Have a good visit." in said
    # the directory's own text is a detail for the log, not what Tank says
    assert not any("directory." in s and "No one called" in s for s in said)
    assert notes == ["Directory.people2office: NotFound (12): No one called 'Nemo' is in "
                     "the directory."]


def test_several_candidates_are_offered_and_one_is_chosen():
    outcome, lines, notes, _ = serve({"name": "Dana", "wants": "visit",
                                      "person": ["Manu", "Manuel Ruiz"], "escort": True})
    assert outcome["office"] == "Office-4010" and outcome["result"] == "escorted"
    assert "I know more than one person by that name. Did you mean Manuel Ruiz or Manuela " \
           "Veloso?" in spoken(lines)
    assert notes[0].startswith("Directory.people2office: Ambiguous (13): Did you mean")


def test_the_visitor_may_give_up_and_nothing_is_booked():
    outcome, lines, _, team = serve({"name": "Finn", "wants": "visit",
                                     "person": ["Nemo", "never mind"]})
    assert outcome["result"] == "gave_up" and outcome["asked"] == ["Nemo"]
    assert spoken(lines)[-1] == "Very well, Finn. I am here if you remember the name."
    assert team.cobot.tasks() == []
    assert [c[:2] for c in team.calls if c[0] != "Speech"] == [("Directory", "people2office")]


def test_three_misses_send_the_visitor_to_the_front_office():
    outcome, lines, notes, _ = serve({"name": "Gus", "wants": "visit",
                                      "person": ["Nemo", "Noone Else", "Zed Zulu"]})
    assert outcome["result"] == "unknown_person" and len(outcome["asked"]) == 3
    assert spoken(lines)[-1] == ("I am sorry, Gus, I cannot find whom you are visiting. The "
                                 "front office will help you.")
    assert len(notes) == 3


def test_an_unknown_topic_is_asked_again_keeping_the_known_ones():
    outcome, lines, _, team = serve({"name": "Hana", "wants": "tour",
                                     "interests": [["robots", "histroy"], ["architecture"]]})
    assert outcome["result"] == "tour_booked" and outcome["robot"] == "cobot1"
    assert outcome["interests"] == ["history", "architecture"]
    said = spoken(lines)
    assert ("I have noted history. I am afraid our guides know nothing about robots; they "
            "speak about architecture, history, people and research.") in said
    assert AGAIN["interests"].format(topics=", ".join(TOPICS)) in said
    assert said[-1] == "Your guide cobot1 will meet you at Elevator-1. Enjoy the tour!"
    assert [t.kind for t in team.cobot.tasks()] == ["tour"]


def test_a_visitor_may_give_up_on_topics_and_still_take_the_tour():
    outcome, _, _, _ = serve({"name": "Ivo", "wants": "tour", "interests": [["robots"], []]})
    assert outcome["result"] == "tour_booked" and outcome["interests"] == []


def test_an_errand_not_understood_is_asked_again():
    outcome, lines, _, _ = serve({"name": "Jo", "wants": ["dunno", "a tour please"],
                                  "interests": ["people"]})
    assert outcome["wants"] == "tour" and outcome["interests"] == ["people"]
    assert spoken(lines).count(AGAIN["wants"]) == 1


def test_failures_inside_the_system_are_told_as_sentences_and_logged_as_details():
    outcome, lines, notes, _ = serve({"name": "Kim", "wants": "visit", "person": "Reid"},
                                     Team(escort=False))
    assert outcome["result"] == "no_escort" and outcome["office"] == "Office-3001"
    assert spoken(lines)[-1] == ("Reid is in Office-3001. No robot is free to take you there "
                                 "just now; please take the elevator to floor 3.")
    assert notes == ["Escort.escort: NoProvider (4): no robot available for Escort.escort"]
    outcome, lines, notes, _ = serve({"name": "Lea", "wants": "tour"}, Team(guide=False))
    assert outcome["result"] == "no_guide"
    assert "NoProvider" not in " ".join(spoken(lines)) and "NoProvider (4)" in notes[0]


def test_a_script_answers_in_order_and_then_says_nothing():
    script = ScriptedVisitor([{"wants": "visit", "person": ["a", "b"], "escort": True,
                               "interests": ["history", "people"]}])
    script.begin(script.visitors[0])
    assert [script.answer("person", "?") for _ in range(3)] == ["a", "b", ""]
    assert script.answer("escort", "?") == "yes" and script.answer("escort", "?") == ""
    assert script.answer("interests", "?") == "history, people"
    script.begin({"wants": "tour", "interests": [["robots"], ["history"]]})
    assert [script.answer("interests", "?") for _ in range(3)] == ["robots", "history", ""]
