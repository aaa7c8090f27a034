"""Helpers shared by the system tests."""
from mrtm.bridge.rpc import RpcEndpoint
from mrtm.lcmbus.local import LocalClient
from mrtm.lcmbus.transport import LcmTransport


def tank_client(d, app: str = "test-app"):
    """An app on Tank's local bus, calling Tank's MRTM: ``(transport, client)``."""
    transport = LcmTransport(d.tank_bus)
    return transport, LocalClient(RpcEndpoint(transport, app, prefix="TANK_"), "tank")
