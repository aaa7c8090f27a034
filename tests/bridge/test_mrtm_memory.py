"""The MRTM over the in-memory bus: location transparency, errors as replies, at most once."""
import threading
import time

import pytest

from mrtm import catalogue
from mrtm.bridge.config import parse_config
from mrtm.bridge.mrtm import Mrtm
from mrtm.core.deadlines import HOP_MARGIN_S
from mrtm.teambus import MemoryBus
from mrtm.wire import codec
from mrtm.core.errors import (BadArguments, Busy, NoProvider, ProviderFailed, Timeout,
                              UnknownInterface, UnknownMethod)

BUS = "udpm://239.255.1.1:7000?ttl=0"


LEASE_S, ANNOUNCE_PERIOD_S = 1.0, 0.2


def _config(robot, kind="companion", providers=(), **extra):
    data = dict(robot=robot, kind=kind, team_bus=BUS, lease_s=LEASE_S,
                announce_period_s=ANNOUNCE_PERIOD_S,
                ack_timeout_s=0.3, providers={p: {"builtin": "directory"} for p in providers})
    data.update(extra)
    return data


class Booker:
    """A provider that books one task at a time, like a CoBot's scheduler."""

    def __init__(self, robot):
        self.robot, self.booked, self.calls = robot, None, 0
        self.mrtm = None

    def __call__(self, m, args, deadline):
        self.calls += 1
        if m.name == "cancelTask":
            self.booked = None
            self.mrtm.set_state(available=True)
            return {"status": 0}
        if self.booked:
            raise Busy(f"{self.robot} is booked with {self.booked}")
        self.booked = f"{self.robot}:t-{self.calls}"
        self.mrtm.set_state(available=False)
        return {"taskId": self.booked}


@pytest.fixture
def team():
    bus = MemoryBus()
    made = []

    def make(robot, providers=None, **extra):
        providers = providers or {}
        cfg = parse_config(_config(robot, providers=list(providers), **extra), f"{robot}.yaml")
        mrtm = Mrtm(cfg, bus.transport(), providers).start()
        for p in providers.values():
            if isinstance(p, Booker):
                p.mrtm = mrtm
        made.append(mrtm)
        return mrtm

    yield make
    for m in made:
        m.stop()
        m.transport.close()


def _office(m, args, deadline):
    if args["personName"] == "boom":
        raise RuntimeError("table corrupted")
    return {"office": "Office-7412"}


def test_remote_call_looks_local(team):
    tank = team("tank", kind="receptionist")
    team("agent", {"Directory": _office}, kind="agent")
    assert tank.wait_for("Directory", 5)
    assert tank.call("Directory", "people2office", {"personName": "Anna"}) == \
        {"office": "Office-7412", "person": ""}


def test_errors_are_replies(team):
    tank = team("tank", kind="receptionist")
    team("agent", {"Directory": _office}, kind="agent")
    assert tank.wait_for("Directory", 5)
    with pytest.raises(ProviderFailed, match="RuntimeError: table corrupted"):
        tank.call("Directory", "people2office", {"personName": "boom"})
    with pytest.raises(UnknownInterface, match="'Teleport'"):
        tank.call("Teleport", "go", {})
    with pytest.raises(UnknownMethod, match="no method 'fly'"):
        tank.call("Directory", "fly", {})
    with pytest.raises(BadArguments, match="'personName' must be a string"):
        tank.call("Directory", "people2office", {"personName": 7})
    with pytest.raises(BadArguments, match="'personName' is missing"):
        tank.call("Directory", "people2office", {})
    with pytest.raises(NoProvider, match="no robot available for Speech.say"):
        tank.call("Speech", "say", {"message": "hello", "language": ""})


def test_provider_timeout_is_an_error_within_the_deadline(team):
    deadline_s, holds_s = 0.5, 30.0
    tank = team("tank", kind="receptionist")
    release = threading.Event()
    team("agent", {"Directory": lambda m, a, d: release.wait(holds_s) and {"office": "x"}},
         kind="agent")
    assert tank.wait_for("Directory", 5)
    t0 = time.monotonic()
    with pytest.raises(Timeout):
        tank.call("Directory", "people2office", {"personName": "Anna"},
                  deadline=time.time() + deadline_s)
    took = time.monotonic() - t0
    release.set()
    # it waited until its deadline less the margin its Timeout needs to travel back,
    # ended before the deadline, and long before the provider would have answered
    assert deadline_s - HOP_MARGIN_S <= took < deadline_s


