"""The bench's floor measurement: a bare LCM echo between two real processes."""
from mrtm.benchmarks import lcm_floor


def test_round_trips_against_a_real_echo_process(lcm_url):
    samples = lcm_floor.round_trips(lcm_url, 30, warmup=5)
    assert len(samples) == 30 and all(s > 0 for s in samples)
