"""An MRTM's /diagnostics statuses and their thresholds (no master needed)."""
import pytest

from mrtm.core.errors import ConfigError
from mrtm.ros.diagnostics import ERROR, OK, WARN, DropWindow, Thresholds, assess, to_message

BUS = {"messages_sent": 10, "bytes_sent": 900, "messages_received": 12,
       "bytes_received": 1000, "drop_reasons": [], "drop_counts": []}


def _levels(statuses):
    return {name.split(": ")[1]: level for level, name, _, _ in statuses}


def test_a_quiet_team_is_ok():
    statuses = assess("cobot1", BUS, 0, [("tank", 5.0, 6.0)], 0, Thresholds())
    assert _levels(statuses) == {"team bus": OK, "registry": OK, "calls": OK}
    msg = to_message("cobot1", statuses, stamp=None)
    assert [s.name for s in msg.status] == ["cobot1 mrtm: team bus", "cobot1 mrtm: registry",
                                            "cobot1 mrtm: calls"]
    values = {kv.key: kv.value for kv in msg.status[1].values}
    assert values == {"robots": "1", "lease_left.tank": "5.0"}
    assert all(s.hardware_id == "cobot1" for s in msg.status)


def test_drops_warn_then_error_by_the_thresholds_a_user_sets():
    bus = dict(BUS, drop_reasons=["bad_signature", "unsigned"], drop_counts=[2, 5])
    t = Thresholds.from_param({"drops_warn": 3, "drops_error": 7})
    assert _levels(assess("c", bus, 2, [], 0, t))["team bus"] == OK
    level, _, message, values = assess("c", bus, 3, [], 0, t)[0]
    assert level == WARN and values["dropped.unsigned"] == 5
    assert message == "3 dropped in the last 10 s (bad_signature 2, unsigned 5 in all)"
    assert assess("c", bus, 7, [], 0, t)[0][0] == ERROR
    assert assess("c", bus, 0, [], 0, t)[0][2] == "no drops in the last 10 s"


def test_the_registry_warns_of_running_out_leases_and_too_few_robots():
    t = Thresholds(min_robots=2)
    statuses = assess("c", BUS, 0, [("tank", 1.0, 6.0), ("cobot2", 5.0, 6.0)], 0, t)
    assert _levels(statuses)["registry"] == WARN and "running out: tank" in statuses[1][2]
    assert _levels(assess("c", BUS, 0, [("tank", 5.0, 6.0)], 0, t))["registry"] == WARN
    assert _levels(assess("c", BUS, 0, [], 60, t))["calls"] == WARN
    assert _levels(assess("c", BUS, 0, [], 600, t))["calls"] == ERROR


def test_drops_are_counted_within_the_window():
    now = [0.0]
    window = DropWindow(10.0, clock=lambda: now[0])
    assert window.add(0) == 0
    now[0] = 1.0
    assert window.add(4) == 4
    now[0] = 10.5
    assert window.add(4) == 4          # the 4 came 9.5 s ago
    now[0] = 12.0
    assert window.add(5) == 1


@pytest.mark.parametrize("param, error", [
    ({"drops_wran": 1}, "drops_wran: unknown threshold"),
    ({"drops_warn": "many"}, "drops_warn: a number"),
    ({"pending_warn": -1}, "must not be negative"),
    ({"drops_warn": 10, "drops_error": 5}, "ERROR threshold below its WARN"),
    ([1, 2], "a dict of thresholds")])
def test_bad_thresholds_name_the_key(param, error):
    with pytest.raises(ConfigError, match=error):
        Thresholds.from_param(param, "/cobot1/mrtm/diagnostics")
