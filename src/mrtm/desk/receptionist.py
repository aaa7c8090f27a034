"""Tank's receptionist application (paper §6.1): greets visitors, finds offices, books
escorts and tour guides through its MRTM, over Tank's local LCM bus.

``mrtm-receptionist CONFIG.yaml [--script VISITORS.yaml]``: without a script, a person
plays the visitor at the keyboard. A script lists visitors and their answers::

    visitors:
      - {name: Alice, wants: visit, person: Manuela Veloso, escort: yes}
      - {name: Bob, wants: tour}
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Callable

import yaml

from mrtm.bridge.config import ConfigError, load_config
from mrtm.bridge.rpc import RpcEndpoint
from mrtm.core.clock import shared_sim_clock
from mrtm.core.errors import MrtmError, clip
from mrtm.core.scheduler import task_robot
from mrtm.lcmbus.local import LocalClient
from mrtm.lcmbus.transport import LcmTransport
from mrtm.robot.building import parse_office

__all__ = ["Receptionist", "ScriptedVisitor", "main"]

QUESTIONS = {
    "name": "Hello, I am Tank, the receptionist. What is your name?",
    "wants": "Are you here to visit someone, or for a tour? [visit/tour]",
    "person": "Whom are you visiting?",
    "escort": "Shall a robot escort you there? [yes/no]",
    "interests": "What would you like to hear about? (architecture, history, people, research)",
}


class Receptionist:
    """One conversation per visitor. ``ask(key, question)`` returns the visitor's answer;
    ``log(line)`` records the transcript. ``mrtm`` is anything with ``call()``."""

    def __init__(self, mrtm, ask: Callable[[str, str], str], log: Callable[[str], None],
                 now: Callable[[], float] = time.time, escort_window_s: float = 1800.0,
                 tour_window_s: float = 3600.0, tour_start: str = "Elevator-1"):
        self.mrtm = mrtm
        self.ask = ask
        self.log = log
        self.now = now
        self.escort_window_s = escort_window_s
        self.tour_window_s = tour_window_s
        self.tour_start = tour_start
        self.outcomes: list[dict] = []

    def say(self, text: str) -> None:
        self.log(f"TANK: {text}")
        try:
            self.mrtm.call("Speech", "say", {"message": text})
        except MrtmError as exc:
            self.log(f"(speech failed: {exc})")

    def _ask(self, key: str) -> str:
        self.log(f"TANK: {QUESTIONS[key]}")
        answer = self.ask(key, QUESTIONS[key]).strip()
        self.log(f"VISITOR: {clip(answer, 200)}")
        return answer

    def serve(self) -> dict:
        name = self._ask("name") or "visitor"
        wants = self._ask("wants").lower()
        if wants.startswith("t"):
            outcome = self._tour(name)
        else:
            outcome = self._visit(name)
        outcome["name"] = name
        self.outcomes.append(outcome)
        return outcome

    def _visit(self, name: str) -> dict:
        person = self._ask("person")
        try:
            office = self.mrtm.call("Directory", "people2office", {"personName": person})["office"]
        except MrtmError as exc:
            self.say(f"Sorry {name}, I cannot find {person}: {exc}")
            return {"wants": "visit", "result": "unknown_person", "error": str(exc)}
        now = self.now()
        try:
            booked = self.mrtm.call("Escort", "escort", {"room": office, "start": now,
                                                          "end": now + self.escort_window_s})
        except MrtmError as exc:
            self.say(f"{person} is in {office}. No robot can escort you now ({exc}).")
            return {"wants": "visit", "office": office, "result": "no_escort", "error": str(exc)}
        task = booked["taskId"]
        robot = task_robot(task)
        self.say(f"{person} is in {office}.")
        if self._ask("escort").lower().startswith("y"):
            floor = (parse_office(office) or (None,))[0]
            where = f"the elevator on floor {floor}" if floor else "the elevator"
            self.say(f"Please take the elevator; {robot} will meet you at {where} and take "
                     f"you to {office}.")
            return {"wants": "visit", "office": office, "result": "escorted", "task": task,
                    "robot": robot}
        status = self.mrtm.call("Escort", "cancelTask", {"taskId": task})["status"]
        self.say(f"Very well, {name}. {office} is yours to find. Have a good visit.")
        return {"wants": "visit", "office": office, "result": "declined", "task": task,
                "robot": robot, "cancel_status": status}

    def _tour(self, name: str) -> dict:
        now = self.now()
        try:
            got = self.mrtm.call("TourGuide", "startTour", {
                "startPlace": self.tour_start, "start": now, "end": now + self.tour_window_s})
        except MrtmError as exc:
            self.say(f"Sorry {name}, no tour guide is free right now ({exc}).")
            return {"wants": "tour", "result": "no_guide", "error": str(exc)}
        robot = task_robot(got["taskId"])
        interests = [t.strip() for t in self._ask("interests").replace(";", ",").split(",")
                     if t.strip()]
        self.say(f"Your guide {robot} will meet you at {got['meetPlace']}. Enjoy the tour!")
        return {"wants": "tour", "result": "tour_booked", "task": got["taskId"],
                "robot": robot, "meet": got["meetPlace"], "interests": interests}


class ScriptedVisitor:
    """Answers from a script: one dict of answers per visitor."""

    def __init__(self, visitors: list[dict], source: str = "script"):
        for i, v in enumerate(visitors):
            if not isinstance(v, dict) or "wants" not in v:
                raise ConfigError(f"{source}: visitors[{i}]: needs at least 'wants'")
        self.visitors = visitors
        self.current: dict = {}

    @classmethod
    def load(cls, path) -> "ScriptedVisitor":
        data = yaml.safe_load(open(path)) or {}
        visitors = data.get("visitors") if isinstance(data, dict) else None
        if not isinstance(visitors, list):
            raise ConfigError(f"{path}: key 'visitors' must be a list")
        return cls(visitors, str(path))

    def answer(self, key: str, question: str) -> str:
        value = self.current.get(key, "")
        if isinstance(value, bool):
            return "yes" if value else "no"
        if isinstance(value, (list, tuple)):
            return ", ".join(map(str, value))
        return str(value)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="mrtm-receptionist", description=__doc__.splitlines()[0])
    parser.add_argument("config", help="Tank's bridge config YAML (robot id, local_bus)")
    parser.add_argument("--script", help="visitors and their answers (YAML); else the keyboard")
    args = parser.parse_args(argv)
    try:
        config = load_config(args.config)
        if not config.local_bus:
            raise ConfigError(f"{args.config}: key 'local_bus': the receptionist needs it")
        script = ScriptedVisitor.load(args.script) if args.script else None
    except (MrtmError, OSError, yaml.YAMLError) as exc:
        print(f"mrtm-receptionist: {exc}", file=sys.stderr)
        return 2
    transport = LcmTransport(config.local_bus)
    client = LocalClient(RpcEndpoint(transport, "receptionist", prefix=config.local_prefix),
                         config.robot, config.ack_timeout_s)

    def log(line):
        print(line, flush=True)

    now = shared_sim_clock().now     # real time, or a demo's simulated day
    if script is None:
        tank = Receptionist(client, lambda key, q: input("> "), log, now=now)
        try:
            while True:
                outcome = tank.serve()
                log(f"OUTCOME: {json.dumps(outcome, sort_keys=True)}")
        except (EOFError, KeyboardInterrupt):
            pass
    else:
        tank = Receptionist(client, script.answer, log, now=now)
        for visitor in script.visitors:
            script.current = visitor
            outcome = tank.serve()
            log(f"OUTCOME: {json.dumps(outcome, sort_keys=True)}")
    transport.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
