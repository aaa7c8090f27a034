# Bridge config of CoBot 2: a ROS robot; its own behaviours are ROS services.
robot: cobot2
kind: companion
team_bus: udpm://239.255.76.67:7667?ttl=1
team_key_file: ../build/team.key    # made by make setup (mrtm-keygen); 0600, never committed
lease_s: 6.0
announce_period_s: 2.0
ack_timeout_s: 0.5
languages: [en, fr]     # what its guide speaks (a group of another language goes elsewhere)
providers:
  Navigation: {ros: behaviours}   # behaviours/Navigation/goto, .../cancelTask
  Escort: {ros: behaviours}
  TourGuide: {ros: behaviours}
