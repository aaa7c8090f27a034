"""The desk's conversation (mrtm.desk) with scripted visitors, against the real directory
(config/directory.yaml), a CoBot's real bookings, its real tour guide and Tank's real
speech, called in-process: the Receptionist takes any object with ``call()``, here one that
calls the behaviours directly where the MRTM would route the call over the buses."""
import base64
from pathlib import Path

import pytest

from mrtm.behaviours.cobot import HOLDING, CobotBehaviours
from mrtm.behaviours.directory import Directory
from mrtm.behaviours.speech import Speaker
from mrtm.core.clock import ManualClock
from mrtm.core.errors import NoProvider
from mrtm.desk.conversation import AGAIN, QUESTIONS, Receptionist
from mrtm.kb import KnowledgeBase
from mrtm.planner import Floorplan
from mrtm.tour import TourGuideApp
from mrtm.tour.visitors import picture_key, registration
from mrtm.desk.receptionist import ScriptedVisitor
from mrtm.paths import config_path
from mrtm.robot.building import Building

TOPICS = ("architecture", "history", "people", "research")
CONTENT = Path(__file__).resolve().parents[1] / "tour" / "two_guides.ttl"


def _guide(robot):
    """cobot1's tour guide, as its node runs it, that never drives or speaks (and would
    speak every language the desk does)."""
    kb = KnowledgeBase(robot=robot)
    kb.load(CONTENT)
    places = Floorplan(kb.locations())
    return TourGuideApp(robot, kb, ("research", "people"), places, "Elevator-1",
                        drive=lambda place: True, say=lambda text, language: None,
                        ask=lambda pid, key, q: "", send=lambda msg: None,
                        publish=lambda status: None, floor_of=lambda place: 1,
                        languages=("en", "es", "fr"))


class Team:
    """The behaviours the desk calls, by catalogue name; a behaviour nobody provides is a
    NoProvider, as the locator answers it. TourGuide.registerVisitor is what a CoBot does
    with it: its behaviours check the tour, its tour guide takes the visitor."""

    def __init__(self, escort=True, guide=True, tour_guide=True):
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
        self.table[("Navigation", "cancelTask")] = self.cobot.cancel_task
        if guide:
            self.table[("TourGuide", "startTour")] = self.cobot.start_tour
            self.table[("TourGuide", "registerVisitor")] = self.register
            self.table[("TourGuide", "quote")] = self.quote
        self.tour_guide = tour_guide
        self._app = None

    @property
    def app(self) -> TourGuideApp:
        if self._app is None:
            self._app = _guide("cobot1")
        return self._app

    def register(self, **args):
        task = self.cobot.tour(args["taskId"])
        if not self.tour_guide:
            raise NoProvider("cobot1 runs no tour guide")
        guide_at = self.app.register(*registration(args))
        return {"meetPlace": self.cobot.meeting_place(task, guide_at),
                "heardBefore": self.app.heard_before.get(args["visitor"], 0)}

    def quote(self, startPlace, start, end, interests, language):
        if not self.tour_guide:
            raise NoProvider("no guide quoted for TourGuide.quote by its deadline")
        coverage = self.app.offer(set(interests.split(",")), language)
        return self.cobot.quote(startPlace, start, end, coverage)

    def call(self, iface, method, args):
        self.calls.append((iface, method, args))
        if (iface, method) not in self.table:
            raise NoProvider(f"no robot available for {iface}.{method}")
        return self.table[(iface, method)](**args)


def serve(visitor, team=None, folder=Path(".")):
    """``(outcome, transcript lines, notes, team)`` of one scripted visitor at the desk;
    the desk of ``team`` when it served visitors before (``team.desk``)."""
    team = team or Team()
    script = ScriptedVisitor([visitor], folder=folder)
    script.begin(visitor)
    lines, notes = [], []
    if getattr(team, "desk", None) is None:
        team.desk = Receptionist(team, script.answer, lines.append, TOPICS,
                                 note=notes.append, now=team.clock.now, photo=script.photo)
    desk = team.desk
    desk.ask, desk.photo, desk.log, desk.note = script.answer, script.photo, lines.append, \
        notes.append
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


