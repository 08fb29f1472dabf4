"""Comfort messages grouped in rounds: a node publishes a round's locations one by one."""


def last_whole_round(comfort: list) -> dict:
    """{location: RideComfort} of the newest round received (or recorded) whole: a node stopped
    while it published a round leaves only part of it (seen: the seat's figures of the last
    round without the head's and the torso's, or without the floor's)."""
    rounds: dict = {}
    for m in comfort:
        rounds.setdefault((m.header.stamp.sec, m.header.stamp.nanosec), {})[m.location] = m
    locations = set().union(*rounds.values())
    return next(r for _, r in sorted(rounds.items(), reverse=True) if set(r) == locations)
