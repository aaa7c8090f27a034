"""ROS node of a CoBot's tour guide: plans topics, drives, speaks, records tours, and
exchanges participants with the other guides over the team bus.

ROS interface (relative to the robot's namespace):
  action    move_base (move_base_msgs/MoveBaseAction, client): drives to each stop, once
            behaviours/state says the robot is its to drive (its tour holds it, or no task)
  calls     mrtm/Speech/say (mrtm/SpeechSay): speaks, wherever Speech runs
  services  tour_guide/report (mrtm/GuideReport), tour_guide/exchange (mrtm/Exchange),
            tour_guide/TourGuide/quote (mrtm/TourGuideQuote): the share of the group's
              interests in its language this guide can tell (the behaviours node answers
              the team's quote with it),
            tour_guide/TourGuide/registerVisitor (mrtm/TourGuideRegisterVisitor): a visitor
            joins the group (called by the behaviours node, which checks the tour); sealed
            arguments are opened here; answered once every live guide knows the visitor
            (Busy, the admission withdrawn, if that takes over 3 s)
  topics    behaviours/state (mrtm/RobotState, in), pose (geometry_msgs/PoseStamped, in)
            tour_guide/path (nav_msgs/Path, latched): the planned stops of the topic
            tour_guide/markers (visualization_msgs/MarkerArray, 1 Hz): the group and topic
            over the robot, the other guides where they are
  LCM       MRTM_COLLAB.<robot> (exchange), MRTM_GUIDE_STATUS (out, 1 Hz and on change),
            MRTM_GUIDE_CMD.<robot> (operator commands from the Robot Guide Interface),
            MRTM_PRIVACY (erasure requests and whom it holds, answered),
            MRTM_GUIDE_RECORD (each item told, out; pictures and wants, both ways),
            MRTM_CONTENT (operators' content changes, taken when the roster's operator
            signed them, and passed on; what this guide has, every 10 s)
  params    ~config      the robot's bridge config (robot id, team bus)
            ~topics      topics this guide knows (list)
            ~content     Turtle file(s) with the building's content (list or one path)
            ~group       YAML of the starting group (mrtm.tour.group)
            ~answers     YAML {participant id or name: {origin, city}}: what visitors
                         joining later answer when asked
            ~start_place where the guide starts (default Elevator-1)
            ~building    building YAML (default: the package's config/building.yaml)
            ~autostart   start touring at once (default true)
            ~content_log a file the content changes taken are kept in, read back at start
                         (default none: a restarted guide has them from the others)
            and the fields of mrtm.tour.GuideSettings, with its defaults: ~strategy (a
            registered matching strategy), ~exchange_on (proximity | start | both | never),
            ~mode (take | give), ~detail_threshold, ~transfer_cost, ~keep_one,
            ~retention_s (seconds a visitor's data is kept after their tour here ended; an
            erasure request on MRTM_PRIVACY acts at once)
  The guide plans on the building graph's distances, the ones its base drives.
"""
from __future__ import annotations

import logging
import sys
import threading
import time

import rospy
import yaml
from nav_msgs.msg import Path
from visualization_msgs.msg import MarkerArray

from mrtm.robot.building import START_PLACE
from mrtm.behaviours.cobot import BUSY, WAIT, drive_verdict
from mrtm.bridge.config import load_config
from mrtm.catalogue import method
from mrtm.core.clock import WallClock
from mrtm.core.deadlines import left, of_call
from mrtm.kb import KnowledgeBase
from mrtm.ros import params
from mrtm.ros.markers import guide_markers, planned_path
from mrtm.ros.navigation import ActionBase
from mrtm.ros.services import offer, request_from_args, service_name, srv_class
from mrtm.robot.distances import BuildingDistances
from mrtm.tour import GuideSettings, TourGuideApp
from mrtm.tour.group import load_group
from mrtm.kb.changes import roster_verifier
from mrtm.tour.content import GuideContent
from mrtm.tour.guide import CONFIRM_WAIT_S
from mrtm.tour.visitors import registration
from mrtm.wire import codec
from mrtm.wire.listeners import GuideLink
from mrtm.wire.opener import open_config_bus


def _list(value):
    return [value] if isinstance(value, str) else list(value or [])


