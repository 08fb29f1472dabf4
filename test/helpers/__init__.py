"""Shared test helpers (processes, ROS graph utilities)."""
