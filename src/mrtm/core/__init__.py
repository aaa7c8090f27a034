"""The MRTM core: errors, registry, locator, calls, scheduler and clocks.

Pure Python: nothing here imports rospy or lcm, and time comes in as arguments or an
injected clock, so every rule is unit-testable. The ROS and LCM adapters are handed these
objects.
"""
