"""A log's messages (any rosbag2 log: see log_files) in log-time order with pacing, for live
playback (no rclpy here).

The ROS side (ros/bag_player.py) only creates publishers and calls publish on the bytes this
yields; the timing rule lives here so it can be tested without a graph: message k is due at
``start + (log_time_k - log_time_0) / speed`` on the monotonic clock (``speed=None``: at once),
and /clock ticks fall due on the same log-time axis.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from seat_occupant_sim.bag.qos import QosProfile, parse_profiles
from seat_occupant_sim.bag.log_files import resolve_log
from seat_occupant_sim.bag.log_reader import LogReader, LogTopic


@dataclass(frozen=True)
class PlaybackTopic:
    """A topic to publish: name, type, the QoS its publishers offered when recorded."""

    name: str
    type_name: str
    qos_profiles: tuple[QosProfile, ...]


@dataclass
class PlaybackStats:
    """What the last pass published and met."""

    published: dict[str, int] = field(default_factory=dict)
    clock_ticks: int = 0
    first_log_time: int | None = None
    last_log_time: int | None = None
    behind_s: float = 0.0           # worst lateness of a message against its due time


class LogPlayback:
    """Messages of chosen topics of a log, due at the recorded pace times ``speed``; raises
    LogPathError (a ValueError) when ``path`` names no log."""

    def __init__(self, path: str | Path, topics: Callable[[str, str], bool] | None = None,
                 speed: float | None = 1.0, clock_rate_hz: float | None = None,
                 sleep: Callable[[float], None] = time.sleep,
                 monotonic: Callable[[], float] = time.monotonic) -> None:
        if speed is not None and not speed > 0:
            raise ValueError(f'speed must be positive, got {speed!r}')
        if clock_rate_hz is not None and not clock_rate_hz > 0:
            raise ValueError(f'clock rate must be positive, got {clock_rate_hz!r}')
        self.path = Path(path)
        self.files = resolve_log(self.path)          # LogPathError at once, not while playing
        self.select = topics or (lambda name, type_name: True)
        self.speed = speed
        self.clock_period_ns = int(1e9 / clock_rate_hz) if clock_rate_hz else None
        self.sleep, self.monotonic = sleep, monotonic
        self.topics: dict[int, PlaybackTopic] = {}
        self.problems: list[str] = []
        self.stats = PlaybackStats()
        self.on_start: Callable[[], None] | None = None   # called once, before the pace starts

    def events(self) -> Iterator[tuple[str, object, int]]:
        """('topic', PlaybackTopic, topic id) when a topic appears, ('message', (topic id,
        bytes), log time) and ('clock', None, log time), each when due; damage in the log
        ends up in ``problems``."""
        reader = LogReader(self.files)
        announced: list[tuple[str, object, int]] = []

        def on_topic(topic: LogTopic) -> bool:
            if topic.encoding != 'cdr' or not self.select(topic.name, topic.type_name):
                return False
            playback = PlaybackTopic(topic.name, topic.type_name, tuple(parse_profiles(
                topic.channel.metadata.get('offered_qos_profiles', ''))))
            self.topics[topic.index] = playback
            announced.append(('topic', playback, topic.index))
            return True

        reader.on_topic = on_topic
        self.stats = PlaybackStats()
        start, next_clock = None, None
        for batch in reader.batches():
            yield from announced
            announced.clear()
            table = batch.table
            order = np.argsort(table.log_time, kind='stable')
            for row in order.tolist():
                log_time = int(table.log_time[row])
                if start is None:
                    if self.on_start is not None:
                        self.on_start()
                    start = (self.monotonic(), log_time)
                    self.stats.first_log_time = log_time
                    next_clock = log_time
                while self.clock_period_ns and next_clock <= log_time:
                    self._wait(start, next_clock)
                    self.stats.clock_ticks += 1
                    yield 'clock', None, next_clock
                    next_clock += self.clock_period_ns
                self._wait(start, log_time)
                begin = int(table.payload_start[row])
                data = batch.buffer[begin:begin + int(table.payload_size[row])]
                topic = int(table.channel_id[row])
                name = self.topics[topic].name
                self.stats.published[name] = self.stats.published.get(name, 0) + 1
                self.stats.last_log_time = log_time
                yield 'message', (topic, data), log_time
        yield from announced
        self.problems = reader.problems

    def _wait(self, start: tuple[float, int], log_time: int) -> None:
        if self.speed is None:
            return
        due = start[0] + (log_time - start[1]) * 1e-9 / self.speed
        delay = due - self.monotonic()
        if delay > 0:
            self.sleep(delay)
        else:
            self.stats.behind_s = max(self.stats.behind_s, -delay)
