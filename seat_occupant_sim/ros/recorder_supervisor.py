"""The node's side of recording: it supervises the recorder child process (recorder.py),
started and stopped with the node, and started again when it dies.

The stepping loop never touches the disk: MCAP writes inside the loop made it miss
periods, while a recorder process with raw (serialized) subscriptions records everything
on its own (docs/recording.md). The child reports its own counts (received, written, dropped) on /diagnostics; the node
reports whether the child is alive, how often it was restarted and how long
nothing was recorded.

A recorder that dies (OOM killer, crash) writing a bag directory is restarted with a
back-off; the new process writes the directory's next split file, so the bag shows the outage
as a gap in stamps. A warm spare (a standby child that has imported everything and waits on
its stdin) takes over at a restart, so the gap is not lengthened by a cold start's imports
(docs/recording.md has the figures). A single file cannot be continued: its recorder is not
restarted.
"""

import math
import signal
import subprocess
import threading
import time
from datetime import datetime, timezone
from pathlib import Path

from seat_occupant_sim import contract
from seat_occupant_sim.bag.bag_directory import is_bag_directory
from seat_occupant_sim.ros import diagnostics as diag
from seat_occupant_sim.ros.node_options import MAX_PUBLISH_RATE_HZ
from seat_occupant_sim.ros.recorder_qos import recorded_depth

STOP_TIMEOUT_S = 20.0
READY_TIMEOUT_S = 10.0
FIRST_RESTART_S = 0.25              # the first restart's delay; doubled after each failure
MAX_RESTART_S = 30.0
FAILING_RESTARTS = 3                # restarts failed in a row before the status says ERROR
STABLE_S = 10.0                     # a recorder exiting sooner after its start failed
DOWN_LOG_INTERVAL_S = 5.0           # while the recorder stays down, an error line this often
RECOVERED_WARN_S = 5.0              # WARN this long after a restart: a restart quicker than
                                    # the diagnostics period is still seen on /diagnostics
_POLL_S = 0.05