def test_bookings_spread_over_two_cobots_then_no_robot_available(team):
    tank = team("tank", kind="receptionist")
    b1, b2 = Booker("cobot1"), Booker("cobot2")
    team("cobot1", {"Escort": b1})
    team("cobot2", {"Escort": b2})
    assert tank.wait_for("Escort", 5, "cobot1") and tank.wait_for("Escort", 5, "cobot2")
    args = {"room": "Office-7412", "start": 100.0, "end": 200.0}
    first = tank.call("Escort", "escort", args)["taskId"]
    assert first.startswith("cobot1:")
    second = tank.call("Escort", "escort", args)["taskId"]
    assert second.startswith("cobot2:")
    with pytest.raises(NoProvider, match="no robot available for Escort.escort"):
        tank.call("Escort", "escort", args)


def test_busy_refusal_moves_to_the_next_robot_even_with_a_stale_registry(team):
    tank = team("tank", kind="receptionist")
    b1, b2 = Booker("cobot1"), Booker("cobot2")
    b1.booked = "cobot1:earlier"         # booked, but still announcing available
    team("cobot1", {"Escort": b1})
    team("cobot2", {"Escort": b2})
    assert tank.wait_for("Escort", 5, "cobot1") and tank.wait_for("Escort", 5, "cobot2")
    got = tank.call("Escort", "escort", {"room": "Office-7412", "start": 1.0, "end": 2.0})
    assert got["taskId"].startswith("cobot2:")


def test_a_silent_robot_leaves_the_registry_and_calls_go_to_the_other(team):
    tank = team("tank", kind="receptionist")
    a = team("agent1", {"Directory": lambda m, a, d: {"office": "from-1"}}, kind="agent")
    team("agent2", {"Directory": lambda m, a, d: {"office": "from-2"}}, kind="agent")
    assert tank.wait_for("Directory", 5, "agent1") and tank.wait_for("Directory", 5, "agent2")
    assert tank.call("Directory", "people2office", {"personName": "x"}) == {"office": "from-1", "person": ""}
    a._stop.set()                 # silent from now on: no leaving announce
    a.transport.close()
    t0 = time.monotonic()
    while any(r["robot"] == "agent1" for r in tank.team()):
        # the lease (1 s) and the expiry sweep (every 0.2 s), with room for a loaded machine
        assert time.monotonic() - t0 < 5 * LEASE_S, "agent1 still registered past its lease"
        time.sleep(0.05)
    assert tank.call("Directory", "people2office", {"personName": "x"}) == {"office": "from-2", "person": ""}


def test_an_unanswering_robot_is_skipped_when_it_did_not_execute(team):
    tank = team("tank", kind="receptionist")
    a = team("agent1", {"Directory": lambda m, a, d: {"office": "from-1"}}, kind="agent")
    team("agent2", {"Directory": lambda m, a, d: {"office": "from-2"}}, kind="agent")
    assert tank.wait_for("Directory", 5, "agent1") and tank.wait_for("Directory", 5, "agent2")
    a.transport._subs.clear()    # deaf, but its last announce is still live
    assert tank.call("Directory", "people2office", {"personName": "x"}) == {"office": "from-2", "person": ""}


def test_a_repeated_request_id_is_executed_once(team):
    from mrtm.core.calls import Request
    tank = team("tank", kind="receptionist")
    booker = Booker("cobot1")
    team("cobot1", {"Escort": booker})
    assert tank.wait_for("Escort", 5)
    req = Request("tank-dup-1", "tank", "cobot1", "Escort", "escort",
                  {"room": "Office-7412", "start": 1.0, "end": 2.0}, time.time() + 5)
    first = tank.rpc.call(req, 0.5)
    again = tank.rpc.call(req, 0.5)
    assert first.result["taskId"] == again.result["taskId"]
    assert booker.calls == 1


def test_a_booking_is_never_sent_to_a_second_robot_after_silence(team):
    tank = team("tank", kind="receptionist")
    b1, b2 = Booker("cobot1"), Booker("cobot2")
    c1 = team("cobot1", {"Escort": b1})
    team("cobot2", {"Escort": b2})
    assert tank.wait_for("Escort", 5, "cobot1") and tank.wait_for("Escort", 5, "cobot2")
    c1.transport._subs.clear()    # deaf: it might have booked, its acks might be lost
    with pytest.raises(Timeout, match="cobot1 did not answer Escort.escort .*may hold"):
        tank.call("Escort", "escort", {"room": "Office-7412", "start": 1.0, "end": 2.0},
                  deadline=time.time() + 0.8)
    assert b2.calls == 0


