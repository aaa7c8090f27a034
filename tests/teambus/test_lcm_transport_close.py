"""A closed LCM transport gives its sockets back: Python's LCM has no close, and what a
transport kept open after close() piled up until LCM's select() passed its 1024 limit and
crashed the process (a full make bench, in its last part)."""
import os

import pytest

from mrtm.teambus.transport import BusError
from mrtm.lcmbus.transport import LcmTransport
from mrtm.launch import unique_lcm_url


def _fds() -> int:
    return len(os.listdir("/proc/self/fd"))


def test_closing_transports_gives_their_descriptors_back():
    url = unique_lcm_url()
    before = _fds()
    for _ in range(30):                     # six each, were they kept
        t = LcmTransport(url)
        t.subscribe(".*", lambda channel, data: None)
        t.close()
    assert _fds() - before <= 6


def test_a_closed_transport_refuses_to_publish_or_subscribe_by_name():
    t = LcmTransport(unique_lcm_url())
    t.close()
    with pytest.raises(BusError, match="closed"):
        t.publish("MRTM_X", b"x")
    with pytest.raises(BusError, match="closed"):
        t.subscribe("MRTM_X", lambda channel, data: None)
