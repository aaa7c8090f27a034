"""The transport seam: the team bus as channels of bytes.

``Transport`` is what the MRTM needs of a bus; ``mrtm.lcmbus.LcmTransport`` is the real
one (LCM multicast) and ``MemoryTransport`` the in-process one for unit tests.
"""
from mrtm.teambus.transport import MemoryBus, MemoryTransport, Transport, BusCounters

__all__ = ["Transport", "MemoryBus", "MemoryTransport", "BusCounters"]
