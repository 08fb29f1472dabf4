"""The QoS of the recorder's subscriptions and the offered QoS its file stores, from what the
publishers of a topic offer (rosbag2's rules), and how deep the histories of a recorded topic
are.
"""

import math

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from seat_occupant_sim.bag.qos import INFINITE, QosProfile as OfferedQos


#: How long the recorder may be held up (a loaded machine stopping its process) without
#: losing a message. A reliable writer resends what a reader missed only while its history
#: still holds it: with a history of 10, a recorder stopped for 0.2 s lost a quarter of a
#: second of the node's 1 kHz states (test_bag_node_recording.py).
RECORDER_HOLDUP_S = 1.0


def recorded_depth(depth: int, fastest_rate_hz: float) -> int:
    """History depth of a publisher or subscription of a recorded topic that carries up to
    ``fastest_rate_hz`` messages a second: ``depth``, or RECORDER_HOLDUP_S of them."""
    return max(int(depth), math.ceil(RECORDER_HOLDUP_S * fastest_rate_hz))


def subscription_qos(infos, depth: int) -> QoSProfile:
    """rosbag2's rule: reliable / transient local only if every publisher offers it."""
    offers = [i.qos_profile for i in infos]
    reliable = all(q.reliability == ReliabilityPolicy.RELIABLE for q in offers)
    latched = all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offers)
    return QoSProfile(depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)


def offered_qos(qos) -> OfferedQos:
    """A publisher's offered rclpy QoS in the form the file stores (rmw names, sec/nsec)."""
    def policy(value, allowed: tuple[str, ...]) -> str:
        name = value.name.lower()
        return name if name in allowed else 'unknown'

    def duration(value) -> tuple[int, int]:
        ns = value.nanoseconds
        return INFINITE if ns >= INFINITE[0] * 10**9 + INFINITE[1] else divmod(ns, 10**9)

    return OfferedQos(
        history=policy(qos.history, ('system_default', 'keep_last', 'keep_all')),
        depth=int(qos.depth),
        reliability=policy(qos.reliability, ('system_default', 'reliable', 'best_effort',
                                             'best_available')),
        durability=policy(qos.durability, ('system_default', 'transient_local', 'volatile',
                                           'best_available')),
        deadline=duration(qos.deadline), lifespan=duration(qos.lifespan),
        liveliness=policy(qos.liveliness, ('system_default', 'automatic', 'manual_by_topic',
                                           'best_available')),
        liveliness_lease_duration=duration(qos.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(qos.avoid_ros_namespace_conventions))
