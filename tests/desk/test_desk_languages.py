"""Tank's desk in the visitor's language: every sentence it says has a translation in each
language it speaks (checked against the code itself, with Babel's own extractor), the
compiled catalogues are the sources', and a visitor who chooses Spanish or French is met,
asked and answered in it."""
import string
from pathlib import Path

import pytest
from babel.messages.extract import extract_from_file
from babel.messages.pofile import read_po

from mrtm.desk import conversation
from mrtm.desk.languages import (DOMAIN, LANGUAGES, LOCALE_DIR, SOURCE, language_named,
                                 translation)
from mrtm.desk.conversation import LANGUAGE, QUESTIONS
from test_desk_conversation import serve, spoken

KEYWORDS = {"N_": None, "t": None, "ngettext": (1, 2)}


def _in_code():
    """Every message the desk's code can say, as Babel extracts it (msgid or a plural's
    (singular, plural))."""
    found = [m[1] for m in extract_from_file("python", conversation.__file__, KEYWORDS)]
    assert len(found) > 40          # the extractor found the desk's sentences at all
    return [m if isinstance(m, str) else tuple(m) for m in found]


def _fields(text: str) -> set:
    return {name for _, name, _, _ in string.Formatter().parse(text) if name}


def _catalogue(language):
    with open(LOCALE_DIR / language / "LC_MESSAGES" / f"{DOMAIN}.po", "rb") as f:
        return read_po(f)


@pytest.mark.parametrize("language", [code for code in LANGUAGES if code != SOURCE])
def test_every_sentence_of_the_desk_has_a_translation(language):
    po = _catalogue(language)
    problems = []
    for msgid in _in_code():
        key = msgid if isinstance(msgid, str) else msgid[0]
        message = po.get(key)
        if message is None:
            problems.append(f"missing: {key!r}")
            continue
        forms = message.string if isinstance(message.string, tuple) else (message.string,)
        if message.fuzzy or not all(forms):
            problems.append(f"untranslated or fuzzy: {key!r}")
        wanted = set().union(*(_fields(m) for m in ((msgid,) if isinstance(msgid, str)
                                                    else msgid)))
        if any(_fields(f) != wanted for f in forms):
            problems.append(f"other fields than {sorted(wanted)}: {key!r} -> {forms!r}")
    assert not problems, "\n".join(problems)
    assert len(QUESTIONS) < len(po)


def test_the_template_and_the_compiled_catalogues_are_the_sources():
    with open(LOCALE_DIR / f"{DOMAIN}.pot", "rb") as f:
        template = {m.id for m in read_po(f) if m.id}
    assert template == set(_in_code()), "run make catalogues"
    for language in LANGUAGES:
        if language == SOURCE:
            continue
        compiled = translation(language)        # the .mo make setup wrote
        for m in _catalogue(language):
            if m.id and isinstance(m.id, str):
                assert compiled.gettext(m.id) == m.string, "run make setup"


@pytest.mark.parametrize("answer, language", [("es", "es"), ("Español", "es"),
                                              ("espanol", "es"), ("French", "fr"),
                                              ("français", "fr"), ("english", "en"),
                                              ("klingon", None)])
def test_a_language_is_named_as_a_visitor_names_it(answer, language):
    assert language_named(answer) == language


def test_a_spanish_visitor_is_met_asked_and_answered_in_spanish():
    outcome, lines, notes, team = serve({
        "language": "español", "name": "Lucía", "wants": "visita guiada",
        "interests": "research", "consent": "sí", "age": "30", "origin": "Sevilla"})
    said = spoken(lines)
    assert said[0] == LANGUAGE
    assert said[1] == "Hola, soy Tank, el recepcionista. ¿Cómo se llama?"
    assert "¿De qué le gustaría oír hablar? (arquitectura, historia, personas, investigación)" \
        in said
    assert outcome["language"] == "es" and outcome["result"] == "tour_booked", (outcome, notes)
    assert outcome["consent"] is True
    assert said[-1] == "Su guía cobot1 le esperará en Elevator-1. ¡Disfrute de la visita!"
    assert not any("Enjoy" in s or "your" in s for s in said[1:])


