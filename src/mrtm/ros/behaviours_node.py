"""ROS node of a CoBot's own behaviours over its simulated base.

ROS interface (names relative to the robot's namespace):
  services  behaviours/Navigation/goto, behaviours/Navigation/cancelTask,
            behaviours/Escort/escort, behaviours/Escort/cancelTask,
            behaviours/TourGuide/startTour       (mrtm/<Interface><Method>)
            behaviours/visitor_arrived           (mrtm/VisitorArrived)
            behaviours/drive_to                  (mrtm/DriveTo), for the robot's own guide
  topics    behaviours/pose   (mrtm/RobotPose, 5 Hz)
            behaviours/state  (mrtm/RobotState, latched, on every booking change)
  params    ~robot        robot id (default: the namespace's last part)
            ~building     building YAML (default: the package's config/building.yaml)
            ~start_place  where the robot starts (default: Elevator-1)
            ~speed        m/s (default 1.0)
            ~time_scale   simulated seconds per wall second (default 1.0; a demo's
                          MRTM_SIM_EPOCH / MRTM_TIME_SCALE environment wins)
            ~visitor_wait seconds an escort waits for its visitor (default 300)
"""
from __future__ import annotations

import rospy

from mrtm.behaviours.cobot import CobotBehaviours
from mrtm.catalogue import method
from mrtm.core.clock import shared_sim_clock
from mrtm.paths import config_path
from mrtm.robot.building import Building
from mrtm.ros.services import offer, service_name


def robot_id_param() -> str:
    default = rospy.get_namespace().strip("/").split("/")[-1] or "cobot"
    return rospy.get_param("~robot", default)


def main(argv=None) -> None:
    from mrtm.msg import RobotPose, RobotState
    from mrtm.srv import DriveTo, DriveToResponse, VisitorArrived, VisitorArrivedResponse

    rospy.init_node("behaviours")
    robot = robot_id_param()
    building = Building.from_yaml(rospy.get_param("~building", str(config_path("building.yaml"))))
    clock = shared_sim_clock(float(rospy.get_param("~time_scale", 1.0)))
    cobot = CobotBehaviours(robot, building, clock, rospy.get_param("~start_place", "Elevator-1"),
                            float(rospy.get_param("~speed", 1.0)),
                            float(rospy.get_param("~visitor_wait", 300.0)))
    state_pub = rospy.Publisher("behaviours/state", RobotState, queue_size=10, latch=True)
    pose_pub = rospy.Publisher("behaviours/pose", RobotPose, queue_size=10)

    def publish_state():
        tasks = cobot.tasks()
        state_pub.publish(RobotState(stamp=rospy.Time.now(), robot=robot,
                                     available=cobot.available(),
                                     task_ids=[t.id for t in tasks],
                                     task_kinds=[t.kind for t in tasks],
                                     task_places=[t.place for t in tasks]))

    cobot.on_change = publish_state
    handlers = {
        ("Navigation", "goto"): lambda a: cobot.goto(**a),
        ("Navigation", "cancelTask"): lambda a: cobot.cancel_task(**a),
        ("Escort", "escort"): lambda a: cobot.escort(**a),
        ("Escort", "cancelTask"): lambda a: cobot.cancel_task(**a),
        ("TourGuide", "startTour"): lambda a: cobot.start_tour(**a),
    }
    services = [offer(method(i, n), service_name("behaviours", method(i, n)), h)
                for (i, n), h in handlers.items()]

    def on_visitor(req):
        try:
            cobot.visitor_arrived(req.taskId)
            return VisitorArrivedResponse(True, "")
        except Exception as exc:  # an unknown task is an answer, not a crash
            return VisitorArrivedResponse(False, str(exc))

    services.append(rospy.Service("behaviours/visitor_arrived", VisitorArrived, on_visitor))

    def on_drive(req):
        try:
            arrived = cobot.drive(req.place)
            return DriveToResponse(arrived, "" if arrived else "stopped before arriving")
        except Exception as exc:  # an unknown place or a busy robot is an answer
            return DriveToResponse(False, str(exc))

    services.append(rospy.Service("behaviours/drive_to", DriveTo, on_drive))
    cobot.start()
    publish_state()
    rospy.loginfo("%s behaviours up at %s", robot, cobot.pose().place)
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
