"""Where a bridged call's time goes: its marks (``mrtm.core.trace``) cut into hops.

The bench makes its calls one at a time, so every mark between a caller's ``call`` and its
``done`` belongs to that call, whatever process made it. Ordered by the machine's
monotonic clock, a call's marks are a path of ``where:point`` steps; the breakdown takes
the calls that followed the most common path and gives each step its median and 99th
percentile. The steps' medians add up to about the call's median.
"""
from __future__ import annotations

from collections import Counter

from mrtm.benchmarks.stats import summary_ms

__all__ = ["STEPS", "SECURITY", "KINDS", "calls", "breakdown", "describe", "group"]

#: What happens between two marks, by (where-kind, point) -> (where-kind, point): the
#: where-kinds are the marks' robot stripped ("app", "tank", "cobot", ...) by ``_kind``.
STEPS = {
    ("app@TANK_", "call", "app@TANK_", "sent"): "app: encode and publish the request",
    ("app@TANK_", "sent", "mrtm@TANK_", "request in"): "Tank's local bus (LCM), app to MRTM",
    ("mrtm@TANK_", "request in", "mrtm@TANK_", "to worker"): "Tank MRTM: decode, check, claim",
    ("mrtm@TANK_", "to worker", "mrtm@TANK_", "worker"): "Tank MRTM: hand-off to a worker",
    ("mrtm@TANK_", "worker", "mrtm@team-bus", "call"): "Tank MRTM: check, plan (locator)",
    ("mrtm@team-bus", "call", "mrtm@team-bus", "sign"): "Tank MRTM: encode the request",
    ("mrtm@team-bus", "sign", "mrtm@team-bus", "publish"): "Tank MRTM: sign",
    ("mrtm@team-bus", "publish", "mrtm@team-bus", "published"): "Tank MRTM: publish",
    ("mrtm@team-bus", "published", "mrtm@team-bus", "sent"): "Tank MRTM: after publish",
    ("mrtm@team-bus", "sent", "peer@team-bus", "verify"): "team bus, Tank to CoBot",
    ("mrtm@team-bus", "published", "peer@team-bus", "verify"): "team bus, Tank to CoBot",
    ("peer@team-bus", "verify", "peer@team-bus", "verified"): "CoBot MRTM: verify",
    ("peer@team-bus", "verified", "peer@team-bus", "request in"): "CoBot MRTM: deliver",
    ("peer@team-bus", "request in", "peer@team-bus", "to worker"):
        "CoBot MRTM: decode, check, claim",
    ("peer@team-bus", "to worker", "peer@team-bus", "worker"): "CoBot MRTM: hand-off to a worker",
    ("peer@team-bus", "worker", "ros-client", "call"):
        "CoBot MRTM: resolve the provider, build the ROS request",
    ("ros-client", "call", "ros-service", "serve"): "ROS: request to the service",
    ("ros-service", "serve", "ros-service", "served"): "the behaviour",
    ("ros-service", "served", "ros-client", "returned"): "ROS: response back",
    ("ros-client", "returned", "peer@team-bus", "handled"): "CoBot MRTM: the result",
    ("peer@team-bus", "handled", "peer@team-bus", "reply"): "CoBot MRTM: encode the reply",
    ("peer@team-bus", "reply", "peer@team-bus", "sign"): "CoBot MRTM: to the bus",
    ("peer@team-bus", "sign", "peer@team-bus", "publish"): "CoBot MRTM: sign",
    ("peer@team-bus", "publish", "peer@team-bus", "published"): "CoBot MRTM: publish",
    ("peer@team-bus", "published", "peer@team-bus", "replied"): "CoBot MRTM: after publish",
    ("peer@team-bus", "replied", "mrtm@team-bus", "verify"): "team bus, CoBot to Tank",
    ("mrtm@team-bus", "verify", "mrtm@team-bus", "verified"): "Tank MRTM: verify",
    ("mrtm@team-bus", "verified", "mrtm@team-bus", "reply in"): "Tank MRTM: deliver",
    ("mrtm@team-bus", "reply in", "mrtm@team-bus", "done"):
        "Tank MRTM: decode, wake the waiting worker",
    ("mrtm@team-bus", "done", "mrtm@TANK_", "handled"): "Tank MRTM: the result",
    ("mrtm@TANK_", "handled", "mrtm@TANK_", "reply"): "Tank MRTM: encode the reply",
    ("mrtm@TANK_", "reply", "mrtm@TANK_", "replied"): "Tank MRTM: publish the reply",
    ("mrtm@TANK_", "replied", "app@TANK_", "reply in"): "Tank's local bus (LCM), MRTM to app",
    ("app@TANK_", "reply in", "app@TANK_", "done"): "app: decode, wake the caller",
}


