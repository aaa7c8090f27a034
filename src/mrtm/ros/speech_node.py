"""ROS node serving Speech.say: logs the message, speaks it to WAV files with espeak-ng.

ROS interface:
  service  behaviours/Speech/say   (mrtm/SpeechSay)
  param    ~wav_dir   folder for the WAV files (default: none, log only)
  param    ~config    the robot's bridge config: its team key opens sealed sentences
"""
from __future__ import annotations

import rospy

from mrtm.behaviours.speech import Speaker
from mrtm.bridge.config import load_config
from mrtm.catalogue import bind
from mrtm.ros.services import at_once, offer, service_name
from mrtm.wire.opener import config_sealer


def main(argv=None) -> None:
    rospy.init_node("speech")
    robot = rospy.get_namespace().strip("/").split("/")[-1] or "robot"
    config = rospy.get_param("~config", "")
    speaker = Speaker(robot, rospy.get_param("~wav_dir", "") or None,
                      sealer=config_sealer(load_config(config)) if config else None)
    for m, handler in bind("Speech", speaker).items():
        offer(m, service_name("behaviours", m), at_once(handler))
    rospy.spin()
