"""The desk's conversation with one visitor, as a receptionist holds it: a question not
understood, a name the directory cannot find or a topic no guide knows is asked again,
keeping what is known, and the visitor may give up. Tank speaks sentences meant for the
visitor; what went wrong inside the system goes to the log (``note``).

A visitor for a tour is booked a guide (TourGuide.startTour), or joins a tour the desk
booked lately that is still on (the rest of a group, or one who arrives after the group
left), and is handed to the guide that holds it (TourGuide.registerVisitor): a
pseudonymous id, their interests and, with their consent, their name, age, where they are
from and their picture (a photo, or an avatar drawn for them)."""
from __future__ import annotations

import difflib
import logging
import time
from dataclasses import dataclass
from typing import Callable, Sequence

from mrtm.core.errors import Ambiguous, MrtmError, NotFound, UnknownTask, clip, name_of
from mrtm.core.scheduler import task_robot
from mrtm.robot.building import START_PLACE, parse_office
from mrtm.security.privacy import pseudonym
from mrtm.visitor_profile import profile_args

__all__ = ["Receptionist", "QUESTIONS", "AGAIN", "TRIES", "GIVING_UP"]

_logger = logging.getLogger("mrtm.desk")

QUESTIONS = {
    "name": "Hello, I am Tank, the receptionist. What is your name?",
    "wants": "Are you here to visit someone, or for a tour? [visit/tour]",
    "person": "Whom are you visiting?",
    "escort": "Shall a robot escort you there? [yes/no]",
    "interests": "What would you like to hear about? ({topics})",
    "consent": "May your guide keep your name, age, picture and where you are from during "
               "the tour? They are forgotten after it. [yes/no]",
    "age": "How old are you? (press Enter to skip)",
    "origin": "Where are you from? (press Enter to skip)",
    "join": "A tour with {robot} started {minutes} ago and is still on. Are you joining it? "
            "[yes/no]",
}
#: The same questions, asked again.
AGAIN = {
    "wants": "Sorry, I did not catch that. Are you here to visit someone, or for a tour? "
             "[visit/tour]",
    "person": "Whom are you visiting? A first name or a surname will do; say 'never mind' "
              "to give up.",
    "escort": "Please say yes or no: shall a robot escort you there?",
    "interests": "What else would you like to hear about? ({topics}; press Enter if that is "
                 "all)",
    "consent": "Please say yes or no: may your guide keep your name, age, picture and where "
               "you are from during the tour?",
    "join": "Please say yes or no: are you joining the tour with {robot}?",
}
#: How often a question is asked before the desk sends the visitor to the front office.
TRIES = 3
#: Answers with which a visitor gives up a question (an empty answer too).
GIVING_UP = frozenset({"", "never mind", "nevermind", "nobody", "no one", "give up", "cancel",
                       "quit", "nothing", "none", "bye", "goodbye"})
WANTS = {"visit": "visit", "v": "visit", "meet": "visit", "see": "visit", "tour": "tour",
         "t": "tour"}
YES_NO = {"yes": True, "y": True, "yeah": True, "sure": True, "ok": True, "okay": True,
          "please": True, "no": False, "n": False, "nope": False}


@dataclass(frozen=True)
class BookedTour:
    """A tour the desk booked: its task, guide, meeting place, when and until when."""
    task: str
    robot: str
    meet: str
    booked: float
    end: float