#: The steps that sign or verify a message (``group``'s kinds).
SECURITY = {"security": (": sign", ": verify")}
#: Where the time of a call goes, roughly: each step by the first kind whose words it has.
KINDS = {"buses (both LCM and the team bus)": ("bus",),
         "signing and verifying": (": sign", ": verify"),
         "thread hand-offs and wake-ups": ("hand-off", "hand-back", "wake"),
         "ROS and the behaviour": ("ROS:", "the behaviour"),
         "MRTM work (decode, check, plan, encode, publish)": ("MRTM",),
         "the app": ("app:",)}


def calls(marks: list[tuple[int, str, str]], app: str) -> list[list[tuple[int, str, str]]]:
    """Each call of ``app`` (a mark's where) with every mark made while it ran."""
    out, current = [], None
    for mark in marks:
        _, where, point = mark
        if where == app and point == "call":
            current = [mark]
        elif current is not None:
            current.append(mark)
            if where == app and point == "done":
                out.append(current)
                current = None
    return out


def _path(call, names: dict[str, str]) -> tuple[tuple[str, str], ...]:
    return tuple((names.get(w, w), p) for _, w, p in call)


def breakdown(marks: list[tuple[int, str, str]], app: str, names: dict[str, str]) -> dict:
    """The hops of ``app``'s calls: ``names`` renames a mark's where to a STEPS kind
    (e.g. ``{"tank@TANK_": "mrtm@TANK_", "cobot1@team-bus": "peer@team-bus"}``)."""
    made = calls(marks, app)
    if not made:
        return {"calls": 0, "steps": []}
    paths = Counter(_path(c, names) for c in made)
    path, same = paths.most_common(1)[0]
    chosen = [c for c in made if _path(c, names) == path]
    steps = []
    for i in range(len(path) - 1):
        samples = [(c[i + 1][0] - c[i][0]) / 1e9 for c in chosen]
        key = (*path[i], *path[i + 1])
        steps.append({"step": STEPS.get(key, f"{path[i][0]} {path[i][1]} -> "
                                              f"{path[i + 1][0]} {path[i + 1][1]}"),
                      "ms": summary_ms(samples)})
    total = [(c[-1][0] - c[0][0]) / 1e9 for c in chosen]
    return {"calls": len(made), "on_the_common_path": same, "steps": steps,
            "call_ms": summary_ms(total),
            "sum_of_step_p50_ms": round(sum(s["ms"]["p50"] for s in steps), 3)}


def describe(b: dict) -> str:
    """The breakdown as lines, for a person."""
    lines = [f"{b['calls']} calls, {b.get('on_the_common_path', 0)} on the common path; "
             f"call p50 {b.get('call_ms', {}).get('p50')} ms"]
    for s in b["steps"]:
        lines.append(f"  {s['ms']['p50']:7.3f} ms  {s['step']}")
    return "\n".join(lines)


def group(steps: list[dict], kinds: dict[str, tuple[str, ...]]) -> dict[str, float]:
    """The steps' p50 summed by kind: ``kinds`` maps a kind to words its steps contain."""
    out = {k: 0.0 for k in kinds}
    out["other"] = 0.0
    for s in steps:
        kind = next((k for k, words in kinds.items()
                     if any(w in s["step"] for w in words)), "other")
        out[kind] = round(out[kind] + s["ms"]["p50"], 3)
    return out

