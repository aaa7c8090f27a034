"""The relay from a private namespace to the loopback of the network it was started from
(mrtm.launch.hostrelay), with a real nested namespace (launch_scripts/isolated run from the
test's own network): bytes arrive as sent, both ways, on several connections at once; a
taken port gives the next; in the starter's own namespace nothing is relayed."""
import os
import re
import socket
import subprocess
import sys
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HELPER = ROOT / "tests/helpers/relay_echo.py"


def _start(host_port: int, nested: bool = True, *limits) -> tuple[subprocess.Popen, str]:
    env = dict(os.environ)
    argv = [sys.executable, HELPER, str(host_port), *map(str, limits)]
    if nested:
        env.pop("MRTM_ISOLATED")
        argv = [ROOT / "launch_scripts/isolated", *argv]
    proc = subprocess.Popen(argv, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            text=True)
    return proc, proc.stdout.readline()


def _round_trip(port: int, payload: bytes) -> bytes:
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        sender = threading.Thread(target=lambda: (s.sendall(payload),
                                                  s.shutdown(socket.SHUT_WR)))
        sender.start()
        got = bytearray()
        while chunk := s.recv(65536):
            got += chunk
        sender.join()
        return bytes(got)


def test_the_relay_carries_bytes_both_ways_and_takes_the_next_free_port(isolated):
    taken = socket.create_server(("127.0.0.1", 0))      # the port a user asked for is taken
    proc, line = _start(taken.getsockname()[1])
    try:
        inside, url = re.fullmatch(r"echo (\d+) relayed (\S+)\n", line).groups()
        port = int(url.rsplit(":", 1)[1].strip("/"))
        assert port != taken.getsockname()[1]
        if port != int(inside):     # the echo server itself is not reachable out here
            try:
                socket.create_connection(("127.0.0.1", int(inside)), timeout=2).close()
                raise AssertionError("the namespace's loopback is the test's")
            except ConnectionRefusedError:
                pass
        payloads = [os.urandom(n) for n in (1, 70_000, 3_000_000)]
        got = [None] * len(payloads)
        threads = [threading.Thread(target=lambda i=i: got.__setitem__(
            i, _round_trip(port, payloads[i]))) for i in range(len(payloads))]
        for t in threads:
            t.start()
        for t in threads:
            t.join(60)
        assert got == payloads
    finally:
        proc.stdin.close()
        assert proc.wait(30) == 0
        taken.close()


def test_nothing_is_relayed_where_the_starter_shares_the_namespace(isolated):
    proc, line = _start(0, nested=False)
    proc.stdin.close()
    assert proc.wait(30) == 0 and line.endswith(" relayed -\n")


def test_the_relay_gives_up_a_silent_connection_and_bounds_how_many_it_carries(isolated):
    import time
    proc, line = _start(0, True, 1.0, 2)               # idle 1 s, two connections at once
    try:
        port = int(re.fullmatch(r"echo \d+ relayed (\S+)\n", line).group(1)
                   .rsplit(":", 1)[1].strip("/"))
        held = [socket.create_connection(("127.0.0.1", port), timeout=10) for _ in range(2)]
        time.sleep(0.3)
        third = socket.create_connection(("127.0.0.1", port), timeout=10)
        assert third.recv(10) == b""                    # closed at once: two are carried
        t0 = time.monotonic()
        for s in held:                                  # silent: given up after 1 s
            assert s.recv(10) == b""
        assert time.monotonic() - t0 < 5.0
        time.sleep(0.3)
        assert _round_trip(port, b"hello") == b"hello"  # and there is room again
    finally:
        proc.stdin.close()
        assert proc.wait(30) == 0
