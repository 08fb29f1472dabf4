"""Seated-occupant vibration model (Muksian & Nash 1974) for ROS 2 Jazzy."""
