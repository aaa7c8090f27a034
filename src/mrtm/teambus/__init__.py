"""The transport room: the team bus as channels of bytes, below the domain (it imports
nothing of it, nor of the wire or security rooms above).

``Transport`` is what the MRTM needs of a bus (``transport``); ``transports`` opens one by
URL (LCM's ``udpm://`` in ``mrtm.lcmbus``, ``zenoh:?...`` in ``mrtm.zenohbus``);
``MemoryTransport`` is the in-process one for unit tests; ``channels`` names
every channel; ``relay`` joins two buses; ``diagnostics`` reads a bus's counters.
"""
from mrtm.teambus.transport import MemoryBus, MemoryTransport, Transport, BusCounters

__all__ = ["Transport", "MemoryBus", "MemoryTransport", "BusCounters"]
