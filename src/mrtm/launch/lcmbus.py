"""LCM bus URLs for tests: one multicast group and port per bus, kept on this host."""
from __future__ import annotations

import itertools
import os

_counter = itertools.count()


def unique_lcm_url(ttl: int = 0) -> str:
    """A udpm URL no other bus of this test run uses (group and port from pid + counter).

    ttl=0 keeps packets on this host; the tests run inside a private network
    namespace whose loopback carries 224.0.0.0/4.
    """
    n = next(_counter)
    pid = os.getpid() & 0xFF
    return f"udpm://239.255.{pid}.{n % 250 + 1}:{7700 + (pid * 31 + n) % 2000}?ttl={ttl}"
