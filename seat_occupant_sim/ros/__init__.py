"""ROS 2 layer: the node, its parameters, message conversions, diagnostics, recorder, player."""