class _DriveGate:
    """Drives through ``base`` when behaviours/state says the robot is the guide's to drive
    (``drive_verdict``): waits while its tour is on its way to the meeting place, refuses
    while an escort or a booked trip is under way. ``on_tour(task_id)`` is told the tour
    the robot holds (the first booked, "" for none) on every state."""

    def __init__(self, robot: str, base: ActionBase, on_tour=lambda task_id: None):
        from mrtm.msg import RobotState
        self.robot, self.base, self.on_tour = robot, base, on_tour
        self._active = ("", "", "")
        self._changed = threading.Condition()
        self._sub = rospy.Subscriber("behaviours/state", RobotState, self._on_state,
                                     queue_size=10)

    def _on_state(self, msg) -> None:
        with self._changed:
            self._active = (msg.active_task, msg.active_kind, msg.active_phase)
            self._changed.notify_all()
        self.on_tour(next((t for t, k in zip(msg.task_ids, msg.task_kinds) if k == "tour"), ""))

    def __call__(self, place: str) -> bool:
        with self._changed:
            while (verdict := drive_verdict(*self._active[1:])) == WAIT \
                    and not rospy.is_shutdown():
                self._changed.wait(0.5)
            task = self._active[0]
        if verdict == BUSY:
            rospy.logwarn("%s: not driving to %s: the robot is carrying out %s", self.robot,
                          place, task)
            return False
        return self.base.travel(place)


