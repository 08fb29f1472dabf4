"""Placeholder until this sub-command lands."""


def register(subparsers):
    """Add nothing yet."""
