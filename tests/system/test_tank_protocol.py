"""Tank's local bus as an outside program meets it (docs/protocol.md): a Java app built from
lcm-gen bindings alone, two apps that number their calls alike, unknown methods, expected
outcomes with their own codes, and a burst of bad input that leaves the logs small. The
clients here speak the wire with LCM's own structs, never through mrtm's code."""
import os
import queue
import subprocess
import threading
import time
from pathlib import Path

import lcm
import mrtm_lcm
import pytest

from mrtm.wire.codec import wire_fingerprint
from mrtm import catalogue

ROOT = Path(__file__).resolve().parents[2]
P = "TANK_"


class RawApp:
    """An app on Tank's local bus with nothing but LCM and the generated structs."""

    def __init__(self, url: str, caller: str):
        self.caller = caller
        self.lc = lcm.LCM(url)
        self.heard = queue.Queue()
        self.lc.subscribe(f"{P}(REP|ACK)\\.{caller}(\\..*)?",
                          lambda ch, data: self.heard.put((ch, data)))
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop.is_set():
            self.lc.handle_timeout(50)

    def people2office(self, rid: str, name: str, channel="Directory.people2office",
                      iface="Directory", method="people2office"):
        msg = mrtm_lcm.directory_people2office_req_t()
        h = msg.header
        h.id, h.caller, h.target, h.iface, h.method = rid, self.caller, "tank", iface, method
        h.fingerprint = wire_fingerprint(catalogue.method("Directory", "people2office"))
        h.deadline_utime = int((time.time() + 3) * 1e6)
        msg.personName = name
        self.publish(f"{P}REQ.tank.{channel}", msg.encode())

    def say(self, rid: str, message: str):
        msg = mrtm_lcm.speech_say_req_t()
        h = msg.header
        h.id, h.caller, h.target, h.iface, h.method = rid, self.caller, "tank", "Speech", "say"
        h.fingerprint = wire_fingerprint(catalogue.method("Speech", "say"))
        h.deadline_utime = int((time.time() + 3) * 1e6)
        msg.message = message
        self.publish(f"{P}REQ.tank.Speech.say", msg.encode())

    def publish(self, channel, data):
        self.lc.publish(channel, data)

    def next(self, timeout=5.0):
        """The next reply or refusal (acks of accepted requests skipped), decoded."""
        end = time.monotonic() + timeout
        while True:
            ch, data = self.heard.get(timeout=max(0.01, end - time.monotonic()))
            if ch.startswith(f"{P}ACK."):
                ack = mrtm_lcm.reply_header_t.decode(data)
                if ack.status == -1:
                    continue
                return ch, ack
            cls = {f"{P}REP.{self.caller}.Directory.people2office":
                   mrtm_lcm.directory_people2office_rep_t,
                   f"{P}REP.{self.caller}.Speech.say": mrtm_lcm.speech_say_rep_t}[ch]
            return ch, cls.decode(data)

    def close(self):
        self._stop.set()
        self._thread.join(2)


@pytest.fixture
def tank_up(deployment):
    d = deployment
    directory = d.directory()
    tank = d.tank()
    d.watcher.wait_for({"directory", "tank"})
    return d, tank, directory


def test_two_apps_counting_from_one_get_their_own_answers(tank_up):
    d, _, _ = tank_up
    a, b = RawApp(d.tank_bus, "appA"), RawApp(d.tank_bus, "appB")
    try:
        a.people2office("1", "Manuela Veloso")
        ch, rep = a.next()
        assert (ch, rep.header.id, rep.office) == (
            f"{P}REP.appA.Directory.people2office", "1", "Office-7002")
        b.people2office("1", "Reid Simmons")              # the same id, within a second
        ch, rep = b.next()
        assert (ch, rep.header.status, rep.office) == (
            f"{P}REP.appB.Directory.people2office", 0, "Office-3001")
        a.say("1", "hello")                                # A reuses its id for another call
        ch, rep = a.next()
        assert ch == f"{P}REP.appA.Speech.say" and rep.header.status == 0
        assert a.heard.empty() and b.heard.empty()         # nothing on the wrong channels
    finally:
        a.close()
        b.close()