@pytest.mark.parametrize("given", ["manuela", "VELOSO", "Manuela Velosso", "m. veloso"])
def test_a_first_name_surname_or_misspelling_is_enough_and_told_as_the_directory_writes_it(
        given):
    outcome, lines, _, _ = serve({"name": "Ed", "wants": "visit", "person": given,
                                  "escort": False})
    assert outcome["office"] == "Office-7002" and outcome["result"] == "declined"
    assert outcome["person"] == "Manuela Veloso" and outcome["asked"] == [given]
    assert "Manuela Veloso is in Office-7002." in spoken(lines)
    assert not any(given in line for line in spoken(lines))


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
                                     "interests": [["football", "histroy"], ["architecture"]]})
    assert outcome["result"] == "tour_booked" and outcome["robot"] == "cobot1"
    assert outcome["interests"] == ["history", "architecture"]
    said = spoken(lines)
    assert ("I have noted history. I am afraid our guides know nothing about football; they "
            "speak about architecture, history, people and research.") in said
    assert AGAIN["interests"].format(topics=", ".join(TOPICS)) in said
    assert said[-1] == "Your guide cobot1 will meet you at Elevator-1. Enjoy the tour!"
    assert [t.kind for t in team.cobot.tasks()] == ["tour"]


def test_a_visitor_may_give_up_on_topics_and_still_take_the_tour():
    outcome, _, _, _ = serve({"name": "Ivo", "wants": "tour", "interests": [["football"], []]})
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
    assert spoken(lines)[-1] == ("Reid Simmons is in Office-3001. No robot is free to take you there "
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


PNG = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwAD"
                       "hgGAWjR9awAAAABJRU5ErkJggg==")


def test_a_tour_hands_the_visitor_to_the_guide_that_holds_it(tmp_path):
    (tmp_path / "nia.png").write_bytes(PNG)
    outcome, lines, notes, team = serve(
        {"name": "Nia", "wants": "tour", "interests": ["research", "people"], "consent": True,
         "age": 31, "origin": "Kenya", "picture": "nia.png"}, folder=tmp_path)
    assert outcome["result"] == "tour_booked" and not notes
    pid = outcome["visitor"]
    assert pid.startswith("v-") and "Nia" not in pid
    # the guide holding the tour has her in its group, with what she gave
    assert team.app.members() == (pid,)
    nia = team.app.kb.participant(pid)
    assert nia.interests == {"research", "people"}
    key = picture_key(nia.profile.pop("picture"))
    assert nia.profile == {"name": "Nia", "age": "31", "origin": "Kenya", "language": "en"}
    assert team.app.records.pictures.get(key) == "data:image/png;base64," + \
        base64.b64encode(PNG).decode()
    said = spoken(lines)
    assert QUESTIONS["age"] in said and QUESTIONS["origin"] in said
    assert said[-1] == "Your guide cobot1 will meet you at Elevator-1. Enjoy the tour!"
    register, = [c[2] for c in team.calls if c[1] == "registerVisitor"]
    assert register["taskId"] == outcome["task"] and register["visitor"] == pid


def test_without_consent_the_guide_gets_only_the_interests():
    outcome, lines, _, team = serve({"name": "Oz", "wants": "tour", "interests": ["people"],
                                     "consent": False, "age": 50, "origin": "Fiji"})
    oz = team.app.kb.participant(outcome["visitor"])
    assert oz.profile == {"consent": "false", "language": "en"} and oz.interests == {"people"}
    register, = [c[2] for c in team.calls if c[1] == "registerVisitor"]
    assert register["name"] == register["picture"] == register["origin"] == ""
    assert QUESTIONS["age"] not in spoken(lines)             # nothing of theirs asked
    assert "name" not in outcome and outcome["consent"] is False   # nor on the outcome line


def test_the_rest_of_the_group_and_a_late_visitor_join_the_running_tour():
    outcome, lines, notes, team = serve({"name": "Pia", "wants": "tour",
                                         "interests": ["research"], "consent": True})
    # the guide met the group at the elevator (as the tour's runner marks it) and left
    team.cobot._enter(team.cobot.tour(outcome["task"]), HOLDING)
    team.app.location = "Office-7002"
    team.clock.advance(600)
    late, lines, _, _ = serve({"name": "Quin", "wants": "tour", "join": True,
                               "interests": ["people"], "consent": True}, team)
    assert late["result"] == "tour_joined" and late["task"] == outcome["task"]
    assert sorted(team.app.members()) == sorted([outcome["visitor"], late["visitor"]])
    assert "A tour with cobot1 started 10 minutes ago and is still on. Are you joining it? " \
           "[yes/no]" in spoken(lines)
    assert spoken(lines)[-1] == "Your group is with cobot1; please meet it at Office-7002. " \
        "Enjoy the tour!"
    assert [t.kind for t in team.cobot.tasks()] == ["tour"]        # one booking
    # one who is not with them gets a tour of their own (here: no guide is free)
    other, lines, notes, _ = serve({"name": "Rui", "wants": "tour", "join": False,
                                    "interests": ["people"]}, team)
    assert other["result"] == "no_guide" and "Overlap (10)" in notes[-1]


