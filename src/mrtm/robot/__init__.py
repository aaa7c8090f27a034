"""The simulated CoBot: the building graph, a robot base moving in simulated time, and
the escort behaviour's logic. No ROS here; the behaviour nodes wrap these objects."""
