"""Live view: the Foxglove bridge of the running graph, its 3D scene in ROS frames, and
generated layouts."""
