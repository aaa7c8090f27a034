"""An agent MRTM making directory calls across the team bus, as a process of its own host.

Usage: python tests/helpers/directory_calls.py CONFIG N GO_FILE: joins the team, prints
"ready" once Directory is offered, waits for GO_FILE to exist, makes N calls of
Directory.people2office("Reid Simmons"), and prints one JSON line: the offices it got (or
the errors) and how many requests it published (one per call, the rest resends)."""
import json
import sys
import time
from pathlib import Path

from mrtm.bridge.config import load_config
from mrtm.core.errors import MrtmError
from mrtm.lcmbus.lcm_mrtm import LcmMrtm

config, n, go = load_config(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3])
agent = LcmMrtm(config).start()
requests = []
publish = agent.team.publish
agent.team.publish = lambda ch, data: (requests.append(ch) if "_REQ." in ch else None,
                                       publish(ch, data))[1]
agent.mrtm.wait_for("Directory", 15)
print("ready", flush=True)
while not go.exists():
    time.sleep(0.05)
got = []
for _ in range(n):
    try:
        got.append(agent.mrtm.call("Directory", "people2office",
                                   {"personName": "Reid Simmons"})["office"])
    except MrtmError as exc:
        got.append(f"{type(exc).__name__}: {exc}")
print(json.dumps({"offices": got, "requests": len(requests)}), flush=True)
agent.stop()
