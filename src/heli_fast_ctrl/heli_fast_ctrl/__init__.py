"""Fast time-scale (attitude) controller, ROS-free core (see :mod:`heli_fast_ctrl.law`)."""
