# Bridge config of Tank, the receptionist: an LCM robot with no ROS. Its apps and its
# own behaviours (speech) talk to its MRTM on Tank's local LCM bus.
robot: tank
kind: receptionist
team_bus: udpm://239.255.76.67:7667?ttl=1
team_key_file: ../build/team.key    # made by make setup (mrtm-keygen); 0600, never committed
local_bus: udpm://239.255.76.68:7668?ttl=0
local_prefix: TANK_
lease_s: 6.0
announce_period_s: 2.0
ack_timeout_s: 0.5
languages: [en, es, fr]           # its desk and speech speak each (mrtm.core.languages)
deadlines:
  Speech.say: 15
providers:
  Speech: {lcm: speech}           # mrtm-lcm-speech --target speech on local_bus
