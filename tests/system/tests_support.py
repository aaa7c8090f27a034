"""Helpers shared by the system tests."""
import time
from pathlib import Path

from mrtm.bridge.rpc import RpcEndpoint
from mrtm.lcmbus.local import LocalClient
from mrtm.lcmbus.transport import LcmTransport


def until(cond, timeout, what, step=0.2):
    """``cond()``'s first true value, asked every ``step`` s; AssertionError naming ``what``
    after ``timeout`` s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        got = cond()
        if got:
            return got
        time.sleep(step)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def tank_client(d, app: str = "test-app"):
    """An app on Tank's local bus, calling Tank's MRTM: ``(transport, client)``."""
    transport = LcmTransport(d.tank_bus)
    return transport, LocalClient(RpcEndpoint(transport, app, prefix="TANK_"), "tank")


#: The two-guide scenario of the tour-guide tests: content, groups, topics per robot.
TWO_GUIDES_CONTENT = Path(__file__).resolve().parents[1] / "tour" / "two_guides.ttl"
TWO_GUIDES_GROUPS = {
    "cobot1": [{"id": "anna", "name": "Anna", "interests": ["research"],
                "answers": {"origin": "Spain", "city": "Madrid"}},
               {"id": "bob", "name": "Bob", "interests": ["architecture"],
                "answers": {"origin": "Belgium", "city": "Ghent"}}],
    "cobot2": [{"id": "carl", "name": "Carl", "interests": ["architecture"],
                "answers": {"origin": "Chile", "city": "Santiago"}}],
}
TWO_GUIDES_TOPICS = {"cobot1": ["research", "people"], "cobot2": ["architecture"]}
