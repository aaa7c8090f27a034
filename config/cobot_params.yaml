# The private parameters of a CoBot's nodes, by node name. launch_scripts/cobot.launch loads
# this file into the robot's namespace (so /cobot1/base/speed ...); by hand:
#   rosparam load config/cobot_params.yaml /cobot1
# The robot id, start place, time scale, bridge config, content, topics and strategy are
# launch args. Copy this file and pass it as params:=FILE to change the rest.
base:
  speed: 1.0                # m/s in simulated time
  rate: 10.0                # Hz of pose, odom and tf
behaviours:
  visitor_wait: 300.0       # simulated seconds an escort waits for its visitor
  server_wait: 10.0         # seconds a trip waits for a move_base server to answer
mrtm:
  diagnostics:              # /diagnostics: WARN and ERROR thresholds (see mrtm.ros.diagnostics)
    drops_warn: 1           # team-bus messages dropped within window_s
    drops_error: 100
    window_s: 10.0
    min_robots: 0           # WARN when fewer other robots are in the registry
    lease_warn_ratio: 0.25  # WARN when a robot's lease left falls below this share of it
    pending_warn: 50        # calls waiting for a reply
    pending_error: 500
tour_guide:
  exchange_on: proximity    # proximity | start | both | never
  mode: take                # take | give
  retention_s: 3600.0       # a visitor is forgotten this long after their tour ended
  return_retention_s: 7776000.0  # what a returning visitor heard: 90 days after last heard
  autostart: true