def test_unknown_method_and_expected_outcomes_have_exact_codes(tank_up):
    d, _, _ = tank_up
    app = RawApp(d.tank_bus, "kiosk")
    try:
        app.people2office("7", "Ann", channel="Directory.whois", method="whois")
        ch, ack = app.next()
        assert ch == f"{P}ACK.kiosk" and (ack.id, ack.status) == ("7", 3)   # UnknownMethod
        assert "whois" in ack.error
        app.people2office("8", "Ann", channel="Lift.call", iface="Lift", method="call")
        ch, ack = app.next()
        assert (ack.id, ack.status) == ("8", 2)                            # UnknownInterface
        app.people2office("9", "Nobody")
        ch, rep = app.next()
        assert rep.header.status == 12                                     # NotFound
        assert rep.header.error == "No one called 'Nobody' is in the directory."
        app.say("10", "   ")
        ch, rep = app.next()
        assert rep.header.status == 7 and rep.header.error == "Speech.say: the message is empty"
    finally:
        app.close()


def _diagnostics(url, timeout=5.0):
    got = queue.Queue()
    lc = lcm.LCM(url)
    lc.subscribe(f"{P}DIAGNOSTICS", lambda ch, data: got.put(data))
    end = time.monotonic() + timeout
    while time.monotonic() < end and got.empty():
        lc.handle_timeout(100)
    msg = mrtm_lcm.diagnostics_t.decode(got.get_nowait())
    return dict(zip(msg.drop_reasons, msg.drop_counts))


def test_a_burst_of_bad_input_leaves_the_logs_small(tank_up):
    d, tank, directory = tank_up
    app = RawApp(d.tank_bus, "fuzzer")
    long_name = "x" * 20_000
    try:
        for i in range(1000):
            app.publish(f"{P}REQ.tank.Directory.people2office", os.urandom(40))
            app.publish(f"{P}REQ.tank.Foo.bar{i}", b"\x00" * 12)
            if i % 50 == 0:
                app.people2office(f"long-{i}", long_name)   # 20 kB unknown names
        # a client resends until answered (docs/protocol.md): the burst may have filled
        # the socket buffers, and copies of an answered request come from the reply cache
        answered = {}
        for i in range(0, 1000, 50):
            for _ in range(50):
                if f"long-{i}" in answered:
                    break
                app.people2office(f"long-{i}", long_name)
                try:
                    while True:
                        ch, rep = app.next(timeout=0.1)
                        answered[rep.header.id] = rep.header
                except queue.Empty:
                    pass
        assert len(answered) == 20
        assert all(h.status == 12 and len(h.error) < 200 for h in answered.values())
        time.sleep(1.5)         # a diagnostics period
        drops = _diagnostics(d.tank_bus)
        assert sum(n for r, n in drops.items() if r.startswith("local.")) >= 1900, drops
    finally:
        app.close()
    for proc in (tank, directory):
        text = proc.output()
        lines = text.splitlines()
        assert len(text) < 20_000, (proc.log_path, len(text), lines[-5:])
        assert max(len(line) for line in lines) < 500, proc.log_path
        assert "Traceback" not in text


@pytest.fixture(scope="module")
def java_app(tmp_path_factory):
    out = tmp_path_factory.mktemp("java-app")
    run = subprocess.run([ROOT / "examples/tank_app_java/build", out], capture_output=True,
                         text=True, timeout=180)
    assert run.returncode == 0, run.stdout + run.stderr
    return out / "classes", run.stdout.strip().splitlines()[-1]


def test_a_java_app_asks_books_cancels_and_handles_not_found(deployment, java_app):
    d = deployment
    classes, lcm_jar = java_app
    d.cobot("cobot1")
    d.directory()
    d.tank()
    d.watcher.wait_for({"cobot1", "directory", "tank"})
    run = subprocess.run(["java", "-cp", f"{classes}:{lcm_jar}", "TankApp", "--lcm-url",
                          d.tank_bus, "--caller", "kiosk1", "--person", "Manuela Veloso",
                          "--unknown", "Nobody"], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stdout + run.stderr
    lines = run.stdout.splitlines()
    assert lines[0] == "office: Office-7002"
    assert lines[1].startswith("taskId: cobot1:")
    assert lines[2] == "cancel status: 0"
    assert lines[3] == "not found (12): No one called 'Nobody' is in the directory."
    assert d.state("cobot1")["task_ids"] == []          # the cancelled booking is gone