def test_a_tour_over_before_the_visitor_joins_gets_them_a_new_one():
    outcome, _, _, team = serve({"name": "Sam", "wants": "tour", "interests": ["research"]})
    team.cobot.cancel_task(outcome["task"])          # the guide's tour ended meanwhile
    late, lines, notes, _ = serve({"name": "Tia", "wants": "tour", "join": True,
                                   "interests": ["research"]}, team)
    assert late["result"] == "tour_booked" and late["task"] != outcome["task"]
    assert notes[0].startswith("TourGuide.registerVisitor: UnknownTask (11): the tour "
                               f"{outcome['task']} is over (it was cancelled)")
    assert late["visitor"] in team.app.members()


def test_a_guide_that_cannot_take_the_visitor_frees_the_booking():
    outcome, lines, notes, team = serve({"name": "Uma", "wants": "tour",
                                         "interests": ["research"]}, Team(tour_guide=False))
    assert outcome["result"] == "no_guide" and team.cobot.tasks() == []
    assert spoken(lines)[-1] == ("I am sorry, Uma, I cannot reach your guide just now. "
                                 "Please ask me again in a few minutes.")
    assert notes == ["TourGuide.quote: NoProvider (4): no guide quoted for TourGuide.quote by "
                     "its deadline",
                     "TourGuide.registerVisitor: NoProvider (4): cobot1 runs no tour guide"]


# -- a booking whose robot died before the visitor left the desk -----------------------

def _serve_with(visitor, current):
    team = Team()
    script = ScriptedVisitor([visitor])
    script.begin(visitor)
    lines = []
    desk = Receptionist(team, script.answer, lines.append, TOPICS, note=lambda line: None,
                        now=team.clock.now, current=current)
    return desk.serve(), spoken(lines)


def test_a_visitor_still_at_the_desk_hears_where_the_rebooked_escort_meets_them():
    outcome, said = _serve_with({"name": "Alice", "wants": "visit", "person": "Manuela Veloso",
                                 "escort": True},
                                lambda task: ("cobot2", "under_way", "cobot1 was lost"))
    assert outcome["result"] == "escorted" and outcome["robot"] == "cobot2"
    assert "A change of plan: cobot1 cannot come after all; cobot2 will." in said
    assert said[-1] == ("Please take the elevator; cobot2 will meet you at the elevator on "
                        "floor 7 and take you to Office-7002.")


def test_a_visitor_is_told_plainly_when_no_robot_is_free_any_more():
    outcome, said = _serve_with({"name": "Bob", "wants": "tour", "interests": ["history"],
                                 "consent": True},
                                lambda task: ("cobot1", "waiting", "no robot is free"))
    assert outcome["result"] == "no_guide"
    assert said[-2:] == ["I am sorry: cobot1 cannot come after all.",
                         "I am sorry, Bob, no tour guide is free right now. Please ask me "
                         "again in a few minutes."]


# -- bids ---------------------------------------------------------------------------------

class Bidders(Team):
    """Tank's MRTM as the desk sees it with two free guides: a quote names the winner
    (cobot2), a tour goes to the guide it names (any: cobot1, the first free)."""

    def __init__(self, winner="cobot2", winner_taken=False):
        super().__init__()
        self.winner, self.winner_taken = winner, winner_taken
        self.table[("TourGuide", "quote")] = lambda **a: {
            "guide": self.winner, "coverage": 800, "arrival": a["start"] + 60}
        self.table[("TourGuide", "startTour")] = self.start_tour

    def start_tour(self, guide, **args):
        if guide and self.winner_taken:
            raise NoProvider(f"{guide} is not available for TourGuide.startTour")
        robot = guide or "cobot1"
        return {"taskId": f"{robot}:b-1", "meetPlace": args["startPlace"]}

    def register(self, **args):
        return {"meetPlace": "Elevator-1"}


def test_a_new_tour_goes_to_the_guide_whose_quote_won_asked_with_the_visitors_interests():
    team = Bidders()
    outcome, lines, notes, _ = serve({"name": "Ona", "wants": "tour", "language": "es",
                                      "interests": ["investigación"], "consent": False}, team)
    assert outcome["result"] == "tour_booked" and outcome["robot"] == "cobot2", (outcome, notes)
    assert outcome["booked_by"] == "bids" and not notes
    asked = [(m, a) for i, m, a in team.calls if i == "TourGuide"]
    assert [m for m, _ in asked] == ["quote", "startTour", "registerVisitor"]
    assert asked[0][1]["interests"] == "research" and asked[0][1]["language"] == "es"
    assert set(asked[0][1]) == {"startPlace", "start", "end", "interests", "language"}
    assert asked[1][1]["guide"] == "cobot2"
    # what the visitor is interested in is asked before any guide is booked
    said = spoken(lines)
    assert said.index(QUESTIONS_ES_INTERESTS) < said.index("Su guía cobot2 le esperará en "
                                                           "Elevator-1. ¡Disfrute de la visita!")


