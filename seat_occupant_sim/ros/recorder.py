"""The recorder process: raw subscriptions to MCAP, in a process of its own.

Why a process: MCAP writing inside the node's stepping loop made it miss periods; a
separate process with raw (serialized) subscriptions loses nothing and leaves the loop alone
(docs/recording.md has this recorder's figures).
Inside, the subscription callbacks only hand the bytes to a bounded queue (QueuedWriter) and a
thread writes the file, so a slow or full disk shows up as counted drops, never as a stalled
callback. The EventsExecutor keeps the receive cost low; it gives no message info with raw
subscriptions, so the recorded publish time is the receive time.

Topics are subscribed as their publishers appear, with QoS adapted to the offers as rosbag2
does (reliable only if every publisher is, likewise transient local), and the offered profiles
go into the file. /diagnostics carries a DiagnosticStatus with the counters every period.
SIGINT/SIGTERM (or, with exit_with_parent, the parent's exit) finalise the file.

A path ending in '/' (or an existing directory) is recorded as a rosbag2 bag directory of split
files (max_file_size, max_file_duration_s); with ``resume`` the recorder continues a directory
a previous recorder left (the node restarts its recorder that way) in the next file.

Run: ``python -m seat_occupant_sim.ros.recorder --ros-args -p path:=out.mcap
-p "topics:=['occupant/state', 'seat/imu:sensor_msgs/msg/Imu']"``; recorder_command() builds it.
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import sys
import time
from collections.abc import Sequence

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.experimental import EventsExecutor
from rclpy.node import Node

from seat_occupant_sim import contract
from seat_occupant_sim.bag.bag_directory import Splitting, is_bag_directory
from seat_occupant_sim.bag.queued_writer import (DEFAULT_CAPACITY, DEFAULT_FLUSH_INTERVAL_S,
                                                 QueuedWriter, WriterStatus)
from seat_occupant_sim.bag.writer import COMPRESSIONS
from seat_occupant_sim.ros.recorder_qos import offered_qos, subscription_qos
from seat_occupant_sim.ros.stop_signals import StopRequest

NODE_NAME = 'occupant_recorder'
DEFAULT_CHUNK_SIZE = 64 * 1024      # a short stretch of recording: little lost on a crash
DEFAULT_DEPTH = 1000                # subscriber history: 1 s at 1 kHz before DDS overwrites
DISCOVERY_PERIOD_S = 0.2
DRAIN_QUIET_S = 0.2                 # on stop: receive until nothing came for this long,
DRAIN_LIMIT_S = 2.0                 # but no longer than this


def recorder_command(path: str | os.PathLike, topics: Sequence[str | tuple[str, str | None]],
                     chunk_size: int = DEFAULT_CHUNK_SIZE, compression: str = 'zstd', *,
                     node_name: str = NODE_NAME, namespace: str | None = None,
                     use_sim_time: bool = False, exit_with_parent: bool = True,
                     queue_size: int = DEFAULT_CAPACITY, overwrite: bool = False,
                     max_file_size: int = 0, max_file_duration_s: float = 0.0,
                     resume: bool = False, standby: bool = False,
                     subscription_depth: int = DEFAULT_DEPTH,
                     python: str = sys.executable) -> list[str]:
    """argv of a recorder child process. ``topics``: names (type taken from the graph) or
    (name, 'pkg/msg/Type') pairs; relative names resolve in ``namespace``. With
    ``exit_with_parent`` the child finalises and exits when the process that started it dies;
    an existing file is refused (reported as an error) unless ``overwrite``. A bag directory
    ``path`` splits at ``max_file_size`` bytes or ``max_file_duration_s`` (0: no limit); one
    holding a bag is refused unless ``resume``. ``subscription_depth``: each subscription's
    history, what the child can fall behind by before DDS overwrites. A ``standby`` child loads everything, says
    ``ready`` on its stdout, then waits for a line on its stdin before it records (EOF: it
    exits).
    """
    specs = [t if isinstance(t, str) else (f'{t[0]}:{t[1]}' if t[1] else t[0]) for t in topics]
    command = [python, '-m', 'seat_occupant_sim.ros.recorder'] + (['--standby'] * standby)
    command += ['--ros-args', '-r', f'__node:={node_name}']
    if namespace:
        command += ['-r', f'__ns:={namespace}']
    for name, value in (('path', str(path)), ('topics', specs), ('chunk_size', int(chunk_size)),
                        ('compression', compression), ('queue_size', int(queue_size)),
                        ('exit_with_parent', bool(exit_with_parent)),
                        ('overwrite', bool(overwrite)), ('use_sim_time', bool(use_sim_time)),
                        ('max_file_size', int(max_file_size)),
                        ('max_file_duration_s', float(max_file_duration_s)),
                        ('resume', bool(resume)),
                        ('subscription_depth', int(subscription_depth))):
        command += ['-p', f'{name}:={json.dumps(value)}']   # JSON is YAML: strings stay strings
    return command


class Recorder(Node):
    """Subscribes raw to the configured topics and records them through a QueuedWriter."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        param = self.declare_parameter
        path = param('path', '').value
        specs = list(param('topics', ['']).value)
        chunk_size = param('chunk_size', DEFAULT_CHUNK_SIZE).value
        compression = param('compression', 'zstd').value
        capacity = param('queue_size', DEFAULT_CAPACITY).value
        self.depth = param('subscription_depth', DEFAULT_DEPTH).value
        flush_s = param('flush_interval_s', DEFAULT_FLUSH_INTERVAL_S).value
        period = param('diagnostics_period_s', 1.0).value
        self.exit_with_parent = param('exit_with_parent', False).value
        overwrite = param('overwrite', False).value
        splitting = Splitting(max_file_size=param('max_file_size', 0).value,
                              max_file_duration_ns=round(
                                  param('max_file_duration_s', 0.0).value * 1e9),
                              resume=param('resume', False).value)
        if not path:
            raise ValueError("parameter 'path' (the MCAP file to write) is required")
        if compression not in COMPRESSIONS:
            raise ValueError(f'compression must be one of {COMPRESSIONS}, got {compression!r}')
        self.wanted = [self._parse(spec) for spec in specs if spec]
        if not self.wanted:
            raise ValueError("parameter 'topics' names no topic")
        self.sim_time = self.get_parameter('use_sim_time').value
        self.writer = QueuedWriter(path, chunk_size=chunk_size, compression=compression,
                                   capacity=capacity, flush_interval_s=flush_s,
                                   overwrite=overwrite,
                                   custom_data={'recorder.node': self.get_fully_qualified_name()},
                                   splitting=splitting if is_bag_directory(path) else None)
        self.keys: dict[str, int] = {}
        self.lost_in_transport = 0
        self.reported_error: str | None = None
        self.parent = os.getppid()
        self.diagnostics = self.create_publisher(DiagnosticArray, contract.DIAGNOSTICS_TOPIC, 10)
        # on steady time: under use_sim_time a ROS-time timer waits for /clock, and the node
        # (which holds its first step until the recorder subscribes) waited its timeout
        self.create_timer(DISCOVERY_PERIOD_S, self._discover,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_timer(period, self._publish_status)
        self.get_logger().info(f'recording {", ".join(n for n, _ in self.wanted)} to {path} '
                               f'({compression}, {chunk_size} B chunks)')

    def _parse(self, spec: str) -> tuple[str, str | None]:
        name, _, type_name = spec.partition(':')
        return self.resolve_topic_name(name.strip()), (type_name.strip() or None)

    def _discover(self) -> None:
        """Subscribe to each wanted topic once it has publishers (QoS adapted to them)."""
        if self.exit_with_parent and os.getppid() != self.parent:
            self.get_logger().info('the parent process exited: finalising')
            os.kill(os.getpid(), signal.SIGTERM)
            return
        for name, type_name in self.wanted:
            if name not in self.keys:
                self._try_subscribe(name, type_name)

    def _try_subscribe(self, name: str, type_name: str | None) -> None:
        infos = self.get_publishers_info_by_topic(name)
        if type_name is None and infos:
            type_name = infos[0].topic_type
        infos = [i for i in infos if i.topic_type == type_name]
        if not infos:
            return
        try:
            msg_type = _message_class(type_name)
        except (ImportError, AttributeError, ValueError) as err:
            self.get_logger().error(f'cannot record {name}: no message type {type_name} ({err})')
            self.keys[name] = self.writer.add_topic(name, type_name)
            self.writer.topics[self.keys[name]].error = f'message type not installed: {err}'
            return
        key = self.writer.add_topic(name, type_name, [offered_qos(i.qos_profile) for i in infos])
        self.keys[name] = key
        submit, clock = self.writer.submit, self._now

        def on_message(data: bytes) -> None:
            submit(key, data, clock())

        self.create_subscription(msg_type, name, on_message, subscription_qos(infos, self.depth),
                                 raw=True, event_callbacks=SubscriptionEventCallbacks(
                                     message_lost=self._on_lost))
        self.get_logger().info(f'recording {name} ({type_name}) from {len(infos)} publisher(s)')

    def _now(self) -> int:
        return self.get_clock().now().nanoseconds if self.sim_time else time.time_ns()

    def _on_lost(self, info) -> None:
        """DDS reports samples that never arrived (best effort, or a writer that gave up)."""
        self.lost_in_transport += int(info.total_count_change)

    def _publish_status(self) -> None:
        status = self.writer.status()
        if status.error and status.error != self.reported_error:
            self.reported_error = status.error
            self.get_logger().error(status.error)
        self.diagnostics.publish(self._diagnostic_array(status))

    def _diagnostic_array(self, status: WriterStatus) -> DiagnosticArray:
        waiting = [n for n, _ in self.wanted if n not in self.keys]
        topic_errors = [f'{t.name}: {t.error}' for t in status.topics if t.error]
        if status.error or topic_errors:
            level, message = DiagnosticStatus.ERROR, status.error or '; '.join(topic_errors)
        elif status.dropped or self.lost_in_transport:
            level = DiagnosticStatus.WARN
            message = (f'{status.dropped} messages dropped, {self.lost_in_transport} lost in '
                       'transport')
        elif waiting:
            level = DiagnosticStatus.WARN
            message = f'waiting for publishers on {", ".join(waiting)}'
        else:
            level, message = DiagnosticStatus.OK, f'recorded {status.written} messages'
        values = {'path': status.path, 'state': status.state, 'received': status.received,
                  'written': status.written, 'dropped': status.dropped,
                  'dropped_queue_full': status.dropped_queue_full,
                  'dropped_write_error': status.dropped_write_error,
                  'lost_in_transport': self.lost_in_transport, 'queue_depth': status.pending,
                  'queue_high_water': status.queue_high_water,
                  'bytes_written': status.bytes_written, 'waiting_for': ', '.join(waiting),
                  'files': status.files, 'resumed_after_error': status.resumed,
                  'last_error': status.last_error or ''}
        for topic in status.topics:
            dropped = topic.dropped_queue_full + topic.dropped_write_error
            values[f'topic {topic.name}'] = (f'received {topic.received}, written '
                                             f'{topic.written}, dropped {dropped}')
        array = DiagnosticArray()
        array.header.stamp = self.get_clock().now().to_msg()
        array.status.append(DiagnosticStatus(
            level=level, name=self.get_fully_qualified_name(), message=message,
            hardware_id=status.path,
            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()]))
        return array

    def finish(self) -> WriterStatus:
        """Drain the queue, finalise the file, publish and log the final counters."""
        status = self.writer.close()
        if self.context.ok():
            self.diagnostics.publish(self._diagnostic_array(status))
        line = (f'{status.path}: received {status.received}, written {status.written}, dropped '
                f'{status.dropped} (queue full {status.dropped_queue_full}, write errors '
                f'{status.dropped_write_error}), lost in transport {self.lost_in_transport}')
        if status.error:
            self.get_logger().error(f'{line}; {status.error}')
        else:
            self.get_logger().info(f'{line}; file finalised')
        return status


