"""The ROS 1 edge: rospy services, parameters and logging live here and nowhere else."""
