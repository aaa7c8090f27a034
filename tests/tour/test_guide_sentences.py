"""A guide's own sentences in every language the team speaks: each has a translation with
the same fields (checked against the code with Babel's extractor), the compiled catalogues
are the sources', and a Spanish group is asked and told in Spanish, its topic named so."""
import string

import pytest
from babel.messages.extract import extract_from_file
from babel.messages.pofile import read_po

from mrtm.core.languages import SOURCE, SPOKEN
from mrtm.semantic.concepts import Participant
from mrtm.tour import sentences
from mrtm.tour.sentences import DOMAIN, LOCALE_DIR, SENTENCES, sentence
from test_tour_languages import _guide


def _fields(text):
    return {name for _, name, _, _ in string.Formatter().parse(text) if name}


def _po(path):
    with open(path, "rb") as f:
        return read_po(f)


def test_the_code_says_what_the_template_holds():
    found = {m[1] for m in extract_from_file("python", sentences.__file__, {"N_": None})}
    assert found == set(SENTENCES.values())
    assert {m.id for m in _po(LOCALE_DIR / f"{DOMAIN}.pot") if m.id} == found, \
        "run make catalogues"


@pytest.mark.parametrize("language", [code for code in SPOKEN if code != SOURCE])
def test_every_sentence_of_the_guide_has_a_translation(language):
    po = _po(LOCALE_DIR / language / "LC_MESSAGES" / f"{DOMAIN}.po")
    for key, msgid in SENTENCES.items():
        message = po.get(msgid)
        assert message is not None and message.string and not message.fuzzy, (language, key)
        assert _fields(message.string) == _fields(msgid), (language, key)
        # the compiled catalogue is this source (make setup compiled it)
        assert sentence(key, language, **dict.fromkeys(_fields(msgid), "X")) == \
            message.string.replace("{name}", "X").replace("{topic}", "X").replace(
                "{item}", "X")


def test_a_spanish_group_is_asked_and_told_in_spanish(tmp_path):
    app, said = _guide(tmp_path)
    app.register(Participant("ana", frozenset({"research"}),
                             profile={"language": "es", "name": "Ana"}))
    app.converse()
    app.run_topic()
    assert said[0] == ("es", "Ana, ¿de dónde es usted?")
    assert ("es", "Hablemos de investigación.") in said
    assert ("es", "El laboratorio.") in said
    assert all(lang == "es" for lang, _ in said)
