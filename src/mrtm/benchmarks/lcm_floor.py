"""The floor of a bridged call: one bare LCM round trip between two Python processes.

``python -m mrtm.benchmarks.lcm_floor echo URL`` answers every FLOOR_PING with a
FLOOR_PONG carrying the same bytes; :func:`round_trips` times ``n`` pings against it,
receiving inline on the calling thread (no receive thread, no decoding, no signing): the
least any Python process pays for an LCM request and its reply.
"""
from __future__ import annotations

import subprocess
import sys
import time

import lcm

__all__ = ["round_trips"]

PAYLOAD = b"x" * 160      # about the size of a signed Directory.people2office request


def _echo(url: str) -> None:
    bus = lcm.LCM(url)
    bus.subscribe("FLOOR_PING", lambda channel, data: bus.publish("FLOOR_PONG", data))
    print("ready", flush=True)
    while True:
        bus.handle()


def round_trips(url: str, n: int, warmup: int = 100) -> list[float]:
    """Round-trip times (s) of ``n`` pings to an echo process started here on ``url``."""
    echo = subprocess.Popen([sys.executable, "-m", "mrtm.benchmarks.lcm_floor", "echo", url],
                            stdout=subprocess.PIPE, text=True)
    try:
        if echo.stdout.readline().strip() != "ready":
            raise RuntimeError(f"the LCM echo on {url} did not start")
        bus = lcm.LCM(url)
        bus.subscribe("FLOOR_PONG", lambda channel, data: None)
        samples = []
        for i in range(warmup + n):
            t0 = time.perf_counter()
            bus.publish("FLOOR_PING", PAYLOAD)
            if bus.handle_timeout(1000) <= 0:
                raise RuntimeError("the LCM echo did not answer within 1 s")
            if i >= warmup:
                samples.append(time.perf_counter() - t0)
        return samples
    finally:
        echo.kill()
        echo.wait()


if __name__ == "__main__" and sys.argv[1:2] == ["echo"]:
    _echo(sys.argv[2])
