"""Slow time-scale (position) controller, ROS-free core (see :mod:`heli_slow_ctrl.law`)."""