class Receptionist:
    """One conversation per visitor (``serve``). ``ask(key, question)`` returns the
    visitor's answer; ``log(line)`` records the transcript; ``note(line)`` the details of
    what went wrong inside the system; ``photo()`` the visitor's picture (a data: URI,
    ``mrtm.visitor_profile``) when there is a camera, else "" (an avatar is drawn). ``mrtm`` is
    anything with ``call()``; ``topics`` are what the guides speak about. A tour booked
    within ``join_window_s`` and not over is offered to the next visitors for a tour.
    ``current(task)`` is ``(robot, state, reason)`` of the booking a task id was given for,
    as Tank's MRTM keeps it (mrtm.core.bookings): re-booked on another robot when its own
    died, the visitor still at the desk hears so."""

    def __init__(self, mrtm, ask: Callable[[str, str], str], log: Callable[[str], None],
                 topics: Sequence[str], note: Callable[[str], None] = _logger.warning,
                 now: Callable[[], float] = time.time, escort_window_s: float = 1800.0,
                 tour_window_s: float = 3600.0, tour_start: str = START_PLACE,
                 photo: Callable[[], str] = lambda: "", join_window_s: float = 1800.0,
                 current: Callable[[str], tuple[str, str, str]] | None = None):
        self.mrtm = mrtm
        self.current = current or (lambda task: (task_robot(task), "under_way", ""))
        self.ask = ask
        self.log = log
        self.topics = tuple(topics)
        self.note = note
        self.now = now
        self.escort_window_s = escort_window_s
        self.tour_window_s = tour_window_s
        self.tour_start = tour_start
        self.photo = photo
        self.join_window_s = join_window_s
        self.tours: list[BookedTour] = []
        self.outcomes: list[dict] = []

    def say(self, text: str) -> None:
        self.log(f"TANK: {text}")
        try:
            self.mrtm.call("Speech", "say", {"message": text})
        except MrtmError as exc:
            self._failed("Speech.say", exc)

    def serve(self) -> dict:
        name = self._ask("name") or "visitor"
        wants = self._choose("wants", WANTS)
        if wants == "tour":
            outcome = self._tour(name)
        elif wants == "visit":
            outcome = self._visit(name)
        else:
            self.say(f"I am sorry, {name}, I did not understand. The front office will help "
                     "you.")
            outcome = {"wants": "", "result": "not_understood"}
        if outcome.get("consent") is not False:    # without consent, not even on the desk's
            outcome["name"] = name                 # own outcome line (its pseudonym is there)
        self.outcomes.append(outcome)
        return outcome

    # -- a visit ------------------------------------------------------------------------

    def _visit(self, name: str) -> dict:
        asked = []
        for attempt in range(TRIES):
            answer = self._ask("person", again=attempt > 0)
            if answer.casefold() in GIVING_UP:
                self.say(f"Very well, {name}. I am here if you remember the name.")
                return {"wants": "visit", "result": "gave_up", "asked": asked}
            asked.append(answer)
            try:
                office = self.mrtm.call("Directory", "people2office",
                                        {"personName": answer})["office"]
            except Ambiguous as exc:
                self._failed("Directory.people2office", exc)
                self.say("I know more than one person by that name. " + (
                    f"Did you mean {_listed(exc.candidates, 'or')}?" if exc.candidates
                    else "Please tell me their full name."))
            except NotFound as exc:
                self._failed("Directory.people2office", exc)
                self.say(f"I am sorry, I cannot find {_spoken(answer)} in the directory.")
            except MrtmError as exc:
                self._failed("Directory.people2office", exc)
                self.say(f"I am sorry, {name}, I cannot reach the directory just now. The "
                         "front office will help you.")
                return {"wants": "visit", "result": "no_directory", "asked": asked,
                        "error": str(exc)}
            else:
                return self._escort(name, _spoken(answer), office, asked)
        self.say(f"I am sorry, {name}, I cannot find whom you are visiting. The front office "
                 "will help you.")
        return {"wants": "visit", "result": "unknown_person", "asked": asked}

    def _escort(self, name: str, person: str, office: str, asked: list[str]) -> dict:
        outcome = {"wants": "visit", "person": person, "office": office, "asked": asked}
        floor = (parse_office(office) or (None,))[0]
        now = self.now()
        try:
            booked = self.mrtm.call("Escort", "escort", {"room": office, "start": now,
                                                          "end": now + self.escort_window_s})
        except MrtmError as exc:
            self._failed("Escort.escort", exc)
            way = f"the elevator to floor {floor}" if floor else "the elevator"
            self.say(f"{person} is in {office}. No robot is free to take you there just now; "
                     f"please take {way}.")
            return {**outcome, "result": "no_escort", "error": str(exc)}
        task = booked["taskId"]
        robot = task_robot(task)
        outcome.update(task=task, robot=robot)
        self.say(f"{person} is in {office}.")
        if self._choose("escort", YES_NO):
            where = f"the elevator on floor {floor}" if floor else "the elevator"
            robot = self._still_booked(robot, task)
            if robot is None:
                self.say(f"No robot is free to take you there just now; please take "
                         f"{where.replace('the elevator on', 'the elevator to')}.")
                return {**outcome, "result": "no_escort", "error": "its robot was lost"}
            self.say(f"Please take the elevator; {robot} will meet you at {where} and take "
                     f"you to {office}.")
            return {**outcome, "robot": robot, "result": "escorted"}
        try:
            status = self.mrtm.call("Escort", "cancelTask", {"taskId": task})["status"]
        except MrtmError as exc:
            self._failed("Escort.cancelTask", exc)
            status = exc.code
        self.say(f"Very well, {name}. {office} is yours to find. Have a good visit.")
        return {**outcome, "result": "declined", "cancel_status": status}

    # -- a tour -------------------------------------------------------------------------

    def _tour(self, name: str) -> dict:
        tour = self._running_tour()
        if tour is not None:
            minutes = max(1, round((self.now() - tour.booked) / 60))
            fill = {"robot": tour.robot, "minutes": f"{minutes} minute{'s' * (minutes > 1)}"}
            if self._choose("join", YES_NO, fill) is not True:
                tour = None
        joined = tour is not None
        if tour is None:
            tour = self._book(name)
            if tour is None:
                return {"wants": "tour", "result": "no_guide"}
        interests = self._interests()
        consent = self._choose("consent", YES_NO) is True    # no answer: nothing kept
        visitor = pseudonym()
        profile = profile_args(visitor, interests, consent, **self._profile(name, consent))
        outcome = {"wants": "tour", "visitor": visitor, "interests": interests,
                   "consent": consent}
        try:
            meet = self._register(tour, profile)
        except UnknownTask as exc:           # the tour joined ended meanwhile: a new one
            self._failed("TourGuide.registerVisitor", exc)
            self.tours.remove(tour)
            joined, tour = False, self._book(name)
            try:
                meet = self._register(tour, profile) if tour else None
            except MrtmError as exc:
                meet = self._not_registered(name, tour, exc)
        except MrtmError as exc:
            meet = self._not_registered(name, None if joined else tour, exc)
        if meet is None:
            return {**outcome, "result": "no_guide"}
        robot = self._still_booked(tour.robot, tour.task)
        if robot is None:
            self.say(f"I am sorry, {name}, no tour guide is free right now. Please ask me "
                     "again in a few minutes.")
            return {**outcome, "result": "no_guide", "error": "its guide was lost"}
        if joined:
            self.say(f"Your group is with {robot}; please meet it at {meet}. Enjoy the "
                     "tour!")
        else:
            self.say(f"Your guide {robot} will meet you at {meet}. Enjoy the tour!")
        return {**outcome, "result": "tour_joined" if joined else "tour_booked",
                "task": tour.task, "robot": robot, "meet": meet}

    def _running_tour(self) -> BookedTour | None:
        """The latest tour this desk booked within the join window that is not over."""
        now = self.now()
        self.tours = [t for t in self.tours if t.end > now]
        return next((t for t in reversed(self.tours) if now - t.booked <= self.join_window_s),
                    None)

    def _book(self, name: str) -> BookedTour | None:
        now = self.now()
        try:
            got = self.mrtm.call("TourGuide", "startTour", {
                "startPlace": self.tour_start, "start": now, "end": now + self.tour_window_s})
        except MrtmError as exc:
            self._failed("TourGuide.startTour", exc)
            self.say(f"I am sorry, {name}, no tour guide is free right now. Please ask me "
                     "again in a few minutes.")
            return None
        tour = BookedTour(got["taskId"], task_robot(got["taskId"]), got["meetPlace"], now,
                          now + self.tour_window_s)
        self.tours.append(tour)
        return tour

    def _profile(self, name: str, consent: bool) -> dict:
        """What else the visitor gives, asked only with their consent; a photo when there
        is a camera (else ``profile_args`` draws an avatar)."""
        if not consent:
            return {}
        age = self._ask("age")
        origin = self._ask("origin")
        return {"name": name if name != "visitor" else "",
                "age": age if age.isdigit() else "",
                "origin": "" if origin.casefold() in GIVING_UP else clip(origin, 60),
                "picture": self.photo()}

    def _register(self, tour: BookedTour, profile: dict) -> str:
        """Hand the visitor to the guide holding ``tour``; where to meet it."""
        return self.mrtm.call("TourGuide", "registerVisitor",
                              {"taskId": tour.task, **profile})["meetPlace"]

    def _not_registered(self, name: str, booked: BookedTour | None, exc: MrtmError) -> None:
        """The guide could not take the visitor: a tour booked for them is cancelled."""
        self._failed("TourGuide.registerVisitor", exc)
        if booked is not None:
            self.tours.remove(booked)
            try:      # a tour is the robot's trip to the meeting place, booked (§6.1)
                self.mrtm.call("Navigation", "cancelTask", {"taskId": booked.task})
            except MrtmError as cancel:
                self._failed("Navigation.cancelTask", cancel)
        self.say(f"I am sorry, {name}, I cannot reach your guide just now. Please ask me "
                 "again in a few minutes.")
        return None

    def _still_booked(self, robot: str, task: str) -> str | None:
        """The robot that holds the booking now, said plainly when it is another; None
        when none does (it is waiting for a free robot, or was given up)."""
        now, state, reason = self.current(task)
        if state in ("waiting", "given_up", "cancelled"):
            self.note(f"booking {task} is {state}: {reason}")
            self.say(f"I am sorry: {robot} cannot come after all.")
            return None
        if now and now != robot:
            self.note(f"booking {task} moved to {now}: {reason}")
            self.say(f"A change of plan: {robot} cannot come after all; {now} will.")
            return now
        return robot

    def _interests(self) -> list[str]:
        """The topics the visitor names, asked again for the ones no guide knows."""
        chosen: list[str] = []
        for attempt in range(TRIES):
            answer = self._ask("interests", again=attempt > 0)
            if answer.casefold() in GIVING_UP:
                break
            unknown = []
            for item in answer.replace(";", ",").replace(" and ", ",").split(","):
                if not item.strip():
                    continue
                topic = _closest(item, self.topics)
                if topic is None:
                    unknown.append(clip(item.strip(), 40))
                elif topic not in chosen:
                    chosen.append(topic)
            if not unknown:
                break
            noted = f"I have noted {_listed(chosen, 'and')}. " if chosen else ""
            self.say(f"{noted}I am afraid our guides know nothing about "
                     f"{_listed(unknown, 'or')}; they speak about "
                     f"{_listed(self.topics, 'and')}.")
        return chosen

    # -- asking -------------------------------------------------------------------------

    def _ask(self, key: str, again: bool = False, fill: dict | None = None) -> str:
        question = (AGAIN if again else QUESTIONS)[key].format(topics=", ".join(self.topics),
                                                               **(fill or {}))
        self.log(f"TANK: {question}")
        answer = " ".join(self.ask(key, question).split())
        self.log(f"VISITOR: {clip(answer, 200)}")
        return answer

    def _choose(self, key: str, choices: dict, fill: dict | None = None):
        """The choice the visitor's answer names, asking again when it names none; None
        when they never do (or give up)."""
        for attempt in range(TRIES):
            answer = self._ask(key, again=attempt > 0, fill=fill).casefold()
            if answer in GIVING_UP:
                return None
            for word in answer.replace(",", " ").split():
                picked = _closest(word, choices)
                if picked is not None:
                    return choices[picked]
        return None

    def _failed(self, what: str, exc: MrtmError) -> None:
        self.note(f"{what}: {name_of(exc.code)} ({exc.code}): {clip(str(exc), 200)}")


def _closest(word: str, options) -> str | None:
    """The option ``word`` names: the same but for letter case, or a close spelling."""
    word = word.strip().casefold()
    by_fold = {o.casefold(): o for o in options}
    if word in by_fold:
        return by_fold[word]
    close = difflib.get_close_matches(word, [o for o in by_fold if len(o) > 1], 1, 0.75)
    return by_fold[close[0]] if close else None


def _listed(items, conjunction: str) -> str:
    """``a, b and c`` (or ``or``)."""
    items = list(items)
    if len(items) <= 1:
        return "".join(items)
    return f"{', '.join(items[:-1])} {conjunction} {items[-1]}"


def _spoken(name: str) -> str:
    """A name as Tank says it back: "manuela" is "Manuela"."""
    name = clip(name, 60)
    return name.title() if name.islower() or name.isupper() else name