class RecorderProcess:
    """One recorder child process writing the node's topics to MCAP, watched by a thread that
    restarts it (bag directory) when it dies."""

    def __init__(self, node, path: str, topics: list[tuple[str, str]], options: dict) -> None:
        self.node = node
        self.path = path
        self.topics = topics
        self.directory = is_bag_directory(path)
        # In the node's namespace, named after it: several seats record side by side, each
        # recorder with a name of its own (parameter services, introspection).
        self.node_name = f'{node.get_name()}_recorder'
        self.namespace = node.get_namespace()
        self.options = dict(options, use_sim_time=bool(node.get_parameter('use_sim_time').value))
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self.restarts = 0
        self.failed_in_a_row = 0
        self.exit_code: int | None = None
        self.down_since: float | None = None
        self.down_total_s = 0.0
        self.recovered_at: float | None = None
        self._last_down_log = -math.inf
        self._standby: subprocess.Popen | None = None
        self._standby_ready = threading.Event()
        self._started_at = time.monotonic()
        self._subscribed_once = False               # the current child
        self.process = self._spawn(resume=False)
        self.started = time.monotonic()
        self.is_ready = False
        self._watcher = threading.Thread(target=self._watch, name='recorder-watch', daemon=True)
        self._watcher.start()

    @classmethod
    def start_if_enabled(cls, node, settings: dict) -> 'RecorderProcess | None':
        """Start the child when ``recording.enabled``; None otherwise or if it cannot start."""
        if not settings['recording.enabled']:
            return None
        from seat_occupant_sim.ros.recorder import DEFAULT_DEPTH  # only when recording
        path = settings['recording.path'] or default_path()
        unknown = [t for t in settings['recording.topics'] if t not in contract.OUTPUT_TYPES]
        if unknown:
            node.get_logger().error(f'recording.topics: not outputs of this node, left out: '
                                    f'{unknown}; known: {sorted(contract.OUTPUT_TYPES)}')
        topics = [(node.resolve_topic_name(t), contract.OUTPUT_TYPES[t])
                  for t in settings['recording.topics'] if t in contract.OUTPUT_TYPES]
        if settings['excitation.source'] == 'topic':
            input_type = contract.INPUT_TYPES[settings['input.type']]
            topics.insert(0, (node.resolve_topic_name(settings['input.topic']), input_type))
        elif settings['excitation.publish_seat_input']:
            topics.insert(0, (node.resolve_topic_name(contract.SEAT_INPUT_TOPIC),
                              contract.IMU_TYPE))
        options = {'chunk_size': settings['recording.chunk_size'],
                   'compression': settings['recording.compression'],
                   'max_file_size': round(settings['recording.max_file_size_mb'] * 1e6),
                   'max_file_duration_s': float(settings['recording.max_file_duration_s']),
                   'subscription_depth': recorded_depth(DEFAULT_DEPTH, MAX_PUBLISH_RATE_HZ)}
        if not is_bag_directory(path) and (options['max_file_size']
                                           or options['max_file_duration_s']):
            node.get_logger().warning(f'recording.max_file_*: {path} is one file, which is not '
                                      'split; a recording.path ending in "/" is a bag directory')
        try:
            (Path(path) if is_bag_directory(path) else Path(path).parent).mkdir(
                parents=True, exist_ok=True)
            return cls(node, path, topics, options)
        except OSError as error:
            node.get_logger().error(f'recording disabled: cannot start the recorder for '
                                    f'{path}: {error}')
            return None

    def _spawn(self, resume: bool, standby: bool = False) -> subprocess.Popen:
        from seat_occupant_sim.ros.recorder import recorder_command  # only when recording
        return subprocess.Popen(recorder_command(
            self.path, self.topics, node_name=self.node_name, namespace=self.namespace,
            resume=resume, standby=standby, **self.options),
            stdin=subprocess.PIPE if standby else None,
            stdout=subprocess.PIPE if standby else None)

    def _restart(self) -> subprocess.Popen:
        """The standby, told to record, if it is alive; else a new process."""
        standby, self._standby = self._standby, None
        self._standby_ready.clear()
        if standby is not None and standby.poll() is None:
            try:
                standby.stdin.write(b'go\n')
                standby.stdin.close()
                return standby
            except OSError:
                standby.kill()
        return self._spawn(resume=True)

    def _prepare_standby(self) -> None:
        """A spare for the next restart (bag directories only: a file is not continued)."""
        with self._lock:
            if self.directory and self._standby is None and not self._stop.is_set():
                try:
                    self._standby = self._spawn(resume=True, standby=True)
                except OSError as error:
                    self.node.get_logger().warning(f'no standby recorder: {error}')
                    return
                threading.Thread(target=self._await_standby, args=(self._standby,),
                                 name='recorder-standby', daemon=True).start()

    def _await_standby(self, standby: subprocess.Popen) -> None:
        """Until the standby says it has imported everything (or exits)."""
        if standby.stdout.readline().strip() == b'ready':
            with self._lock:
                if standby is self._standby:
                    self._standby_ready.set()
        standby.stdout.close()

    def ready(self) -> bool:
        """True once the recorder subscribes to every topic of this node's that it records
        (or it died, or waiting timed out): the node holds its first step until then, so the
        file starts with it on each (the published seat input too, not only occupant/state)."""
        if self.is_ready:
            return True
        waited = time.monotonic() - self.started
        if self._subscribed(stale=frozenset()):
            self.node.get_logger().info(f'recorder subscribed after {waited:.2f} s')
            self.is_ready = self._subscribed_once = True
            self._prepare_standby()
        elif self.process.poll() is not None or waited > READY_TIMEOUT_S:
            self.node.get_logger().warning(f'recorder not subscribed after {waited:.1f} s; '
                                           'stepping without waiting for it')
            self.is_ready = True
        return self.is_ready

    def _subscribed(self, stale: frozenset) -> bool:
        """Whether a recorder of ours subscribes to each of our recorded topics (with an
        endpoint not in ``stale``: a dead recorder's stay in the graph for a while)."""
        return all(self._endpoints(topic) - stale for topic in self._own_topics())

    def _endpoints(self, topic: str) -> set:
        return {tuple(info.endpoint_gid)
                for info in self.node.get_subscriptions_info_by_topic(topic)
                if info.node_name == self.node_name and info.node_namespace == self.namespace}

    def _own_topics(self) -> list[str]:
        """The recorded topics this node publishes (a topic input's publisher is not ours to
        wait for: the recorder subscribes to it once it appears)."""
        published = {name for name, _ in self.node.get_publisher_names_and_types_by_node(
            self.node.get_name(), self.node.get_namespace())}
        return [topic for topic, _ in self.topics if topic in published]

    def _watch(self) -> None:
        """Wait for the child to exit; unless the node is stopping it, restart it (bag
        directory) after a back-off that doubles while restarts fail."""
        while True:
            code = self.process.wait()
            with self._lock:
                if self._stop.is_set():
                    return
                self.exit_code = code
                now = time.monotonic()
                if self.down_since is None:
                    self.down_since = now
                # failed: it never subscribed, or a restarted one did not last
                failed = not self._subscribed_once or (
                    self.restarts and now - self._started_at < STABLE_S)
                self.failed_in_a_row = self.failed_in_a_row + 1 if failed else 0
            if not self.directory:
                self._log_down(f'recorder process exited with status {code}; not recording '
                               f'(one file, {self.path}, cannot be continued: a recording.path '
                               'ending in "/" records a bag directory, whose recorder is '
                               'restarted)')
                return
            delay = min(MAX_RESTART_S, FIRST_RESTART_S * 2 ** self.failed_in_a_row)
            self._log_down(f'recorder process exited with status {code}; not recording, '
                           f'restarting it in {delay:g} s')
            stale = frozenset().union(*(self._endpoints(t) for t in self._own_topics()))
            if self._stop.wait(delay):
                return
            with self._lock:
                if self._stop.is_set():
                    return
                try:
                    self.process = self._restart()
                except OSError as error:
                    self._subscribed_once = False       # counted as failed on the next turn
                    self._log_down(f'cannot restart the recorder: {error}')
                    continue
                self._started_at = time.monotonic()
                self._subscribed_once = False
                self.restarts += 1
            self._await_restart(stale)

    def _await_restart(self, stale: frozenset) -> None:
        """Until the new child subscribes (recording again) or exits (a failed restart: it
        counts as one while a child exits within STABLE_S of its start)."""
        deadline = time.monotonic() + READY_TIMEOUT_S
        while not self._subscribed(stale) and time.monotonic() < deadline:
            if self.process.poll() is not None or self._stop.wait(_POLL_S):
                return
        if self.process.poll() is not None:
            return
        with self._lock:
            self.recovered_at = time.monotonic()
            self.down_total_s += self.recovered_at - self.down_since
            self.down_since = None
            self._subscribed_once = True
        self.node.get_logger().info(
            f'recorder restarted (restart {self.restarts}, pid {self.process.pid}): recording '
            f'again in the next file of {self.path}; {self.down_total_s:.2f} s not recorded '
            'in all')
        self._prepare_standby()

    def _log_down(self, message: str) -> None:
        """An error line when the recorder goes down, then at most every few seconds."""
        now = time.monotonic()
        if now - self._last_down_log >= DOWN_LOG_INTERVAL_S:
            self._last_down_log = now
            self.node.get_logger().error(message)

    def describe(self) -> str:
        """One line for the start-up log."""
        return f'recording {len(self.topics)} topics to {self.path}'

    def status(self):
        """DiagnosticStatus: recording, restarting (WARN) or down (ERROR)?"""
        with self._lock:
            down_since, code, failed = self.down_since, self.exit_code, self.failed_in_a_row
            now = time.monotonic()
            down_s = self.down_total_s + (now - down_since if down_since else 0.0)
            recovered_s = None if self.recovered_at is None else now - self.recovered_at
            pid, restarts = self.process.pid, self.restarts
            standby = ('ready' if self._standby_ready.is_set() else
                       'starting' if self._standby is not None else 'none')
        values = diag.key_values([('path', str(self.path)), ('pid', pid),
                                  ('topics', ','.join(t for t, _ in self.topics)),
                                  ('restarts', restarts), ('time_not_recording_s', down_s),
                                  ('standby', standby)])
        if down_since is None and recovered_s is not None and recovered_s < RECOVERED_WARN_S:
            return self.node.diag_status('recorder process', diag.WARN,
                                         f'recorder exited with status {code} and was '
                                         f'restarted: recording again (restart {restarts}, '
                                         f'{down_s:.2f} s not recorded in all)', values)
        if down_since is None:
            return self.node.diag_status('recorder process', diag.OK, 'running', values)
        if not self.directory:
            return self.node.diag_status('recorder process', diag.ERROR,
                                         f'recorder exited with status {code}; not recording '
                                         '(one file is not restarted)', values)
        if failed >= FAILING_RESTARTS:
            return self.node.diag_status('recorder process', diag.ERROR,
                                         f'recorder keeps failing ({failed} starts in a row, '
                                         f'last status {code}); not recording, retrying',
                                         values)
        return self.node.diag_status('recorder process', diag.WARN,
                                     f'recorder exited with status {code}; restarting it',
                                     values)

    def stop(self) -> None:
        """SIGINT the child so it finalises its file (summary, index, metadata.yaml); wait."""
        with self._lock:
            self._stop.set()
            process, standby, self._standby = self.process, self._standby, None
        if standby is not None:
            standby.stdin.close()                   # EOF: the spare exits
            try:
                standby.wait(STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                standby.kill()
                standby.wait()
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            try:
                process.wait(STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def default_path() -> str:
    """recordings/occupant_<UTC time>/: a bag directory, so a recorder that dies is restarted."""
    return f'recordings/occupant_{datetime.now(timezone.utc):%Y%m%dT%H%M%SZ}/'
