"""The floor of the team-bus leg on Zenoh: one bare Zenoh round trip between two Python
processes, as ``lcm_floor`` is LCM's.

``python -m mrtm.benchmarks.zenoh_floor echo PORT`` answers every ``floor/ping`` with a
``floor/pong`` of the same bytes; :func:`round_trips` times ``n`` pings against it over TCP
on loopback, receiving on the calling thread (a FIFO handler, no callback thread, no
decoding, no signing).
"""
from __future__ import annotations

import json
import subprocess
import sys
import time

from mrtm.benchmarks.lcm_floor import PAYLOAD
from mrtm.launch import free_port

__all__ = ["round_trips"]


def _session(listen: list[str], connect: list[str]):
    import zenoh
    c = zenoh.Config()
    c.insert_json5("mode", '"peer"')
    c.insert_json5("listen/endpoints", json.dumps(listen))
    c.insert_json5("connect/endpoints", json.dumps(connect))
    c.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(c)


def _echo(port: int) -> None:
    s = _session([f"tcp/127.0.0.1:{port}"], [])
    sub = s.declare_subscriber("floor/ping")
    print("ready", flush=True)
    while True:
        s.put("floor/pong", sub.recv().payload.to_bytes(), express=True)


def round_trips(n: int, warmup: int = 100) -> list[float]:
    """Round-trip times (s) of ``n`` pings to an echo process started here."""
    port = free_port()
    echo = subprocess.Popen([sys.executable, "-m", "mrtm.benchmarks.zenoh_floor", "echo",
                             str(port)], stdout=subprocess.PIPE, text=True)
    try:
        if echo.stdout.readline().strip() != "ready":
            raise RuntimeError("the Zenoh echo did not start")
        s = _session([], [f"tcp/127.0.0.1:{port}"])
        pong = s.declare_subscriber("floor/pong")
        end = time.monotonic() + 10
        while pong.try_recv() is None:        # until the link and the echo's interest are up
            if time.monotonic() > end:
                raise RuntimeError("the Zenoh echo did not answer within 10 s")
            s.put("floor/ping", PAYLOAD, express=True)
            time.sleep(0.05)
        while pong.try_recv() is not None:
            pass
        samples = []
        for i in range(warmup + n):
            t0 = time.perf_counter()
            s.put("floor/ping", PAYLOAD, express=True)
            pong.recv()
            if i >= warmup:
                samples.append(time.perf_counter() - t0)
        s.close()
        return samples
    finally:
        echo.kill()
        echo.wait()


if __name__ == "__main__" and sys.argv[1:2] == ["echo"]:
    _echo(int(sys.argv[2]))
