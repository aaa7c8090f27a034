"""The demo day's file (mrtm.demo.day): the shipped day, and what a wrong entry is told."""
import pytest
import yaml

from mrtm.core.errors import ConfigError
from mrtm.demo.day import ContentEvent, load_day
from mrtm.paths import ROOT


def test_the_shipped_day_has_a_returning_visitor_and_a_content_change():
    day = load_day(ROOT / "config" / "visitors.yaml")
    assert day.visitors == 11                     # Anna twice; a departure is no visitor
    leaves = [a for a in day.arrivals if a.leaves]
    back = [m for a in day.arrivals for m in a.tour if m.get("returns")]
    assert [a.leaves for a in leaves] == ["anna"] and back[0]["returns"] == "anna"
    change, = day.changes
    assert isinstance(change, ContentEvent) and change.item["id"] == "robot_arm_lab"
    assert change.retire == ("C00017",)


GUIDES = {"cobot1": {"topics": ["research"]}}


@pytest.mark.parametrize("day, content, message", [
    ([{"at": 1, "tour": [{"id": "b", "returns": "a"}]}], None,
     "b: returns: 'a' is no visitor toured before"),
    ([{"at": 1, "leaves": "a"}], None, "leaves 'a': no visitor toured before"),
    ([{"at": 1, "leaves": "a", "tour": [{"id": "a"}]}], None,
     "exactly one of 'visitor', 'tour' or 'leaves'"),
    ([{"at": 1, "tour": [{"id": "a"}]}], [{"at": 2}], "content\\[0\\]: needs 'at'"),
])
def test_a_wrong_entry_is_named(tmp_path, day, content, message):
    path = tmp_path / "day.yaml"
    path.write_text(yaml.safe_dump({"guides": GUIDES, "day": day,
                                    **({"content": content} if content else {})}))
    with pytest.raises(ConfigError, match=message):
        load_day(path)
