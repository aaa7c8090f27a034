"""Bridge config: validated at start-up, every error names the file and the key."""
import pytest

from mrtm.bridge.config import ConfigError, load_config, parse_config
from mrtm.paths import config_path

BASE = {"robot": "cobot1", "kind": "companion", "team_bus": "udpm://239.255.76.67:7667?ttl=1"}


@pytest.mark.parametrize("name", ["cobot1", "cobot2", "tank", "directory_agent"])
def test_shipped_configs_load(name):
    cfg = load_config(config_path(f"{name}.yaml"))
    assert cfg.robot == name.split("_")[0] and cfg.lease_s >= 2 * cfg.announce_period_s


@pytest.mark.parametrize("change, key, problem", [
    ({"robot": ""}, "robot", "required"),
    ({"robot": "cobot 1"}, "robot", "letters, digits"),
    ({"kind": "drone"}, "kind", "one of companion"),
    ({"team_bus": "tcp://x"}, "team_bus", "is not a team-bus URL"),
    ({"team_bus": "udpm://10.0.0.1:7667?ttl=1"}, "team_bus", "not a multicast group"),
    ({"team_bus": "zenoh:?listen=tcp/0.0.0.0"}, "team_bus", "listen endpoint 'tcp/0.0.0.0'"),
    ({"team_bus": "zenoh:?conect=tcp/10.1.0.2:7447"}, "team_bus", "unknown option 'conect'"),
    ({"team_bus": "zenoh:?connect=tcp/10.1.0.2:99999"}, "team_bus", "is not PROTO/HOST:PORT"),
    ({"team_bus": "zenoh:?scout=yes"}, "team_bus", "scout is 'multicast' or 'off'"),
    ({"local_bus": "zenoh:?listen=tcp/127.0.0.1:7447"}, "local_bus", "a robot's own bus is LCM"),
    ({"lease_s": -1}, "lease_s", "positive number"),
    ({"lease_s": 2.0, "announce_period_s": 1.5}, "announce_period_s", "at most half"),
    ({"deadlines": {"Escort.fly": 2}}, "deadlines.Escort.fly", "no method 'fly'"),
    ({"deadlines": {"Speech.say": 0}}, "deadlines.Speech.say", "positive number"),
    ({"providers": {"Teleport": {"ros": "x"}}}, "providers.Teleport", "not a catalogue interface"),
    ({"providers": {"Escort": {"ros": "a", "lcm": "b"}}}, "providers.Escort", "exactly one of"),
    ({"providers": {"Speech": {"lcm": "speech"}}}, "providers.Speech.lcm", "needs 'local_bus'"),
    ({"providers": {"Directory": {"builtin": "phonebook"}}}, "providers.Directory.builtin",
     "one of directory"),
    ({"colour": "red"}, "colour", "unknown key"),
    ({"local_prefix": "MRTM_"}, "local_prefix", "other than the team bus"),
])
def test_errors_name_the_file_and_the_key(change, key, problem):
    with pytest.raises(ConfigError) as err:
        parse_config({**BASE, **change}, "cobot1.yaml")
    assert str(err.value).startswith(f"cobot1.yaml: key '{key}': ")
    assert problem in str(err.value)


def test_unreadable_and_invalid_yaml(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: [unclosed\n")
    with pytest.raises(ConfigError, match=f"{bad}: not valid YAML"):
        load_config(bad)
