"""Tours in the visitor's language, every part a real process: two Spanish visitors at
Tank's desk are served in Spanish and booked with cobot2, the guide that speaks Spanish,
though cobot1 (English only) is free first; their tour is said in Spanish with the Spanish
voice, of the Spanish content only (an item with no Spanish text is never said); and an
exchange never hands either of them to cobot1, though it offers them more topics."""
import re
import time
from pathlib import Path

from mrtm.desk.conversation import LANGUAGE
from tests_support import until as _until

CONTENT = Path(__file__).with_name("spanish_tour.ttl")
VISITORS = [
    {"language": "español", "name": "Lucía", "wants": "visita guiada",
     "interests": "investigación y personas", "consent": "sí", "age": "30",
     "origin": "Sevilla"},
    {"language": "es", "name": "Mateo", "wants": "visita guiada", "join": "sí",
     "interests": "investigación, personas", "consent": "no"},
]
SAYS = re.compile(r"SAYS \[(\w+), voice ([\w-]+)\]: (.*)")


def _said(d):
    return [m.groups() for line in d.speech.output().splitlines()
            if (m := SAYS.search(line))]


def test_spanish_visitors_are_toured_in_spanish_by_the_guide_that_speaks_it(deployment):
    d = deployment
    services = ["tour_guide/TourGuide/registerVisitor", "mrtm/TourGuide/startTour"]
    # cobot1 is free first (robot id order) and knows more, but speaks only English
    d.cobot("cobot1", guide=True, content=CONTENT, topics="[research, people, architecture]",
            start_place="Elevator-7", time_scale=20.0, services=services, languages=["en"])
    d.cobot("cobot2", guide=True, content=CONTENT, topics="[research]",
            start_place="Elevator-7", time_scale=20.0, services=services,
            languages=["en", "es"])
    d.tank()
    d.watcher.wait_for({"cobot1", "cobot2", "tank"})
    lucia, mateo = d.receptionist(VISITORS, timeout=90)
    assert lucia["language"] == mateo["language"] == "es"
    assert lucia["result"] == "tour_booked" and lucia["robot"] == "cobot2", lucia
    assert mateo["result"] == "tour_joined" and mateo["task"] == lucia["task"], mateo
    assert "TANK: Hola, soy Tank, el recepcionista. ¿Cómo se llama?" in d.transcript
    visitors = {lucia["visitor"], mateo["visitor"]}

    # their guide speaks to them in Spanish, with the Spanish voice, Spanish content only
    def told():
        said = _said(d)
        return said if any(text == "El laboratorio de robótica." for *_, text in said) \
            else None
    _until(told, 60, "cobot2 telling the lab in Spanish")
    # Tank speaks for both guides and its desk: all of it Spanish but the desk's first
    # question, asked in every language before the visitor chose
    said = [s for s in _said(d) if s[2] != LANGUAGE]
    assert ("es", "es", "Hablemos de investigación.") in said, said
    assert all(lang == "es" and voice == "es" for lang, voice, _ in said), said
    texts = {text for *_, text in said}
    assert "The vision group." not in texts and "The robotics lab." not in texts

    # an exchange, asked of both guides: cobot1 would serve them more topics, but it
    # cannot speak Spanish, so neither goes there
    for robot in ("cobot1", "cobot2"):
        d.rosservice(robot, "tour_guide/exchange", "all: true")
    time.sleep(6)                        # several beats: a hand-over would have been made
    groups = {r: set(d.rosservice(r, "tour_guide/report", "participant: ''")["members"])
              for r in ("cobot1", "cobot2")}
    assert groups == {"cobot1": set(), "cobot2": visitors}, groups