def test_a_sentence_crosses_a_keyed_team_bus_sealed_and_is_spoken_in_clear():
    """Speech.say's message may name a visitor: sealed on the team bus, routed by both MRTMs
    as it came, opened by the speech that speaks it."""
    from mrtm.behaviours.speech import Speaker
    from mrtm.security.privacy import Sealer, is_sealed
    bus, heard, wire, received = MemoryBus(), [], [], []
    speaker = Speaker("tank", echo=lambda text, language: heard.append((text, language)),
                      sealer=Sealer(b"k" * 32))
    tap = bus.transport()
    tap.subscribe(r"MRTM_REQ\..*", lambda channel, data: wire.append(data))
    tank_sealer, cobot_sealer = Sealer(b"k" * 32), Sealer(b"k" * 32)
    tank = Mrtm(parse_config(_config("tank", "receptionist", ["Speech"],
                                     languages=["en", "es"]), "tank.yaml"),
                bus.transport(), {"Speech": lambda m, a, d: received.append(a["message"])
                                  or speaker.say(**a)}, sealer=tank_sealer).start()
    cobot = Mrtm(parse_config(_config("cobot1"), "cobot1.yaml"), bus.transport(), {},
                 sealer=cobot_sealer).start()
    try:
        assert cobot.wait_for("Speech", 5)
        cobot.call("Speech", "say", {"message": "Anna, where are you from?",       # sealed here
                                     "language": ""})
        guide = codec.seal_args(catalogue.method("Speech", "say"),            # by the guide
                                {"message": "Anna, esto es el laboratorio.",
                                 "language": "es"}, Sealer(b"k" * 32))
        cobot.call("Speech", "say", guide)
        assert heard == [("Anna, where are you from?", "en"),
                         ("Anna, esto es el laboratorio.", "es")]
        assert all(is_sealed(text) for text in received)     # Tank's MRTM opened nothing
        assert tank_sealer._aead is None                      # nor loaded the cipher
        end = time.monotonic() + 2          # the tap hears on a thread of its own
        while len(wire) < 2 and time.monotonic() < end:
            time.sleep(0.01)
        assert len(wire) == 2 and not any(b"Anna" in data for data in wire)
    finally:
        for m in (tank, cobot):
            m.stop()
            m.transport.close()
        tap.close()


def test_a_speaker_without_the_key_refuses_a_sealed_sentence():
    from mrtm.behaviours.speech import Speaker
    from mrtm.security.privacy import Sealer
    sealed = codec.seal_args(catalogue.method("Speech", "say"), {"message": "Anna", "language": ""},
                             Sealer(b"k" * 32))["message"]
    with pytest.raises(BadArguments, match="'message' is sealed and this robot has no team"):
        Speaker("tank").say(sealed)
    with pytest.raises(BadArguments, match="'message': a sealed profile that does not open"):
        Speaker("tank", sealer=Sealer(b"x" * 32)).say(sealed)
    assert Speaker("tank").said == 0


def test_a_keyed_robot_refuses_a_visitors_data_that_came_in_clear():
    from mrtm.security.privacy import Sealer
    bus = MemoryBus()
    keyed = Mrtm(parse_config(_config("tank", "receptionist", ["Speech"]), "tank.yaml"),
                 bus.transport(), {"Speech": lambda m, a, d: {}}, sealer=Sealer(b"k" * 32)).start()
    bare = Mrtm(parse_config(_config("cobot1"), "cobot1.yaml"), bus.transport(), {}).start()
    try:
        assert bare.wait_for("Speech", 5)
        with pytest.raises(BadArguments, match="'message' arrived unsealed on a keyed team"):
            bare.call("Speech", "say", {"message": "Anna, where are you from?",
                                        "language": ""})
        assert keyed.rpc.counters.snapshot()["dropped"].get("unsealed") == 1
    finally:
        for m in (keyed, bare):
            m.stop()
            m.transport.close()


def test_an_mrtm_announces_in_full_at_start_every_fifth_time_and_after_a_probe(team):
    from mrtm.bridge.mrtm import FULL_EVERY
    from mrtm.teambus import channels
    bus_watch = []
    cobot = team("cobot1", {"Directory": _office})
    cobot.transport.subscribe(channels.exactly(channels.ANNOUNCE),
                              lambda ch, data: bus_watch.append(codec.decode(data)[1]))
    end = time.monotonic() + 5
    while len(bus_watch) < 2 * FULL_EVERY and time.monotonic() < end:
        time.sleep(0.02)
    full = [a.seq for a in bus_watch if a.fingerprints]
    assert full and all(seq % FULL_EVERY == 1 for seq in full)
    assert [a.seq for a in bus_watch if not a.fingerprints]        # and compact between
    assert all(dict(a.fingerprints) == codec.wire_fingerprints(["Directory"])
               for a in bus_watch if a.fingerprints)
    bus_watch.clear()
    cobot.transport.publish(channels.PROBE, codec.encode_probe("newcomer", 0))
    end = time.monotonic() + 2
    while not bus_watch and time.monotonic() < end:
        time.sleep(0.01)
    assert bus_watch[0].fingerprints                              # the answer is in full