QUESTIONS_ES_INTERESTS = ("¿De qué le gustaría oír hablar? (arquitectura, historia, personas, "
                          "investigación)")


def test_a_winner_taken_meanwhile_leaves_the_first_free_guide():
    team = Bidders(winner_taken=True)
    outcome, _, notes, _ = serve({"name": "Ian", "wants": "tour", "interests": ["research"],
                                  "consent": False}, team)
    assert outcome["robot"] == "cobot1" and outcome["booked_by"] == "first_free"
    assert notes == ["TourGuide.startTour: NoProvider (4): cobot2 is not available for "
                     "TourGuide.startTour"]


def test_first_free_booking_asks_no_quote():
    team = Bidders()
    team.desk = Receptionist(team, lambda k, q: "", lambda line: None, TOPICS,
                             now=team.clock.now, booking="first_free")
    outcome, _, _, _ = serve({"name": "Al", "wants": "tour", "interests": ["research"],
                              "consent": False}, team)
    assert outcome["robot"] == "cobot1" and outcome["booked_by"] == "first_free"
    assert ("TourGuide", "quote") not in {(i, m) for i, m, _ in team.calls}
    with pytest.raises(ValueError, match="booking 'cheapest': one of bids, first_free"):
        Receptionist(team, lambda k, q: "", print, TOPICS, booking="cheapest")


# -- returning visitors -------------------------------------------------------------------

def _coded_team():
    from mrtm.security.returncodes import ReturnCodes
    team = Team()
    team.desk = Receptionist(team, lambda k, q: "", lambda line: None, TOPICS,
                             now=team.clock.now, codes=ReturnCodes(b"k" * 32))
    return team


def _code_said(lines):
    import re
    said = [m.group(1) for line in spoken(lines)
            if (m := re.search(r"Your return code is (\w{6}-\w)\.", line))]
    assert len(said) == 1, spoken(lines)
    return said[0]


def test_a_visitor_who_chooses_to_be_remembered_gets_a_code_and_comes_back_by_it():
    from mrtm.collab.status import TourRecord
    team = _coded_team()
    first, lines, _, _ = serve({"name": "Rui", "wants": "tour", "return_code": "",
                                "interests": ["research"], "consent": False,
                                "remember": True}, team)
    assert first["result"] == "tour_booked" and first["return_code"] is True
    assert first["visitor"].startswith("r-") and not first["returning"]
    code = _code_said(lines)
    assert code.replace("-", "") not in first["visitor"]
    # another guide told Rui an item (the team bus's record of it), and the tour ended
    team.app.on_record(TourRecord("cobot2", 1, 0, "Office-7001", "research", "lab_intro",
                                  (first["visitor"],)))
    data = team.app.visitor_data
    data.tick()                                   # Rui is in the group
    team.cobot.cancel_task(first["task"])
    team.app.guide.dismiss(first["visitor"])
    data.retention_s = 0.0                        # the retention time went by: forgotten
    assert data.tick() == [first["visitor"]]
    assert team.app.kb.knowledge(first["visitor"]) == frozenset()
    back, lines, _, _ = serve({"name": "Rui", "wants": "tour", "return_code": code.lower(),
                               "join": "no", "interests": ["research"], "consent": False},
                              team)
    assert back["returning"] is True and back["visitor"] == first["visitor"]
    assert back["heard_before"] == 1 and QUESTIONS["remember"] not in spoken(lines)
    assert "Welcome back! Your guide knows the 1 item you heard before, and tells you new " \
           "ones." in spoken(lines)
    assert "lab_intro" in team.app.kb.knowledge(back["visitor"])


def test_a_wrong_code_is_told_as_wrong_and_an_unknown_one_plainly():
    from mrtm.security.returncodes import new_code
    team = _coded_team()
    code = new_code()
    wrong = code[:-1] + ("2" if code[-1] != "2" else "3")
    out, lines, _, _ = serve({"name": "Ada", "wants": "tour", "return_code": [wrong, code],
                              "interests": ["research"], "consent": False}, team)
    assert AGAIN["return_code"] in spoken(lines)
    assert out["returning"] is True and out["heard_before"] == 0
    assert ("I have no record of an earlier visit with that code: it was forgotten, or that "
            "visit was too long ago. Your tour starts afresh.") in spoken(lines)


def test_without_the_team_key_no_code_is_asked_or_given():
    outcome, lines, _, _ = serve({"name": "Bo", "wants": "tour", "interests": ["research"],
                                  "consent": False, "remember": True})
    assert not outcome["returning"] and not outcome["return_code"]
    assert outcome["visitor"].startswith("v-")
    assert QUESTIONS["return_code"] not in spoken(lines)
