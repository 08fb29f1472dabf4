"""``seat-occupant replay --live``: a log's messages back into ROS at the recorded pace.

Each chosen topic gets a publisher of its recorded type and QoS (the first recorded offer, as
``ros2 bag play`` does when the offers agree), and the CDR bytes go out unchanged
(``publish`` of bytes, no decode). With a clock rate, /clock carries the log time, so a node
with ``use_sim_time`` lives on the logged drive. Pacing is LogPlayback's.
"""

from __future__ import annotations

import importlib
import signal
import time
from collections.abc import Callable

import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from seat_occupant_sim.bag.playback import LogPlayback, PlaybackStats, PlaybackTopic
from seat_occupant_sim.ros.stop_signals import StopRequest

NODE_NAME = 'occupant_bag_player'
SETTLE_S = 1.0
PUBLISH_DEPTH = 1000
ACK_TIMEOUT_S = 2.0
# Discovery on a loaded machine took more than 2 s (a player that then started at once lost
# the first 0.5 s of its topic at the node); Fast DDS repeats participant announcements only
# every few seconds once its first burst is missed.
WAIT_FOR_SUBSCRIBERS_S = 10.0


def play(path: str, *, select: Callable[[str, str], bool], speed: float | None,
         clock_rate_hz: float | None, wait_for_subscribers_s: float = WAIT_FOR_SUBSCRIBERS_S,
         settle_s: float = SETTLE_S, subscribers: int = 1, args: list[str] | None = None,
         report: Callable[[str], None] = print
         ) -> tuple[PlaybackStats, list[str], int | None]:
    """Publish the selected topics of the log; returns what was published, the problems and
    the signal that stopped it early (None: played to the end).

    Before the first message: up to ``wait_for_subscribers_s`` for each log topic's
    publisher to match ``subscribers`` subscriptions (/clock one), then ``settle_s`` more
    (see _wait_for_subscribers). SIGINT and SIGTERM end the play between two messages
    (StopRequest): rclpy's own handler shut the context down under a publish, and the player
    died with a traceback."""
    stop = StopRequest(args)
    try:
        node = Node(NODE_NAME)
        clock_pub = node.create_publisher(Clock, '/clock', 10) if clock_rate_hz else None
        playback = LogPlayback(path, select, speed, clock_rate_hz, sleep=stop.sleep)
        publishers: dict[int, object] = {}
        playback.on_start = lambda: _wait_for_subscribers(
            [(clock_pub, 1)] * bool(clock_pub) + [(p, subscribers) for p in publishers.values()
                                                  if p], wait_for_subscribers_s, settle_s, report,
            stop)
        clock, unpublished = Clock(), 0
        for kind, item, value in playback.events():
            if stop:
                break
            if kind == 'topic':                     # value: the channel id
                publishers[value] = _publisher(node, item, report)
            elif kind == 'clock':                   # value: the log time
                clock.clock.sec, clock.clock.nanosec = divmod(value, 1_000_000_000)
                clock_pub.publish(clock)
            else:
                channel, data = item
                publisher = publishers.get(channel)
                if publisher is not None:
                    publisher.publish(data)
                else:
                    unpublished += 1
        for publisher in [clock_pub, *publishers.values()]:
            if publisher is not None:       # reliable: let the last messages be acknowledged
                publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))
        node.destroy_node()
        stopped_by = stop.signals[0] if stop else None
        problems = list(playback.problems)
        if stopped_by is not None:
            problems.append(f'interrupted by {signal.Signals(stopped_by).name}')
        if unpublished:
            problems.append(f'{unpublished} messages of types not installed here were not '
                            'published')
        return playback.stats, problems, stopped_by
    finally:
        rclpy.try_shutdown()


def _publisher(node: Node, topic: PlaybackTopic, report: Callable[[str], None]):
    try:
        package, namespace, name = topic.type_name.split('/')
        msg_type = getattr(importlib.import_module(f'{package}.{namespace}'), name)
    except (ValueError, ImportError, AttributeError):
        report(f'not publishing {topic.name}: message type {topic.type_name!r} is not '
               'installed here')
        return None
    return node.create_publisher(msg_type, topic.name, _qos(topic))


def _qos(topic: PlaybackTopic) -> QoSProfile:
    """The recorded offer's reliability and durability. History keep-last PUBLISH_DEPTH, not
    rosbag2's 10: a reliable writer can only resend what its history still holds, and a
    1 kHz topic to a subscriber on a loaded machine lost most samples with 10 (seen here)."""
    offer = topic.qos_profiles[0] if topic.qos_profiles else None
    reliable = offer is None or offer.reliability != 'best_effort'
    latched = offer is not None and offer.durability == 'transient_local'
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=PUBLISH_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE if reliable
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)


def _wait_for_subscribers(publishers: list[tuple[object, int]], timeout_s: float,
                          settle_s: float, report: Callable[[str], None],
                          stop: StopRequest) -> None:
    """Wait (at most ``timeout_s``) for every (publisher, count) to match count subscriptions,
    then ``settle_s`` more: a writer sees the match before the reader does, and a volatile
    reader drops what arrives from a writer it does not know yet (seen here on a loaded
    machine: the first 0.3-1.3 s of a 1 kHz topic lost with 0.5 s of settling). A count
    above one is for a topic heard by several (a node and its recorder): the first match
    alone let the player start while the node's own was still missing, and the node then
    missed the first samples (seen in CI). Playing on short of a count is reported: whoever
    subscribes later misses the start."""
    deadline = time.monotonic() + timeout_s
    while not stop and time.monotonic() < deadline and not all(
            p.get_subscription_count() >= count for p, count in publishers):
        stop.sleep(0.05)
    if stop:
        return
    unheard = [f'{p.topic_name} ({p.get_subscription_count()} of {count})'
               for p, count in publishers if p.get_subscription_count() < count]
    if unheard:
        report(f'too few subscribers to {", ".join(unheard)} after {timeout_s:g} s; '
               'playing anyway')
    else:
        stop.sleep(settle_s)
