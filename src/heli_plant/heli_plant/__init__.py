"""TMAN-like helicopter plant (ROS-free core): state layout, rotations, vehicle data, model.

Frames: NED inertial (N), FRD body (B), 3-2-1 Euler angles. SI units and radians inside.
The ROS node (a later piece) only adapts messages to the functions of this package.
"""
