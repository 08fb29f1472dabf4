"""QoS profiles in the YAML form rosbag2 (metadata version 9, Jazzy) stores per topic.

``ros2 bag play`` re-creates each publisher from the channel's ``offered_qos_profiles``, so a
file whose profiles it cannot parse does not play. Version 9 writes the policies as rmw's
lower-case names and durations as ``{sec, nsec}``; "infinite" is rmw's RMW_DURATION_INFINITE.
"""

from __future__ import annotations

from dataclasses import dataclass

import yaml

INFINITE = (9223372036, 854775807)
# Policy names; the index is the rmw enum value (metadata version <= 8 stored the integers).
_HISTORY = ('system_default', 'keep_last', 'keep_all', 'unknown')
_RELIABILITY = ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available')
_DURABILITY = ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available')
_LIVELINESS = ('system_default', 'automatic', 'manual_by_node', 'manual_by_topic', 'unknown',
               'best_available')


@dataclass(frozen=True)
class QosProfile:
    """One offered QoS profile (rmw policy names, durations as (sec, nsec))."""

    history: str = 'keep_last'
    depth: int = 10
    reliability: str = 'reliable'
    durability: str = 'volatile'
    deadline: tuple[int, int] = INFINITE
    lifespan: tuple[int, int] = INFINITE
    liveliness: str = 'automatic'
    liveliness_lease_duration: tuple[int, int] = INFINITE
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        for name, allowed in (('history', _HISTORY), ('reliability', _RELIABILITY),
                              ('durability', _DURABILITY), ('liveliness', _LIVELINESS)):
            if getattr(self, name) not in allowed:
                raise ValueError(f'QoS {name} must be one of {allowed}, '
                                 f'got {getattr(self, name)!r}')

    def to_dict(self) -> dict:
        """The mapping rosbag2 writes for one profile, keys in rosbag2's order."""
        def duration(value: tuple[int, int]) -> dict:
            return {'sec': int(value[0]), 'nsec': int(value[1])}
        return {
            'history': self.history,
            'depth': int(self.depth),
            'reliability': self.reliability,
            'durability': self.durability,
            'deadline': duration(self.deadline),
            'lifespan': duration(self.lifespan),
            'liveliness': self.liveliness,
            'liveliness_lease_duration': duration(self.liveliness_lease_duration),
            'avoid_ros_namespace_conventions': bool(self.avoid_ros_namespace_conventions),
        }

    @classmethod
    def from_dict(cls, item: dict) -> QosProfile:
        """Read one profile; accepts version-9 names and the integer enums of version <= 8."""
        def policy(key: str, names: tuple[str, ...]) -> str:
            value = item.get(key, 'unknown')
            if isinstance(value, int):
                return names[value] if 0 <= value < len(names) else 'unknown'
            return value if value in names else 'unknown'

        def duration(key: str) -> tuple[int, int]:
            value = item.get(key) or {}
            return int(value.get('sec', INFINITE[0])), int(value.get('nsec', INFINITE[1]))

        return cls(
            history=policy('history', _HISTORY),
            depth=int(item.get('depth', 0)),
            reliability=policy('reliability', _RELIABILITY),
            durability=policy('durability', _DURABILITY),
            deadline=duration('deadline'),
            lifespan=duration('lifespan'),
            liveliness=policy('liveliness', _LIVELINESS),
            liveliness_lease_duration=duration('liveliness_lease_duration'),
            avoid_ros_namespace_conventions=bool(item.get('avoid_ros_namespace_conventions')),
        )


def dump_profiles(profiles: list[QosProfile] | tuple[QosProfile, ...]) -> str:
    """The ``offered_qos_profiles`` string of a channel (a YAML block sequence)."""
    return yaml.safe_dump([p.to_dict() for p in profiles], default_flow_style=False,
                          sort_keys=False)


def parse_profiles(text: str) -> list[QosProfile]:
    """Inverse of dump_profiles; '' or malformed YAML -> [] (the caller falls back to
    defaults)."""
    try:
        items = yaml.safe_load(text) if text else []
    except yaml.YAMLError:
        return []
    if not isinstance(items, list):
        return []
    return [QosProfile.from_dict(i) for i in items if isinstance(i, dict)]
