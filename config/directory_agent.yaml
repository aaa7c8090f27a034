# The directory as its own agent on the team bus; no robot needs to know where it runs.
robot: directory
kind: agent
team_bus: udpm://239.255.76.67:7667?ttl=1
team_key_file: ../build/team.key    # made by make setup (mrtm-keygen); 0600, never committed
lease_s: 6.0
announce_period_s: 2.0
providers:
  Directory: {builtin: directory, table: directory.yaml}
