"""What an MRTM reports of its team bus (and of its robot's local bus): one set of fields,
filled into the ROS ``mrtm/BusDiagnostics`` on a CoBot and the LCM ``diagnostics_t`` on Tank
(both carry these names)."""
from __future__ import annotations

__all__ = ["bus_fields"]


def bus_fields(team, local=None) -> dict:
    """The message fields from the team transport's counters; ``local``'s drops (a robot's
    own bus) are added as ``local.<reason>``."""
    c = team.counters.snapshot()
    drops = dict(c["dropped"])
    if local is not None:
        drops.update({f"local.{r}": n for r, n in local.counters.snapshot()["dropped"].items()})
    reasons = sorted(drops)
    return {"messages_sent": c["sent"].get("messages", 0),
            "bytes_sent": c["sent"].get("bytes", 0),
            "messages_received": c["received"].get("messages", 0),
            "bytes_received": c["received"].get("bytes", 0),
            "drop_reasons": reasons, "drop_counts": [drops[r] for r in reasons]}
