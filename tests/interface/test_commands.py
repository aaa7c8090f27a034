"""An operator's command from its JSON body: what is wrong is named."""
import pytest

from mrtm.core.errors import BadArguments
from mrtm.interface.commands import CommandError, NewVisitor, parse_command


def test_commands():
    c = parse_command({"robot": "cobot1", "command": "admit", "participant": {
        "name": "Eve", "age": "29", "interests": "people, art", "consent": True}})
    assert c == NewVisitor("cobot1", "Eve", "29", "", ("people", "art"), True, c.id)
    r = parse_command({"robot": "cobot1", "command": "remove", "participant": {"id": "v-1"}})
    assert (r.command, r.participant.id) == ("remove", "v-1")
    t = parse_command({"robot": "cobot1", "command": "set_topics", "topics": ["a", " b "]})
    assert t.topics == ("a", "b") and len({c.id, r.id, t.id}) == 3
    assert not parse_command({"robot": "c", "command": "admit"}).consent   # no answer: no


@pytest.mark.parametrize("body, message", [
    ([], "a JSON object"), ({"command": "admit"}, "'robot'"),
    ({"robot": "c", "command": "explode"}, "'command' must be one of"),
    ({"robot": "c", "command": "admit", "participant": ["eve"]}, "'participant' must be"),
    ({"robot": "c", "command": "remove", "participant": {"id": "a b"}}, "participant.id"),
    ({"robot": "c", "command": "admit", "participant": {"interests": 5}},
     "'participant.interests' must be"),
    ({"robot": "c", "command": "admit", "participant": {"consent": "yes"}}, "consent"),
    ({"robot": "c", "command": "set_topics", "topics": [1]}, "'topics' must be"),
    ({"robot": "c", "command": "set_topics", "topics": " , "}, "at least one topic"),
])
def test_bad_commands_are_named(body, message):
    with pytest.raises(CommandError, match=message) as err:
        parse_command(body)
    assert isinstance(err.value, BadArguments)
