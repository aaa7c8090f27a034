"""ROS node of a CoBot's tour guide: plans topics, drives, speaks, records tours, and
exchanges participants with the other guides over the team bus.

ROS interface (relative to the robot's namespace):
  action    move_base (move_base_msgs/MoveBaseAction, client): drives to each stop, once
            behaviours/state says the robot is its to drive (its tour holds it, or no task)
  calls     mrtm/Speech/say (mrtm/SpeechSay): speaks, wherever Speech runs
  services  tour_guide/report (mrtm/GuideReport), tour_guide/exchange (mrtm/Exchange),
            tour_guide/TourGuide/registerVisitor (mrtm/TourGuideRegisterVisitor): a visitor
            joins the group (called by the behaviours node, which checks the tour); sealed
            arguments are opened here
  topics    behaviours/state (mrtm/RobotState, in), pose (geometry_msgs/PoseStamped, in)
            tour_guide/path (nav_msgs/Path, latched): the planned stops of the topic
            tour_guide/markers (visualization_msgs/MarkerArray, 1 Hz): the group and topic
            over the robot, the other guides where they are
  LCM       MRTM_COLLAB.<robot> (exchange), MRTM_GUIDE_STATUS (out, 1 Hz and on change),
            MRTM_GUIDE_CMD.<robot> (operator commands from the Robot Guide Interface),
            MRTM_PRIVACY (erasure requests and whom it holds, answered),
            MRTM_GUIDE_RECORD (each item told, out; pictures and wants, both ways)
  params    ~config      the robot's bridge config (robot id, team bus)
            ~topics      topics this guide knows (list)
            ~content     Turtle file(s) with the building's content (list or one path)
            ~group       YAML of the starting group (mrtm.tour.group)
            ~answers     YAML {participant id or name: {origin, city}}: what visitors
                         joining later answer when asked
            ~start_place where the guide starts (default Elevator-1)
            ~building    building YAML (default: the package's config/building.yaml)
            ~strategy    interests | own_knowledge | others_knowledge (default own_knowledge)
            ~exchange_on proximity | start | both | never (default proximity)
            ~mode        take | give (default take)
            ~retention_s seconds a visitor's data is kept after their tour here ended
                         (default 3600); an erasure request (MRTM_PRIVACY) acts at once
            ~autostart   start touring at once (default true)
"""
from __future__ import annotations

import logging
import sys
import threading

import rospy
import yaml
from nav_msgs.msg import Path
from visualization_msgs.msg import MarkerArray

from mrtm.behaviours.cobot import BUSY, WAIT, drive_verdict
from mrtm.bridge.config import load_config
from mrtm.catalogue import method
from mrtm.core.clock import WallClock
from mrtm.teambus import codec
from mrtm.kb import KnowledgeBase
from mrtm.teambus.listeners import GuideLink
from mrtm.teambus.transports import open_config_bus, sealer_of
from mrtm.planner import Floorplan
from mrtm.ros import params
from mrtm.ros.markers import guide_markers, planned_path
from mrtm.ros.navigation import ActionBase
from mrtm.ros.services import offer, request_from_args, service_name, srv_class
from mrtm.tour import GuideSettings, TourGuideApp
from mrtm.tour.group import load_group
from mrtm.tour.visitors import registration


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


