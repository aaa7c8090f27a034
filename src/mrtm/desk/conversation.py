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

from mrtm.core.errors import (Ambiguous, Busy, MrtmError, NoProvider, NotFound, UnknownTask,
                              clip, name_of)
from mrtm.core.scheduler import task_robot
from mrtm.desk.languages import N_, language_named, plain, translation, words
from mrtm.robot.building import START_PLACE, parse_office
from mrtm.security.privacy import pseudonym
from mrtm.security.returncodes import ReturnCodes, new_code, parse, show
from mrtm.semantic.labels import TopicLabels
from mrtm.visitor_profile import profile_args

__all__ = ["Receptionist", "QUESTIONS", "AGAIN", "TRIES", "GIVING_UP", "LANGUAGE"]

_logger = logging.getLogger("mrtm.desk")

#: The first question, in every language the desk speaks (an empty answer: English).
LANGUAGE = "Hello! Hola! Bonjour! English, español or français? [en/es/fr]"
#: The questions, in the source language (mrtm.desk.languages translates them).
QUESTIONS = {
    "name": N_("Hello, I am Tank, the receptionist. What is your name?"),
    "wants": N_("Are you here to visit someone, or for a tour? [visit/tour]"),
    "person": N_("Whom are you visiting?"),
    "escort": N_("Shall a robot escort you there? [yes/no]"),
    "interests": N_("What would you like to hear about? ({topics})"),
    "consent": N_("May your guide keep your name, age, picture and where you are from "
                  "during the tour? They are forgotten after it. [yes/no]"),
    "age": N_("How old are you? (press Enter to skip)"),
    "origin": N_("Where are you from? (press Enter to skip)"),
    "join": N_("A tour with {robot} started {minutes} ago and is still on. Are you joining "
               "it? [yes/no]"),
    "return_code": N_("Have you toured with us before? Your return code, please (press Enter "
                      "if not)."),
    "remember": N_("May we remember which items you heard, so that your next tour tells you "
                   "new ones? You would get a code to give us then. [yes/no]"),
}
#: The same questions, asked again.
AGAIN = {
    "name": N_("Sorry, I did not catch your name. What is your name?"),
    "wants": N_("Sorry, I did not catch that. Are you here to visit someone, or for a tour? "
                "[visit/tour]"),
    "person": N_("Whom are you visiting? A first name or a surname will do; say 'never "
                 "mind' to give up."),
    "escort": N_("Please say yes or no: shall a robot escort you there?"),
    "interests": N_("What else would you like to hear about? ({topics}; press Enter if that "
                    "is all)"),
    "consent": N_("Please say yes or no: may your guide keep your name, age, picture and "
                  "where you are from during the tour?"),
    "join": N_("Please say yes or no: are you joining the tour with {robot}?"),
    "return_code": N_("That is not a return code: six letters and digits, a dash and one more "
                      "(K7Q2M9-X). Please check it, or press Enter."),
    "remember": N_("Please say yes or no: may we remember which items you heard?"),
}
#: How the desk chooses a new tour's guide (Receptionist).
BOOKINGS = ("bids", "first_free")
#: How often a question is asked before the desk sends the visitor to the front office.
TRIES = 3
#: The answers taken as each choice: word lists, one message a list (translated per
#: language, the English words taken in every language as well).
GIVING_UP = N_("never mind, nevermind, nobody, no one, give up, cancel, quit, nothing, "
               "none, bye, goodbye")
_YES = N_("yes, y, yeah, sure, ok, okay, please")
_NO = N_("no, n, nope")
_VISIT = N_("visit, v, meet, see")
_TOUR = N_("tour, t")


@dataclass(frozen=True)
class BookedTour:
    """A tour the desk booked: its task, guide, meeting place, when and until when, the
    language of its group, and how its guide was chosen."""
    task: str
    robot: str
    meet: str
    booked: float
    end: float
    language: str = "en"
    booked_by: str = "first_free"       # or "bids": the guide whose quote won


