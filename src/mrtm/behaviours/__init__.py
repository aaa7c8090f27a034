"""Behaviours a robot performs itself (the MRTM's task providers), as plain Python."""