def test_a_french_visitor_visits_someone_in_french():
    outcome, lines, _, _ = serve({"language": "fr", "name": "Élise", "wants": "rendez-vous",
                                  "person": "Manuela Veloso", "escort": "non"})
    said = spoken(lines)
    assert outcome["language"] == "fr" and outcome["result"] == "declined"
    assert "Manuela Veloso est au bureau Office-7002." in said
    assert said[-1] == "Très bien, Élise. Vous trouverez Office-7002 par vous-même. Bonne visite."


def test_no_language_named_is_english_and_an_empty_name_is_asked_again():
    outcome, lines, _, _ = serve({"language": "", "name": ["", "Ada"], "wants": "tour",
                                  "interests": "people", "consent": "no"})
    said = spoken(lines)
    assert outcome["language"] == "en" and outcome["result"] == "tour_booked"
    assert said.count(QUESTIONS["name"]) == 1
    assert "Sorry, I did not catch your name. What is your name?" in said
    assert outcome["name"] if outcome.get("consent") else "name" not in outcome


def test_a_group_is_toured_in_one_language_and_the_booking_asks_for_it():
    """The desk books a tour in the visitor's language (the locator then picks a guide that
    speaks it); a visitor of another language is not offered to join that group."""
    spanish, _, _, team = serve({"language": "es", "name": "Lucía", "wants": "tour",
                                 "interests": "research", "consent": "no"})
    assert spanish["result"] == "tour_booked"
    books = [args for iface, method, args in team.calls if method == "startTour"]
    assert books[-1]["language"] == "es"
    french, lines, _, _ = serve({"language": "fr", "name": "Élise", "wants": "visite",
                                 "interests": "research", "consent": "non"}, team)
    assert not any("rejoindre" in s for s in spoken(lines))       # not offered the join
    books = [args for iface, method, args in team.calls if method == "startTour"]
    assert len(books) == 2 and books[-1]["language"] == "fr"
    english, lines, _, _ = serve({"language": "", "name": "Ann", "wants": "tour",
                                  "join": "no", "interests": "research", "consent": "no"},
                                 team)
    assert len([1 for _, method, _ in team.calls if method == "startTour"]) == 3
    spanish2, lines, _, _ = serve({"language": "es", "name": "Pablo", "wants": "tour",
                                   "join": "sí", "interests": "people", "consent": "no"},
                                  team)
    assert spanish2["result"] == "tour_joined" and spanish2["task"] == spanish["task"]


@pytest.mark.parametrize("language, said, topics", [
    ("", "robots and old buildings", ["research", "architecture"]),
    ("en", "the people who work here; heritage", ["people", "history"]),
    ("es", "robótica y edificios antiguos", ["research", "architecture"]),
    ("fr", "les chercheurs et le patrimoine", ["people", "history"]),
    ("fr", "Recherche", ["research"]),
])
def test_interests_in_the_visitors_own_words(language, said, topics):
    """A visitor names what they would like to hear about as they would say it: the desk
    matches it against the topics' SKOS labels (ontologies/topics.ttl) in their language."""
    outcome, lines, _, _ = serve({"language": language, "name": "Kim", "wants": "tour",
                                  "interests": said, "consent": "no"})
    assert outcome["interests"] == topics, spoken(lines)


def test_topic_labels_name_each_topic_in_each_language():
    from mrtm.semantic.labels import TopicLabels
    labels = TopicLabels.load()
    for topic in ("architecture", "history", "people", "research"):
        for language in LANGUAGES:
            assert labels.name(topic, language), (topic, language)
    assert labels.name("research", "fr") == "recherche"
    assert labels.topic("investigacion", "es", ["research"]) == "research"   # accents folded
    assert labels.topic("robots", "en", ["people"]) is None     # only the guides' topics


def test_a_visitor_who_gives_no_name_is_registered_without_one_in_any_language():
    """The desk calls a visitor who gives no name "visitor" in their language; that word is
    never handed to the guide as their name."""
    for language in ("en", "es"):
        outcome, _, _, team = serve({"language": language, "name": "", "wants": "tour",
                                     "interests": "research", "consent": "yes" if
                                     language == "en" else "sí", "age": "", "origin": ""})
        assert outcome["result"] == "tour_booked", outcome
        (registered,) = [a for _, method, a in team.calls if method == "registerVisitor"]
        assert registered["name"] == "", (language, registered["name"])