class Receptionist:
    """One conversation per visitor (``serve``). ``ask(key, question)`` returns the
    visitor's answer; ``log(line)`` records the transcript; ``note(line)`` the details of
    what went wrong inside the system; ``photo()`` the visitor's picture (a data: URI,
    ``mrtm.visitor_profile``) when there is a camera, else "" (an avatar is drawn). ``mrtm`` is
    anything with ``call()``; ``topics`` are what the guides speak about. A tour booked
    within ``join_window_s`` and not over is offered to the next visitors for a tour.
    ``current(task)`` is ``(robot, state, reason)`` of the booking a task id was given for,
    as Tank's MRTM keeps it (mrtm.core.bookings): re-booked on another robot when its own
    died, the visitor still at the desk hears so. ``booking``: how a new tour's guide is
    chosen, ``bids`` (the best quote, mrtm.core.bids) or ``first_free`` (the locator's
    first free guide that speaks the visitor's language). ``codes`` (the team key's): a
    visitor may give a return code and be toured as the one who heard what they heard
    before, or choose to be remembered and get one (mrtm.security.returncodes); without,
    every visit starts afresh."""

    def __init__(self, mrtm, ask: Callable[[str, str], str], log: Callable[[str], None],
                 topics: Sequence[str], note: Callable[[str], None] = _logger.warning,
                 now: Callable[[], float] = time.time, escort_window_s: float = 1800.0,
                 tour_window_s: float = 3600.0, tour_start: str = START_PLACE,
                 photo: Callable[[], str] = lambda: "", join_window_s: float = 1800.0,
                 current: Callable[[str], tuple[str, str, str]] | None = None,
                 labels: TopicLabels | None = None, booking: str = "bids",
                 codes: ReturnCodes | None = None):
        self.codes = codes
        self._heard_before = 0
        if booking not in BOOKINGS:
            raise ValueError(f"booking {booking!r}: one of {', '.join(BOOKINGS)}")
        self.booking = booking
        self.mrtm = mrtm
        self.labels = labels or TopicLabels.load()     # topics as visitors name them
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
        self.speak_in("en")

    def speak_in(self, language: str) -> None:
        """Speak ``language`` from now on (mrtm.desk.languages.LANGUAGES)."""
        self.language = language
        self._catalogue = catalogue = translation(language)
        self._giving_up = words(catalogue, GIVING_UP) | {""}
        self._yes_no = {**{w: True for w in words(catalogue, _YES)},
                        **{w: False for w in words(catalogue, _NO)}}
        self._wants = {**{w: "visit" for w in words(catalogue, _VISIT)},
                       **{w: "tour" for w in words(catalogue, _TOUR)}}

    def t(self, message: str, **fill) -> str:
        """``message`` in the visitor's language, its ``{fields}`` filled."""
        return self._catalogue.gettext(message).format(**fill)

    def gave_up(self, answer: str) -> bool:
        return plain(answer) in self._giving_up

    def say(self, text: str) -> None:
        self.log(f"TANK: {text}")
        try:
            self.mrtm.call("Speech", "say", {"message": text, "language": self.language})
        except MrtmError as exc:
            self._failed("Speech.say", exc)

    def serve(self) -> dict:
        self._choose_language()
        name = self._ask("name")
        for _ in range(TRIES - 1):           # an empty answer is no name: asked again
            if name:
                break
            name = self._ask("name", again=True)
        name = name or self.t("visitor")
        wants = self._choose("wants", self._wants)
        if wants == "tour":
            outcome = self._tour(name)
        elif wants == "visit":
            outcome = self._visit(name)
        else:
            self.say(self.t("I am sorry, {name}, I did not understand. The front office will "
                            "help you.", name=name))
            outcome = {"wants": "", "result": "not_understood"}
        outcome["language"] = self.language
        if outcome.get("consent") is not False:    # without consent, not even on the desk's
            outcome["name"] = name                 # own outcome line (its pseudonym is there)
        self.outcomes.append(outcome)
        return outcome

    # -- a visit ------------------------------------------------------------------------

    def _visit(self, name: str) -> dict:
        asked = []
        for attempt in range(TRIES):
            answer = self._ask("person", again=attempt > 0)
            if self.gave_up(answer):
                self.say(self.t("Very well, {name}. I am here if you remember the name.",
                                name=name))
                return {"wants": "visit", "result": "gave_up", "asked": asked}
            asked.append(answer)
            try:
                found = self.mrtm.call("Directory", "people2office", {"personName": answer})
            except Ambiguous as exc:
                self._failed("Directory.people2office", exc)
                self.say(self.t("I know more than one person by that name.") + " " + (
                    self.t("Did you mean {names}?", names=self._listed(exc.candidates, "or"))
                    if exc.candidates else self.t("Please tell me their full name.")))
            except NotFound as exc:
                self._failed("Directory.people2office", exc)
                self.say(self.t("I am sorry, I cannot find {person} in the directory.",
                                person=_spoken(answer)))
            except MrtmError as exc:
                self._failed("Directory.people2office", exc)
                self.say(self.t("I am sorry, {name}, I cannot reach the directory just now. "
                                "The front office will help you.", name=name))
                return {"wants": "visit", "result": "no_directory", "asked": asked,
                        "error": str(exc)}
            else:        # said as the directory writes it, not as typed
                return self._escort(name, clip(found.get("person") or _spoken(answer), 60),
                                    found["office"], asked)
        self.say(self.t("I am sorry, {name}, I cannot find whom you are visiting. The front "
                        "office will help you.", name=name))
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
            self.say(self.t("{person} is in {office}.", person=person, office=office) + " "
                     + self._no_robot(floor))
            return {**outcome, "result": "no_escort", "error": str(exc)}
        task = booked["taskId"]
        robot = task_robot(task)
        outcome.update(task=task, robot=robot)
        self.say(self.t("{person} is in {office}.", person=person, office=office))
        if self._choose("escort", self._yes_no):
            robot = self._still_booked(robot, task)
            if robot is None:
                self.say(self._no_robot(floor))
                return {**outcome, "result": "no_escort", "error": "its robot was lost"}
            self.say(self.t("Please take the elevator; {robot} will meet you at the elevator "
                            "on floor {floor} and take you to {office}.", robot=robot,
                            floor=floor, office=office) if floor else
                     self.t("Please take the elevator; {robot} will meet you at the elevator "
                            "and take you to {office}.", robot=robot, office=office))
            return {**outcome, "robot": robot, "result": "escorted"}
        try:
            status = self.mrtm.call("Escort", "cancelTask", {"taskId": task})["status"]
        except MrtmError as exc:
            self._failed("Escort.cancelTask", exc)
            status = exc.code
        self.say(self.t("Very well, {name}. {office} is yours to find. Have a good visit.",
                        name=name, office=office))
        return {**outcome, "result": "declined", "cancel_status": status}

    # -- a tour -------------------------------------------------------------------------

    def _tour(self, name: str) -> dict:
        returning = self._return_code()     # the visitor's pseudonym from their code, or None
        tour = self._running_tour()
        if tour is not None:
            minutes = max(1, round((self.now() - tour.booked) / 60))
            fill = {"robot": tour.robot, "minutes": self._catalogue.ngettext(
                "{n} minute", "{n} minutes", minutes).format(n=minutes)}
            if self._choose("join", self._yes_no, fill) is not True:
                tour = None
        joined = tour is not None
        interests = self._interests()      # before a guide is booked: bids are on them
        if tour is None:
            tour = self._book(name, interests)
            if tour is None:
                return {"wants": "tour", "result": "no_guide"}
        consent = self._choose("consent", self._yes_no) is True   # no answer: nothing kept
        code = None
        if returning is None and self.codes is not None and \
                self._choose("remember", self._yes_no) is True:
            code = new_code()
        visitor = returning or (self.codes.pseudonym(code) if code else pseudonym())
        profile = profile_args(visitor, interests, consent, **self._profile(name, consent),
                               language=self.language)
        outcome = {"wants": "tour", "visitor": visitor, "interests": interests,
                   "consent": consent, "returning": returning is not None,
                   "return_code": code is not None}
        try:
            meet = self._register(tour, profile)
        except UnknownTask as exc:           # the tour joined ended meanwhile: a new one
            self._failed("TourGuide.registerVisitor", exc)
            self.tours.remove(tour)
            joined, tour = False, self._book(name, interests)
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
            self.say(self._no_guide(name))
            return {**outcome, "result": "no_guide", "error": "its guide was lost"}
        if returning is not None:
            heard = self._heard_before
            self.say(self._catalogue.ngettext(
                "Welcome back! Your guide knows the {n} item you heard before, and tells you "
                "new ones.", "Welcome back! Your guide knows the {n} items you heard before, and "
                "tells you new ones.", heard).format(n=heard) if heard else
                self.t("I have no record of an earlier visit with that code: it was forgotten, "
                       "or that visit was too long ago. Your tour starts afresh."))
            outcome["heard_before"] = heard
        if joined:
            self.say(self.t("Your group is with {robot}; please meet it at {meet}. Enjoy the "
                            "tour!", robot=robot, meet=meet))
        else:
            self.say(self.t("Your guide {robot} will meet you at {meet}. Enjoy the tour!",
                            robot=robot, meet=meet))
        if code is not None:
            self.say(self.t("Your return code is {code}. Please give it at the desk on your "
                            "next visit.", code=show(code)))
        return {**outcome, "result": "tour_joined" if joined else "tour_booked",
                "task": tour.task, "robot": robot, "meet": meet, "booked_by": tour.booked_by}

    def _return_code(self) -> str | None:
        """A returning visitor's pseudonym, from the code they give (asked again while it
        is not one); None for a first visit, or a desk without the team key."""
        if self.codes is None:
            return None
        for attempt in range(TRIES):
            answer = self._ask("return_code", again=attempt > 0)
            if not answer or self.gave_up(answer) or plain(answer) in {
                    w for w, yes in self._yes_no.items() if not yes}:
                return None
            code = parse(answer)
            if code is not None:
                return self.codes.pseudonym(code)
        return None

    def _running_tour(self) -> BookedTour | None:
        """The latest tour this desk booked within the join window that is not over, in
        the visitor's language (a group is toured in one language: a visitor of another is
        booked a guide of their own)."""
        now = self.now()
        self.tours = [t for t in self.tours if t.end > now]
        return next((t for t in reversed(self.tours) if now - t.booked <= self.join_window_s
                     and t.language == self.language), None)

    def _book(self, name: str, interests: Sequence[str]) -> BookedTour | None:
        """A guide for the visitor's group: with bids, the one whose quote wins
        (TourGuide.quote: every free guide asked, the best by Tank's rule); the first free
        when none quotes, or when the winner was taken meanwhile."""
        now = self.now()
        window = {"startPlace": self.tour_start, "start": now,
                  "end": now + self.tour_window_s, "language": self.language}
        guide, booked_by = "", "first_free"
        if self.booking == "bids":
            try:
                guide = self.mrtm.call("TourGuide", "quote", {
                    **window, "interests": ",".join(interests)})["guide"]
            except MrtmError as exc:
                self._failed("TourGuide.quote", exc)
        got = None
        for asked in dict.fromkeys((guide, "")):
            try:
                got = self.mrtm.call("TourGuide", "startTour", {**window, "guide": asked})
                booked_by = "bids" if asked else "first_free"
                break
            except MrtmError as exc:
                self._failed("TourGuide.startTour", exc)
                if not isinstance(exc, (NoProvider, Busy)):
                    break     # it may hold the booking (a Timeout): no other is asked
        if got is None:
            self.say(self._no_guide(name))
            return None
        tour = BookedTour(got["taskId"], task_robot(got["taskId"]), got["meetPlace"], now,
                          now + self.tour_window_s, self.language, booked_by)
        self.tours.append(tour)
        return tour

    def _profile(self, name: str, consent: bool) -> dict:
        """What else the visitor gives, asked only with their consent; a photo when there
        is a camera (else ``profile_args`` draws an avatar)."""
        if not consent:
            return {}
        age = self._ask("age")
        origin = self._ask("origin")
        return {"name": name if name != self.t("visitor") else "",   # not given: none
                "age": age if age.isdigit() else "",
                "origin": "" if self.gave_up(origin) else clip(origin, 60),
                "picture": self.photo()}

    def _register(self, tour: BookedTour, profile: dict) -> str:
        """Hand the visitor to the guide holding ``tour``; where to meet it (and, in
        ``_heard_before``, how many items a returning visitor heard before)."""
        got = self.mrtm.call("TourGuide", "registerVisitor", {"taskId": tour.task, **profile})
        self._heard_before = int(got.get("heardBefore", 0))
        return got["meetPlace"]

    def _not_registered(self, name: str, booked: BookedTour | None, exc: MrtmError) -> None:
        """The guide could not take the visitor: a tour booked for them is cancelled."""
        self._failed("TourGuide.registerVisitor", exc)
        if booked is not None:
            self.tours.remove(booked)
            try:      # a tour is the robot's trip to the meeting place, booked (§6.1)
                self.mrtm.call("Navigation", "cancelTask", {"taskId": booked.task})
            except MrtmError as cancel:
                self._failed("Navigation.cancelTask", cancel)
        self.say(self.t("I am sorry, {name}, I cannot reach your guide just now. Please ask "
                        "me again in a few minutes.", name=name))
        return None

    def _still_booked(self, robot: str, task: str) -> str | None:
        """The robot that holds the booking now, said plainly when it is another; None
        when none does (it is waiting for a free robot, or was given up)."""
        now, state, reason = self.current(task)
        if state in ("waiting", "given_up", "cancelled"):
            self.note(f"booking {task} is {state}: {reason}")
            self.say(self.t("I am sorry: {robot} cannot come after all.", robot=robot))
            return None
        if now and now != robot:
            self.note(f"booking {task} moved to {now}: {reason}")
            self.say(self.t("A change of plan: {robot} cannot come after all; {now} will.",
                            robot=robot, now=now))
            return now
        return robot

    def _interests(self) -> list[str]:
        """The topics the visitor names, asked again for the ones no guide knows."""
        chosen: list[str] = []
        for attempt in range(TRIES):
            answer = self._ask("interests", again=attempt > 0)
            if self.gave_up(answer):
                break
            unknown = []
            listed = answer.replace(";", ",").replace(" and ", ",").replace(
                f" {self.t('and')} ", ",")
            for item in listed.split(","):
                if not item.strip():
                    continue
                topic = self.labels.topic(item, self.language, self.topics)
                if topic is None:
                    unknown.append(clip(item.strip(), 40))
                elif topic not in chosen:
                    chosen.append(topic)
            if not unknown:
                break
            noted = self.t("I have noted {topics}.", topics=self._listed(
                self._names(chosen), "and")) + " " if chosen else ""
            self.say(noted + self.t("I am afraid our guides know nothing about {unknown}; they "
                                    "speak about {topics}.",
                                    unknown=self._listed(unknown, "or"),
                                    topics=self._listed(self._names(self.topics), "and")))
        return chosen

    # -- asking -------------------------------------------------------------------------

    def _choose_language(self) -> None:
        """The visitor's language, from the first answer (English when it names none)."""
        for _ in range(2):
            answer = self._ask("language", question=LANGUAGE)
            language = language_named(answer) if answer else "en"
            if language is not None:
                break
        self.speak_in(language or "en")

    def _ask(self, key: str, again: bool = False, fill: dict | None = None,
             question: str | None = None) -> str:
        if question is None:
            question = self.t((AGAIN if again else QUESTIONS)[key],
                              topics=", ".join(self._names(self.topics)), **(fill or {}))
        self.log(f"TANK: {question}")
        answer = " ".join(self.ask(key, question).split())
        self.log(f"VISITOR: {clip(answer, 200)}")
        return answer

    def _choose(self, key: str, choices: dict, fill: dict | None = None):
        """The choice the visitor's answer names, asking again when it names none; None
        when they never do (or give up)."""
        for attempt in range(TRIES):
            answer = plain(self._ask(key, again=attempt > 0, fill=fill))
            if self.gave_up(answer):
                return None
            if answer in choices:            # a choice of several words ("visita guiada")
                return choices[answer]
            for word in answer.replace(",", " ").split():
                picked = _closest(word, choices)
                if picked is not None:
                    return choices[picked]
        return None

    def _names(self, topics) -> list[str]:
        """The topics as the visitor's language names them."""
        return [self.labels.name(t, self.language) for t in topics]

    def _no_robot(self, floor) -> str:
        return self.t("No robot is free to take you there just now; please take the "
                      "elevator to floor {floor}.", floor=floor) if floor else \
            self.t("No robot is free to take you there just now; please take the elevator.")

    def _no_guide(self, name: str) -> str:
        return self.t("I am sorry, {name}, no tour guide is free right now. Please ask me "
                      "again in a few minutes.", name=name)

    def _listed(self, items, conjunction: str) -> str:
        """``a, b and c`` (or ``or``), in the visitor's language."""
        items = list(items)
        if len(items) <= 1:
            return "".join(items)
        word = self.t("and") if conjunction == "and" else self.t("or")
        return f"{', '.join(items[:-1])} {word} {items[-1]}"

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


def _spoken(name: str) -> str:
    """A name as Tank says it back: "manuela" is "Manuela"."""
    name = clip(name, 60)
    return name.title() if name.islower() or name.isupper() else name