def main(argv=None) -> None:
    from mrtm.srv import Exchange, ExchangeResponse, GuideReport, GuideReportResponse

    argv = rospy.myargv(sys.argv if argv is None else argv)
    rospy.init_node("tour_guide")
    logging.getLogger("mrtm").setLevel(logging.INFO)
    config = load_config(rospy.get_param("~config", argv[1] if len(argv) > 1 else ""))
    robot = config.robot
    kb = KnowledgeBase(robot=robot)
    for path in _list(rospy.get_param("~content", [])):
        kb.load(path)
    places = Floorplan(kb.locations())
    group, answers = load_group(rospy.get_param("~group")) if rospy.has_param("~group") \
        else ([], {})
    if rospy.has_param("~answers"):       # answers of visitors who join later
        with open(rospy.get_param("~answers")) as f:
            answers.update({k: dict(v) for k, v in (yaml.safe_load(f) or {}).items()})
    settings = GuideSettings(strategy=rospy.get_param("~strategy", "own_knowledge"),
                             exchange_on=rospy.get_param("~exchange_on", "proximity"),
                             mode=rospy.get_param("~mode", "take"),
                             retention_s=float(rospy.get_param("~retention_s", 3600.0)))
    transport = open_config_bus(config, f"{robot}-guide")
    building = params.building()
    start_place = rospy.get_param("~start_place", "Elevator-1")
    base = ActionBase(building, WallClock(), start_place)
    holds = [""]                        # the tour the robot holds, once the app is there
    drive = _DriveGate(robot, base, lambda task_id: holds.__setitem__(0, task_id))
    say_m = method("Speech", "say")
    say_srv = rospy.ServiceProxy("mrtm/Speech/say", srv_class(say_m))

    def say(text):
        rospy.loginfo("%s says: %s", robot, text)
        try:
            res = say_srv(request_from_args(say_m, {"message": text}))
            if not res.success:
                rospy.logwarn("%s: Speech.say: %s", robot, res.error)
        except rospy.ServiceException as exc:
            rospy.logwarn("%s: Speech.say unavailable: %s", robot, exc)

    def ask(pid, key, question):        # a simulated visitor answers by id or by name
        with app.lock:
            name = kb.participant(pid).profile.get("name", "")
        return (answers.get(pid) or answers.get(name) or {}).get(key, "")

    link = GuideLink(transport, robot)
    app = TourGuideApp(robot, kb, rospy.get_param("~topics", []), places,
                       start_place, drive, say, ask, link.send,
                       link.publish, lambda p: places.get(p).floor if p in places else 0,
                       settings)
    app.records.publish = link.publish_record
    for p in group:
        app.admit(p)
    path_pub = rospy.Publisher("tour_guide/path", Path, queue_size=1, latch=True)
    markers_pub = rospy.Publisher("tour_guide/markers", MarkerArray, queue_size=1)
    plan: list[str] = []

    def on_plan(places):
        plan[:] = places
        path_pub.publish(planned_path(building, places))

    app.on_plan = on_plan

    def on_command(cmd):
        rospy.loginfo("%s: operator command %s: %s", robot, cmd.id or cmd.command,
                      app.command(cmd))
        link.publish(app.status())

    link.attach(app.handle, app.on_status, on_command, app.on_privacy, app.on_record)
    register_m, sealer = method("TourGuide", "registerVisitor"), sealer_of(transport)

    def register(args):
        visitor, picture = registration(codec.open_args(register_m, args, sealer))
        meet = app.register(visitor, picture)
        rospy.loginfo("%s: %s joined the group (tour %s)", robot, visitor.id, args["taskId"])
        link.publish(app.status())
        return {"meetPlace": meet}

    offer(register_m, service_name("tour_guide", register_m), register)

    def report(req):
        return GuideReportResponse(
            members=list(app.members()),
            knowledge=sorted(kb.knowledge(req.participant)) if req.participant else [],
            deltas_sent=list(app.context.deltas_sent), told=app.told_count,
            exchanges=app.exchanges, topic=app.topic or "")

    def exchange(req):
        before = app.exchanges
        app._met.clear()
        app.maybe_exchange(at_start=req.all)
        return ExchangeResponse(app.exchanges - before)

    rospy.Service("tour_guide/report", GuideReport, report)
    rospy.Service("tour_guide/exchange", Exchange, exchange)
    stop = threading.Event()
    rospy.on_shutdown(stop.set)
    base.wait_for_server(30.0)
    if rospy.get_param("~autostart", True):
        threading.Thread(target=app.run, args=(stop,), daemon=True, name="tour").start()
    rospy.loginfo("tour guide %s: %d participants, %d content items, strategy %s", robot,
                  len(group), len(app.context.contents), settings.strategy)
    rate = rospy.Rate(20)
    beat = 0
    while not rospy.is_shutdown():
        app.tour = holds[0]
        app.tick()
        beat += 1
        if beat % 20 == 0:
            status = app.status()
            link.publish(status)
            want = app.records.want(app.pictures_named())
            if want is not None:
                link.publish_record(want)
            with app.lock:
                peers = list(app.peers.values())
            markers_pub.publish(guide_markers(status, peers, building, plan[1:]))
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
    transport.close()
