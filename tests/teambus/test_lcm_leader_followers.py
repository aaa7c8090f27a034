"""Leader and followers on a real LCM bus: a handler's work asked to run after its message
(run_after) runs on the receive thread while a follower reads the bus, messages are handled
one at a time in their order, and with no follower to spare the work goes to the caller."""
import threading
import time

from mrtm.lcmbus import transport as lcm_transport
from mrtm.lcmbus.transport import LcmTransport
from mrtm.launch import unique_lcm_url
from mrtm.teambus.transport import run_after


def _until(cond, timeout=5.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.01)
    return False


def test_work_after_a_message_runs_on_its_thread_while_a_follower_reads_the_bus(isolated):
    url = unique_lcm_url()
    rx, tx = LcmTransport(url), LcmTransport(url)
    release = threading.Event()
    seen, worked, handling = [], [], []
    lock = threading.Lock()

    def handler(channel, data):
        with lock:
            handling.append(1)
            assert len(handling) == 1          # one handler at a time
        seen.append((data, threading.current_thread().name))
        if data.startswith(b"long"):
            here = threading.current_thread().name
            assert run_after(lambda: (release.wait(10), worked.append((data, here,
                                      threading.current_thread().name))))
        with lock:
            handling.pop()

    try:
        rx.subscribe("LF_TEST", handler)
        time.sleep(0.1)
        tx.publish("LF_TEST", b"long-1")
        assert _until(lambda: len(seen) == 1)
        for k in range(20):                     # read and handled while long-1's work runs
            tx.publish("LF_TEST", b"short-%d" % k)
        assert _until(lambda: len(seen) == 21)
        assert [d for d, _ in seen[1:]] == [b"short-%d" % k for k in range(20)]
        assert not worked
        release.set()
        assert _until(lambda: len(worked) == 1)
        data, asked_on, ran_on = worked[0]
        assert data == b"long-1" and asked_on == ran_on      # no hand-off
        assert seen[1][1] != asked_on                        # a follower read on
    finally:
        release.set()
        rx.close()
        tx.close()


def test_with_every_receiver_at_work_the_work_goes_to_the_caller(isolated):
    url = unique_lcm_url()
    rx, tx = LcmTransport(url), LcmTransport(url)
    release = threading.Event()
    answers, seen = [], []

    def handler(channel, data):
        seen.append(data)
        answers.append(run_after(lambda: release.wait(10)))

    try:
        rx.subscribe("LF_FULL", handler)
        time.sleep(0.1)
        n = lcm_transport.MAX_RECEIVERS + 2
        for k in range(n):
            tx.publish("LF_FULL", b"%d" % k)
            assert _until(lambda: len(answers) == k + 1)
        # one receiver always stays free to read the bus: MAX_RECEIVERS - 1 at work
        assert answers == [True] * (lcm_transport.MAX_RECEIVERS - 1) + [False] * 3
        assert run_after(lambda: None) is False      # not a receive thread
        release.set()
        assert _until(lambda: rx._free == lcm_transport.MAX_RECEIVERS)
        tx.publish("LF_FULL", b"again")                # free again: run here
        assert _until(lambda: len(answers) == n + 1) and answers[-1] is True
    finally:
        release.set()
        rx.close()
        tx.close()
    assert _until(lambda: rx._lcm is None)              # the last receiver let LCM go