def _take_what_arrived(executor, recorder: Recorder) -> None:
    """On a stop request, go on receiving until nothing came for a moment (bounded): the node
    stops publishing before it stops its recorder, so what it sent last is still in transit."""
    now = last_arrival = time.monotonic()
    deadline, received = now + DRAIN_LIMIT_S, recorder.writer.received
    while rclpy.ok(context=recorder.context) and now < min(last_arrival + DRAIN_QUIET_S,
                                                           deadline):
        executor.spin_once(timeout_sec=DRAIN_QUIET_S / 4)
        now = time.monotonic()
        if recorder.writer.received != received:
            received, last_arrival = recorder.writer.received, now


def _message_class(type_name: str):
    package, namespace, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.{namespace}'), name)


def main(argv: list[str] | None = None) -> int:
    """Console script ``occupant_recorder``: record until SIGINT/SIGTERM, then finalise.

    The signals are handled here rather than by rclpy, so the graph is still up while the file
    is finalised and the last counters still reach /diagnostics and the log. ``--standby``:
    wait for a line on stdin first (a warm spare: a restart then skips the imports).
    """
    argv = list(argv if argv is not None else sys.argv)
    if '--standby' in argv:
        argv.remove('--standby')
        print('ready', flush=True)              # imported: the parent may count on us now
        os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
        if not sys.stdin.readline():
            return 0                            # not needed after all (or the parent died)
    stop = StopRequest(argv)
    recorder = None
    try:
        recorder = Recorder()
        executor = EventsExecutor()
        executor.add_node(recorder)
        stop.spin(executor, recorder.context)   # EventsExecutor.spin() ignores signals here
        _take_what_arrived(executor, recorder)
    except ValueError as err:
        print(f'occupant_recorder: {err}', file=sys.stderr)
        return 2
    finally:
        status = recorder.finish() if recorder is not None else None
        if recorder is not None:
            recorder.destroy_node()
        rclpy.try_shutdown()
    return 0 if status.error is None else 1


if __name__ == '__main__':
    sys.exit(main())
