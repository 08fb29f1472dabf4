"""occupant_node: steps the Muksian & Nash occupant model in real time and publishes it.

Thin layer: the model (seat_occupant_sim.model), seat motion (seat_motion),
ratios and comfort do the work; this file wires them to a timer, topics,
parameters, a reset service and diagnostics.
"""

import sys
import threading
import time
import traceback
from functools import wraps

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu
from std_srvs.srv import Trigger

from seat_occupant_msgs.msg import AccelerationRatios, HealthExposure, OccupantState, RideComfort
from seat_occupant_sim import contract
from seat_occupant_sim.comfort import SubstepComfort, TickFeed
from seat_occupant_sim.model import MODEL_OPTIONS, ParameterError, Simulator, model_from_options
from seat_occupant_sim.model.running_ratios import RunningRatios
from seat_occupant_sim.model.step import step_end_problems
from seat_occupant_sim.ros import diagnostics as diag
from seat_occupant_sim.ros.gc_tuning import collect_between_ticks
from seat_occupant_sim.ros.marker_publisher import MarkerOutput
from seat_occupant_sim.ros.messages import fill_seat_imu, new_seat_imu, StateBytes
from seat_occupant_sim.ros.model_rule import model_for
from seat_occupant_sim.ros.node_diagnostics import NodeDiagnostics
from seat_occupant_sim.ros.node_options import MAX_PUBLISH_RATE_HZ, NODE_OPTIONS
from seat_occupant_sim.ros.node_outputs import COMFORT_FILTER_PERIOD_S, NodeOutputs
from seat_occupant_sim.ros.node_parameters import APPLIES_NOTE, NodeParameters
from seat_occupant_sim.ros.node_seat_motion import NodeSeatMotion
from seat_occupant_sim.ros.output_schedule import OutputSchedule
from seat_occupant_sim.ros.parameter_binding import current_values, declare_options
from seat_occupant_sim.ros.prediction_service import PredictionService
from seat_occupant_sim.ros.recorder_qos import recorded_depth
from seat_occupant_sim.ros.recorder_supervisor import RecorderProcess
from seat_occupant_sim.ros.seat_input import TopicSeatSubscriber
from seat_occupant_sim.ros.seat_sources import build_source
from seat_occupant_sim.ros.tick_rates import (EVERY_TICK, state_rate_problem, ticks_per,
                                              wake_rate_problem)
from seat_occupant_sim.ros.stop_signals import StopRequest
from seat_occupant_sim.ros.tick_planner import NS, TickPlanner
from seat_occupant_sim.seat_motion import SeatIntegrator

# How long a thread may keep the GIL while another waits for it (Python's default: 5 ms).
# A waking stepping thread otherwise waits out the executor's Python work, and a tick at
# 1 kHz comes up to a period late.
SWITCH_INTERVAL_S = 2e-4


