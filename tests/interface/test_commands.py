"""An operator's command from its JSON body: what is wrong is named."""
import pytest

from mrtm.core.errors import BadArguments
from mrtm.interface.commands import CommandError, parse_command


def test_commands():
    c = parse_command({"robot": "cobot1", "command": "admit",
                       "participant": {"id": "eve", "name": "Eve", "interests": "people, art"}})
    assert (c.robot, c.command, c.participant.id, c.participant.interests) == \
        ("cobot1", "admit", "eve", ("people", "art"))
    t = parse_command({"robot": "cobot1", "command": "set_topics", "topics": ["a", " b "]})
    assert t.topics == ("a", "b") and t.id != c.id


@pytest.mark.parametrize("body, message", [
    ([], "a JSON object"), ({"command": "admit"}, "'robot'"),
    ({"robot": "c", "command": "explode"}, "'command' must be one of"),
    ({"robot": "c", "command": "admit", "participant": ["eve"]}, "'participant' must be"),
    ({"robot": "c", "command": "admit", "participant": {"id": "a b"}}, "participant.id"),
    ({"robot": "c", "command": "admit", "participant": {"id": "e", "interests": 5}},
     "'participant.interests' must be"),
    ({"robot": "c", "command": "set_topics", "topics": [1]}, "'topics' must be"),
    ({"robot": "c", "command": "set_topics", "topics": " , "}, "at least one topic"),
])
def test_bad_commands_are_named(body, message):
    with pytest.raises(CommandError, match=message) as err:
        parse_command(body)
    assert isinstance(err.value, BadArguments)