class TourGuideNode:
    """The node: :meth:`setup` reads the parameters and builds the guide, its base, its
    bus link, publishers and services; :meth:`spin` runs it until shutdown."""

    def __init__(self, argv):
        self.argv = argv
        self.plan: list[str] = []
        self.holds = ""                 # the tour the robot holds, as behaviours/state says

    def setup(self) -> None:
        argv = self.argv
        config = load_config(rospy.get_param("~config", argv[1] if len(argv) > 1 else ""))
        self.robot = robot = config.robot
        self.settings = GuideSettings.from_params(lambda k, d: rospy.get_param(f"~{k}", d))
        self.kb = kb = KnowledgeBase(robot=robot)
        for path in _list(rospy.get_param("~content", [])):
            kb.load(path)
        self.group, self.answers = load_group(rospy.get_param("~group")) \
            if rospy.has_param("~group") else ([], {})
        if rospy.has_param("~answers"):       # answers of visitors who join later
            with open(rospy.get_param("~answers")) as f:
                self.answers.update({k: dict(v) for k, v in (yaml.safe_load(f) or {}).items()})
        self.building = params.building()
        places = BuildingDistances(self.building)
        start_place = rospy.get_param("~start_place", START_PLACE)
        self.base = ActionBase(self.building, WallClock(), start_place)
        self.bus = open_config_bus(config, f"{robot}-guide")
        self.transport, self.sealer = self.bus.transport, self.bus.sealer
        self.link = GuideLink(self.transport, robot, self.sealer)
        self.say_m = method("Speech", "say")
        self.say_srv = rospy.ServiceProxy("mrtm/Speech/say", srv_class(self.say_m))
        drive = _DriveGate(robot, self.base, lambda task_id: setattr(self, "holds", task_id))
        self.app = app = TourGuideApp(
            robot, kb, rospy.get_param("~topics", []), places, start_place, drive, self.say,
            self.ask, self.link.send, self.link.publish,
            lambda p: places.floor(p) if p in places else 0, self.settings,
            languages=config.languages)
        app.records.publish = self.link.publish_record
        app.visitor_data.publish = self.link.publish_privacy
        for p in self.group:
            app.admit(p)
        self.path_pub = rospy.Publisher("tour_guide/path", Path, queue_size=1, latch=True)
        self.markers_pub = rospy.Publisher("tour_guide/markers", MarkerArray, queue_size=1)
        app.on_plan = self.on_plan
        self.content = GuideContent(app, roster_verifier(self.bus.roster),
                                    self.link.publish_content,
                                    rospy.get_param("~content_log", "") or None)
        self.content.report = rospy.loginfo
        self.link.attach(app.handle, app.on_status, self.on_command, app.on_privacy,
                         app.on_record, self.content.handle)
        self.content.start()
        self.register_m = method("TourGuide", "registerVisitor")
        offer(self.register_m, service_name("tour_guide", self.register_m), self.register)
        quote = method("TourGuide", "quote")
        offer(quote, service_name("tour_guide", quote), self.quote)
        from mrtm.srv import Exchange, GuideReport
        rospy.Service("tour_guide/report", GuideReport, self.report)
        rospy.Service("tour_guide/exchange", Exchange, self.exchange)

    def say(self, text: str, language: str) -> None:
        rospy.logdebug("%s says a sentence of %d characters in %s", self.robot, len(text),
                       language)
        try:
            # sealed here, opened where it is spoken: the MRTMs between only route it
            res = self.say_srv(request_from_args(self.say_m, codec.seal_args(
                self.say_m, {"message": text, "language": language}, self.sealer)))
            if not res.success:
                rospy.logwarn("%s: Speech.say: %s", self.robot, res.error)
        except rospy.ServiceException as exc:
            rospy.logwarn("%s: Speech.say unavailable: %s", self.robot, exc)

    def ask(self, pid: str, key: str, question: str) -> str:
        """A simulated visitor's answer (``~answers``, by id or by name)."""
        with self.app.lock:
            name = self.kb.participant(pid).profile.get("name", "")
        return (self.answers.get(pid) or self.answers.get(name) or {}).get(key, "")

    def on_plan(self, places) -> None:
        self.plan[:] = places
        self.path_pub.publish(planned_path(self.building, places))

    def on_command(self, cmd) -> None:
        rospy.loginfo("%s: operator command %s: %s", self.robot, cmd.id or cmd.command,
                      self.app.command(cmd))
        self.link.publish(self.app.status())

    def register(self, args, deadline) -> dict:
        """TourGuide.registerVisitor, once the behaviours node checked the tour; answered
        by the call's deadline (Busy, the admission withdrawn, when it cannot be confirmed
        by then)."""
        visitor, picture = registration(codec.open_args(self.register_m, args, self.sealer))
        meet = self.app.register(visitor, picture)
        deadline = of_call(time.time(), self.register_m.deadline_s, deadline)
        # acknowledged once it would survive this robot
        self.app.confirm(visitor.id, min(CONFIRM_WAIT_S, left(deadline, time.time())))
        rospy.loginfo("%s: %s joined the group (tour %s)", self.robot, visitor.id,
                      args["taskId"])
        self.link.publish(self.app.status())
        return {"meetPlace": meet, "heardBefore": self.app.heard_before.get(visitor.id, 0)}

    def quote(self, args, deadline) -> dict:
        """TourGuide.quote's coverage (the behaviours node adds when the robot can come)."""
        interests = {t.strip() for t in args["interests"].split(",") if t.strip()}
        return {"guide": self.robot, "coverage": self.app.offer(interests, args["language"]),
                "arrival": args["start"]}

    def report(self, req):
        from mrtm.srv import GuideReportResponse
        app = self.app
        return GuideReportResponse(
            members=list(app.members()),
            knowledge=sorted(self.kb.knowledge(req.participant)) if req.participant else [],
            deltas_sent=list(app.context.deltas_sent), told=app.told_count,
            exchanges=app.exchanges, topic=app.topic or "")

    def exchange(self, req):
        from mrtm.srv import ExchangeResponse
        return ExchangeResponse(self.app.exchange_now(everyone=req.all))

    def spin(self) -> None:
        app = self.app
        stop = threading.Event()
        rospy.on_shutdown(stop.set)
        self.base.wait_for_server(30.0)
        if rospy.get_param("~autostart", True):
            threading.Thread(target=app.run, args=(stop,), daemon=True, name="tour").start()
        rospy.loginfo("tour guide %s: %d participants, %d content items, strategy %s",
                      self.robot, len(self.group), len(app.context.contents),
                      self.settings.strategy)
        rate = rospy.Rate(20)
        beat = 0
        while not rospy.is_shutdown():
            app.tour = self.holds
            app.tick()
            self.content.tick()
            beat += 1
            if beat % 20 == 0:
                status = app.status()
                self.link.publish(status)
                want = app.records.want(app.pictures_named())
                if want is not None:
                    self.link.publish_record(want)
                with app.lock:
                    peers = list(app.peers.values())
                self.markers_pub.publish(guide_markers(status, peers, self.building,
                                                       self.plan[1:]))
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                break
        self.transport.close()


def main(argv=None) -> None:
    argv = rospy.myargv(sys.argv if argv is None else argv)
    rospy.init_node("tour_guide")
    logging.getLogger("mrtm").setLevel(logging.INFO)
    node = TourGuideNode(argv)
    node.setup()
    node.spin()