class OccupantNode(NodeDiagnostics, NodeParameters, NodeOutputs, NodeSeatMotion, Node):
    """The live occupant model: this class wires the parts; diagnostics, parameters, the
    slower outputs and the seat motion are its mixins (node_*.py), the model rule is
    model_rule.model_for."""

    def __init__(self) -> None:
        super().__init__('occupant_node')
        self.lock = threading.RLock()  # the stepping thread against every other callback
        self.options = {o.name: o for o in MODEL_OPTIONS}
        self.options.update({n.option.name: n.option for n in NODE_OPTIONS})
        self.applies = {o.name: 'reset' for o in MODEL_OPTIONS}
        self.applies.update({n.option.name: n.applies for n in NODE_OPTIONS})
        self.parameter_problems: list[str] = []
        self.add_pre_set_parameters_callback(self._locked(self._note_refusals))
        self.add_on_set_parameters_callback(self._locked(self._validate))
        self.parameter_problems += declare_options(
            self, self.options.values(),
            {name: APPLIES_NOTE[when] for name, when in self.applies.items()})
        for problem in self.parameter_problems:
            self.get_logger().error(f'parameter refused: {problem}')
        self.settings = current_values(self, self.options.values())
        self._refuse_rates_that_do_not_fit()
        self.pending_reset: set[str] = set()
        self.divergences = 0
        self.tick_errors = 0
        self.last_rejection_log: dict = {}
        self.vertical_logged = (None, 0)

        self.epoch_ns = self.get_clock().now().nanoseconds
        self.tick_stats = diag.TickStats()
        self.diag_status = diag.NodeStatus(self)
        self.subscriber: TopicSeatSubscriber | None = None
        self._build_simulation()

        qos = QoSProfile(depth=self.state_history_depth(),
                         reliability=ReliabilityPolicy.RELIABLE)
        self.state_pub = self.create_publisher(OccupantState, contract.STATE_TOPIC, qos)
        self.ratios_pub = self.create_publisher(AccelerationRatios, contract.RATIOS_TOPIC, 10)
        self.comfort_pub = self.create_publisher(RideComfort, contract.COMFORT_TOPIC, 10)
        self.health_pub = self.create_publisher(HealthExposure, contract.HEALTH_TOPIC, 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, contract.DIAGNOSTICS_TOPIC, 10)
        self.markers = MarkerOutput(self, self.sim.params, self.settings)
        self.seat_now = (0.0, 0.0, 0.0)  # seat (displacement, velocity, acceleration)
        self.seat_pub = None
        if self.settings['excitation.publish_seat_input'] and not self.topic_mode:
            self.seat_pub = self.create_publisher(Imu, contract.SEAT_INPUT_TOPIC, qos)
            self.seat_msg = new_seat_imu(self.settings['frame_id'])
        self.state_bytes = StateBytes(self.settings['frame_id'])
        self.ratios_msg = AccelerationRatios()
        self.ratios_msg.header.frame_id = self.settings['frame_id']
        self.comfort_msg = RideComfort()
        self.comfort_msg.header.frame_id = self.settings['frame_id']
        self.health_msg = HealthExposure()
        self.health_msg.header.frame_id = self.settings['frame_id']
        self.create_service(Trigger, '~/reset', self._locked(self._on_reset))
        self.prediction = PredictionService(self, self._locked(self._prediction_start),
                                            warm_up=self.settings['prediction.warm_up'],
                                            nice=self.settings['prediction.nice'])

        self.diag_window_start = time.monotonic()
        self.add_post_set_parameters_callback(self._locked(self._apply))
        self.recorder = RecorderProcess.start_if_enabled(self, self.settings)
        self._log_startup()
        self.outputs = OutputSchedule()
        self._count_listeners()
        self.pacer = None
        self._start_timers()

    def state_history_depth(self) -> int:
        """History of the per-tick publishers (states, seat input): state_qos_depth, and with
        recording on at least what a held-up recorder needs to catch up from, at the fastest
        rate the node may be set to while it runs."""
        depth = self.settings['state_qos_depth']
        if self.settings['recording.enabled']:
            return recorded_depth(depth, MAX_PUBLISH_RATE_HZ)
        return depth

    def _refuse_rates_that_do_not_fit(self) -> None:
        """A params file's rate that is not whole ticks falls back to every tick (cross_check
        refuses such a value at run time)."""
        s = self.settings
        for name, problem, instead in (
                ('state.rate_hz', state_rate_problem(s['state.rate_hz'], s['publish_rate_hz']),
                 'publishing the state every tick'),
                ('stepping.wake_rate_hz',
                 wake_rate_problem(s['stepping.wake_rate_hz'], s['publish_rate_hz'],
                                   s['state_qos_depth']), 'waking for every tick')):
            if problem is not None:
                self.get_logger().error(f'parameter refused: {problem}; {instead}')
                self.parameter_problems.append(f'{problem}; {instead}')
                s[name] = EVERY_TICK

    # --- model and seat motion -------------------------------------------------------

    def _build_simulation(self) -> None:
        """(Re)create model, seat motion and accumulators from the current settings."""
        try:
            params, integration = model_for(self.settings)
        except ParameterError as error:
            self.get_logger().error(f'model parameters refused ({error}); using the defaults')
            self.parameter_problems.append(f'model: {error}; using the defaults')
            params, integration = model_from_options({})
        self.sim = Simulator(params, integration)
        self.dt = integration.dt
        self.unstable = step_end_problems(params, integration)
        for reason in self.unstable:
            self.get_logger().warning(f'integration.allow_unstable: {reason}')
        self.planner = TickPlanner(self.dt, self.settings['stepping.max_catchup_s'])
        self._size_step_times()
        self.ratios = RunningRatios(self.settings['ratios.window_s'])
        self.topic_mode = self.settings['excitation.source'] == 'topic'
        # rated from the substeps (any input or publish rate); horizontals and the seat's
        # rotation only from a topic (every input type carries angular motion)
        self.comfort = TickFeed(SubstepComfort(self.settings['comfort.weighting'], self.dt,
                                               horizontal=self.topic_mode,
                                               rotation=self.topic_mode,
                                               floor=self.sim.has_seat),
                                capacity=2 * round(COMFORT_FILTER_PERIOD_S / self.dt))
        self.source = None if self.topic_mode else build_source(self.settings)
        self.integrator = SeatIntegrator(self.dt) if self.topic_mode else None
        if self.topic_mode:
            self._start_topic_input()
        self.sim.set_seat_frequency(None)
        self.started = False

    def _max_substeps(self) -> int:
        """The most substeps one step call takes: the catch-up cap, plus the ticks of a
        wake-up left to its last."""
        merged_s = (self._ticks_per_wake() - 1) * self._period()
        return max(1, int((self.settings['stepping.max_catchup_s'] + merged_s) / self.dt
                          + 1e-6))

    def _size_step_times(self) -> None:
        self.half_steps = 0.5 * self.dt * np.arange(2 * self._max_substeps() + 1)

    # --- the tick --------------------------------------------------------------------

    def _on_tick(self) -> None:
        """The pacer's callback (under the lock): the ticks of this wake-up (one unless
        stepping.wake_rate_hz), each a model step to its clock time, then the outputs due.

        A tick of a wake-up at which nothing reads the model (no state or output due, the
        seat frequency the same) is left to the next tick, which steps through it in the same
        call: the same substeps and messages, fewer calls.
        """
        now_ns = self.pacer.now_ns()
        start = time.perf_counter()
        period_ns = round(self._period() * NS)
        stepped, merged = False, 0
        for back in range(self._ticks_per_wake() - 1, -1, -1):
            tick_ns = now_ns - back * period_ns
            due = self.outputs.due(tick_ns)
            state_due = None                # the last tick: decided on the stamp it steps to
            if back:
                at = self._model_time_at(tick_ns)
                state_due = self._state_due_at(self.planner.stamp_ns(at))
                if not state_due and not any(d.reads_model for d in due) \
                        and self._same_seat_frequency(at):
                    merged += 1
                    self._run_outputs(due)
                    continue
            stepped |= self._tick(tick_ns, state_due, merged * self._period())
            merged = 0
            self._run_outputs(due)
        if stepped:
            self.tick_stats.tick(start, time.perf_counter(), self._wake_period())

    def _run_outputs(self, due) -> None:
        for output in due:
            self._run_output(output.callback)

    def _run_output(self, callback) -> None:
        try:
            callback()
        except Exception:  # noqa: BLE001 - a live node reports and goes on
            if self.context.ok():
                self.get_logger().error(f'publishing an output failed:\n'
                                        f'{traceback.format_exc()}', throttle_duration_sec=5.0)

    def _model_clock_ns(self, now_ns: int) -> int:
        """The clock the model follows: topic input runs input.delay_s behind it."""
        if self.topic_mode:
            return now_ns - round(self.settings['input.delay_s'] * NS)
        return now_ns

    def _model_time_at(self, now_ns: int) -> float:
        """Model time once a tick at ``now_ns`` has stepped (the cap aside)."""
        return self.sim.time + self.dt * self.planner.steps_to(self._model_clock_ns(now_ns),
                                                               self.sim.time)

    def _state_due_at(self, stamp_ns: int) -> bool:
        """Whether a tick ending at ``stamp_ns`` publishes a state (it starts a state period)."""
        if not self.started or not self.state_heard:
            return False
        return self.state_cadence is None or self.state_cadence.due(stamp_ns)

    def _same_seat_frequency(self, model_time: float) -> bool:
        """Whether the tick after one ending at ``model_time`` starts with the seat frequency
        the model steps with now (the heart-rate law follows it, set once per step call)."""
        if self.source is None or not self.started:
            return True
        return self.source.frequency_hz(model_time) == self.source.frequency_hz(self.sim.time)

    def _tick(self, now_ns: int, state_due: bool | None, merged_s: float) -> bool:
        """One period's model step (and ``merged_s`` of ticks left to it), whether the model
        stepped; ``state_due`` as foreseen for the tick, None to decide on the stamp it steps
        to. An unexpected error is reported and the model restarted, never allowed to end the
        node."""
        try:
            return self._step_to_clock(now_ns, state_due, merged_s)
        except Exception:  # noqa: BLE001 - a live node reports and goes on
            if not self.context.ok():
                return False  # shutting down: the publishers are going
            self.tick_errors += 1
            self.get_logger().error(f'tick failed (#{self.tick_errors}), model restarted:\n'
                                    f'{traceback.format_exc()}', throttle_duration_sec=5.0)
            self._reset_state()
            return False

    def _step_to_clock(self, now_ns: int, state_due: bool | None, merged_s: float) -> bool:
        """Advance the model to clock time ``now_ns``, publish the state if due; whether it
        stepped."""
        now_ns = self._model_clock_ns(now_ns)
        if not self.started:
            if now_ns <= 0 or (self.recorder is not None and not self.recorder.ready()):
                return False  # use_sim_time and no /clock yet, or no recorder listening yet
            self.planner.restart(now_ns)
            self.started = True
            self._count_listeners()
            return False
        if now_ns < self.planner.origin_ns + round(self.sim.time * NS) - NS:
            self.get_logger().warning('clock jumped back by more than 1 s: model time '
                                      're-anchored to the clock (state kept)')
            self.planner.origin_ns = now_ns - round(self.sim.time * NS)
            if self.topic_mode:
                self.topic_input.reset(self.epoch_ns)
        steps = self.planner.plan(now_ns, self.sim.time, merged_s)
        if steps == 0:
            return False
        times = self.sim.time + self.half_steps[:2 * steps + 1]
        seat = self._seat_points(times)
        if self.source is not None:
            self.sim.set_seat_frequency(self.source.frequency_hz(times[0]))
        accel = self.sim.advance(seat)
        if not self.sim.is_finite():
            self._diverged()
            return False
        seat_ends, floor_ends = seat[2::2], None
        if self.sim.has_seat:      # the input is the floor: the seat surface is the pelvis
            seat_ends, floor_ends = self.sim.last_seat_accelerations[:, 0], seat_ends
        self.ratios.update(self.sim.time, seat_ends, accel)
        self._add_comfort_rows(seat_ends, accel, floor_ends)
        seat_now = self.seat_now = self._seat_kinematics(seat)
        stamp_ns = self.planner.stamp_ns(self.sim.time)
        if state_due is None:
            state_due = self._state_due_at(stamp_ns)
        if state_due:
            self.state_pub.publish(self.state_bytes.fill(
                stamp_ns, self.sim.time, seat_now, self.sim.displacement, self.sim.velocity,
                accel[-1]))
        if self.seat_heard:
            self._publish_seat_input(seat, steps)
        return True

    def _publish_seat_input(self, seat: np.ndarray, steps: int) -> None:
        """The input at the tick's end and one publish period apart before it, back to the
        previous tick: a tick that caught up after a stall would otherwise leave a hole in
        recordings that a replay interpolates across, rating motion the node never had."""
        stride = max(1, round(self._period() / self.dt))
        count = max(1, round(steps / stride))
        for end in range(steps - stride * (count - 1), steps + 1, stride):
            stamp_ns = self.planner.stamp_ns(self.sim.time - (steps - end) * self.dt)
            fill_seat_imu(self.seat_msg, stamp_ns, seat[2 * end])
            self.seat_pub.publish(self.seat_msg)

    def _diverged(self) -> None:
        self.divergences += 1
        self.get_logger().error(
            f'model state went non-finite at t={self.sim.time:.4f} s '
            f'(divergence #{self.divergences}); resetting to equilibrium and going on')
        self._reset_state()

    def _period(self) -> float:
        return 1.0 / self.settings['publish_rate_hz']

    def _ticks_per_wake(self) -> int:
        return ticks_per(self.settings['stepping.wake_rate_hz'], self.settings['publish_rate_hz'])

    def _wake_period(self) -> float:
        return self._ticks_per_wake() * self._period()

    # --- reset and shutdown -------------------------------------------------------------

    def _locked(self, callback):
        """``callback`` run under the node's lock (the tick runs on a thread of its own)."""
        @wraps(callback)
        def locked(*args):
            with self.lock:
                return callback(*args)
        return locked

    def _reset_state(self) -> None:
        self.sim.reset()
        self.ratios.reset()
        self.comfort.reset()
        if self.integrator is not None:
            self.integrator.reset()
        self.started = False

    def _on_reset(self, request, response):
        if self.pending_reset:
            applied = ', '.join(sorted(self.pending_reset))
            self.pending_reset.clear()
            self._build_simulation()
            self.markers.configure(self.sim.params, self.settings)
            response.message = f'restarted from equilibrium; applied {applied}'
        else:
            self._reset_state()
            response.message = 'restarted from equilibrium'
        self.get_logger().info(f'~/reset: {response.message}')
        response.success = True
        return response

    def _prediction_start(self, from_live: bool):
        """What ~/predict_comfort starts from: a cheap snapshot, taken under the lock."""
        return (self.sim.params, self.sim.integration, self.sim.state if from_live else None,
                self.comfort.bank.weighting)

    def shutdown(self) -> None:
        """Stop stepping, then the recorder child (it finalises its file), before the node
        goes."""
        self.pacer.stop()
        self.prediction.shutdown()
        if self.recorder is not None:
            self.recorder.stop()


def main(args: list[str] | None = None) -> int:
    """Run the node until SIGINT/SIGTERM; exit status 0 on a clean stop."""
    stop = StopRequest(args if args is not None else sys.argv)
    sys.setswitchinterval(SWITCH_INTERVAL_S)
    node = None
    try:
        node = OccupantNode()  # a signal may come while it starts: stepping already runs
        collect_between_ticks(node)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        stop.spin(executor, node.context)
    finally:
        if node is not None:
            node.shutdown()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
