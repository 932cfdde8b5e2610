"""Trajectory smoother and scenarios, ROS-free core."""
