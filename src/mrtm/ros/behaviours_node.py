"""ROS node of a CoBot's own behaviours: its bookings, carried out through ``move_base``.

Every trip (a goto, an escort's two legs, a tour's way to its meeting place) is a goal of
the ``move_base`` action, served by the simulated base (``rosrun mrtm base``) or, remapped,
by a real robot's navigation stack; cancelling a booking cancels its goal.

ROS interface (names relative to the robot's namespace):
  services  behaviours/Navigation/goto, behaviours/Navigation/cancelTask,
            behaviours/Escort/escort, behaviours/Escort/cancelTask,
            behaviours/TourGuide/startTour,
            behaviours/TourGuide/registerVisitor (mrtm/<Interface><Method>): a visitor for a
              tour this robot holds, handed to its tour guide (tour_guide/TourGuide/...)
            behaviours/TourGuide/quote: when this robot can meet a group (its position,
              bookings and the building's distances at the base's ~speed, base/speed),
              with its tour guide's coverage of the group's interests
            behaviours/visitor_arrived           (mrtm/VisitorArrived)
  action    move_base (move_base_msgs/MoveBaseAction, client)
  topics    pose              (geometry_msgs/PoseStamped, in): where the base is, in map
            behaviours/pose   (mrtm/RobotPose, out, 5 Hz): the nearest place, for the MRTM
            behaviours/state  (mrtm/RobotState, latched, on every booking or phase change)
            building_markers  (visualization_msgs/MarkerArray, latched): the building
  params    ~robot        robot id (default: the namespace's last part)
            ~building     building YAML (default: the package's config/building.yaml)
            ~start_place  where the robot is until the base says (default: Elevator-1)
            ~time_scale   simulated seconds per wall second (default 1.0; a demo's
                          MRTM_SIM_EPOCH / MRTM_TIME_SCALE environment wins)
            ~visitor_wait seconds an escort waits for its visitor (default 300)
            ~server_wait  seconds a trip waits for a move_base server (default 10)
"""
from __future__ import annotations

import time

import rospy
from visualization_msgs.msg import MarkerArray

from mrtm.robot.building import START_PLACE
from mrtm.behaviours.cobot import CobotBehaviours
from mrtm.catalogue import bind, method
from mrtm.core.clock import shared_sim_clock
from mrtm.core.deadlines import left, of_call
from mrtm.core.errors import ProviderFailed
from mrtm.ros import params
from mrtm.ros.markers import building_markers
from mrtm.ros.navigation import ActionBase
from mrtm.ros.providers import RosServiceProvider, Watchdog
from mrtm.ros.services import at_once, offer, service_name


def _tour_guide(robot: str, cobot: CobotBehaviours, watchdog: Watchdog):
    """registerVisitor: the tour must be this robot's and not over; then its tour guide
    node takes the visitor (their data as it came: it opens what is sealed), by the call's
    deadline less a hop."""
    m = method("TourGuide", "registerVisitor")
    name = service_name("tour_guide", m)
    guide = RosServiceProvider("tour_guide", watchdog)

    def to_guide(args, deadline):
        try:
            rospy.wait_for_service(name, timeout=min(1.0, left(deadline, time.time())))
        except rospy.ROSException:
            raise ProviderFailed(f"{robot} runs no tour guide to take the visitor "
                                 f"({rospy.resolve_name(name)})") from None
        return guide(m, args, deadline)

    def register(args, deadline):
        return cobot.register_visitor(args, of_call(time.time(), m.deadline_s, deadline),
                                      to_guide)
    return register


def _quote(robot: str, cobot: CobotBehaviours, watchdog: Watchdog):
    """quote: the robot's arrival at the meeting place, with its tour guide node's
    coverage of the group (a CoBot without a guide gives no quote), by the deadline."""
    m = method("TourGuide", "quote")
    name = service_name("tour_guide", m)
    guide = RosServiceProvider("tour_guide", watchdog)

    def quote(args, deadline):
        deadline = of_call(time.time(), m.deadline_s, deadline)
        try:
            rospy.wait_for_service(name, timeout=max(0.01, min(0.5, left(deadline, time.time()))))
        except rospy.ROSException:
            raise ProviderFailed(f"{robot} runs no tour guide to quote "
                                 f"({rospy.resolve_name(name)})") from None
        coverage = guide(m, args, deadline)["coverage"]
        return cobot.quote(args["startPlace"], args["start"], args["end"], coverage)
    return quote


def main(argv=None) -> None:
    from mrtm.msg import RobotPose, RobotState
    from mrtm.srv import VisitorArrived, VisitorArrivedResponse

    rospy.init_node("behaviours")
    robot, building = params.robot_id(), params.building()
    clock = shared_sim_clock(float(rospy.get_param("~time_scale", 1.0)))
    start = rospy.get_param("~start_place", START_PLACE)
    base = ActionBase(building, clock, start,
                      server_timeout_s=float(rospy.get_param("~server_wait", 10.0)))
    cobot = CobotBehaviours(robot, building, clock, start,
                            visitor_wait_s=float(rospy.get_param("~visitor_wait", 300.0)),
                            base=base, speed_mps=float(rospy.get_param("base/speed", 1.0)))
    state_pub = rospy.Publisher("behaviours/state", RobotState, queue_size=10, latch=True)
    pose_pub = rospy.Publisher("behaviours/pose", RobotPose, queue_size=10)
    rospy.Publisher("building_markers", MarkerArray, queue_size=1, latch=True).publish(
        building_markers(building))

    def publish_state():
        tasks = cobot.tasks()
        task, kind, phase = cobot.activity()
        state_pub.publish(RobotState(stamp=rospy.Time.now(), robot=robot,
                                     available=cobot.available(),
                                     task_ids=[t.id for t in tasks],
                                     task_kinds=[t.kind for t in tasks],
                                     task_places=[t.place for t in tasks],
                                     active_task=task, active_kind=kind, active_phase=phase))

    cobot.on_change = publish_state
    # a visitor is registered by the tour guide node, once this robot's tour is checked
    services = [offer(m, service_name("behaviours", m), at_once(handler))
                for interface, names in (("Navigation", None), ("Escort", None),
                                         ("TourGuide", ["startTour"]))
                for m, handler in bind(interface, cobot, names).items()]
    register = method("TourGuide", "registerVisitor")
    # a guide that hangs holds each call to it until that call's deadline, no longer
    watchdog = Watchdog()
    services.append(offer(register, service_name("behaviours", register),
                          _tour_guide(robot, cobot, watchdog)))
    quote = method("TourGuide", "quote")
    services.append(offer(quote, service_name("behaviours", quote), _quote(
        robot, cobot, watchdog)))

    def on_visitor(req):
        try:
            cobot.visitor_arrived(req.taskId)
            return VisitorArrivedResponse(True, "")
        except Exception as exc:  # an unknown task is an answer, not a crash
            return VisitorArrivedResponse(False, str(exc))

    services.append(rospy.Service("behaviours/visitor_arrived", VisitorArrived, on_visitor))
    cobot.start()
    publish_state()
    rospy.loginfo("%s behaviours up at %s, driving through %s", robot, cobot.pose().place,
                  rospy.resolve_name("move_base"))
    rate = rospy.Rate(5)
    while not rospy.is_shutdown():
        p = cobot.pose()
        pose_pub.publish(RobotPose(stamp=rospy.Time.now(), robot=robot, place=p.place,
                                   floor=p.floor, x=p.x, y=p.y, moving=p.moving))
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
    cobot.stop()
