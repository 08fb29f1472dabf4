"""What the occupant node reports about itself: /diagnostics, one status per part (stepping,
seat input, model, parameters, prediction, recorder) assembled from what the node counts,
and the start-up log line.
"""

import time

from diagnostic_msgs.msg import DiagnosticArray

from seat_occupant_sim.model import aot
from seat_occupant_sim.model.seats import seat_text
from seat_occupant_sim.ros import diagnostics as diag
from seat_occupant_sim.seat_motion import InputState


class NodeDiagnostics:
    """OccupantNode's diagnostics (a mixin: the methods read the node's parts)."""

    def _publish_diagnostics(self) -> None:
        now = time.monotonic()
        elapsed, self.diag_window_start = now - self.diag_window_start, now
        array = DiagnosticArray()
        array.header.stamp = self.get_clock().now().to_msg()
        array.status = [self._stepping_status(elapsed), self._input_status(),
                        self._model_status(), self._parameter_status(),
                        self.prediction.status(self.diag_status)]
        if self.recorder is not None:
            array.status.append(self.recorder.status())
        self.diag_pub.publish(array)

    def _stepping_status(self, elapsed: float):
        values = self.tick_stats.report(self._wake_period(), elapsed)
        values += diag.key_values([('model_time_s', self.sim.time),
                                   ('skipped_model_time_s', self.planner.skipped_s),
                                   ('capped_ticks', self.planner.capped_ticks),
                                   ('substep_dt_s', self.dt),
                                   ('ticks_per_wake', self._ticks_per_wake()),
                                   ('scheduling', self.pacer.scheduling.describe())])
        late = self.planner.capped_ticks > 0
        scheduling = self.pacer.scheduling
        refused = bool(scheduling.requested and not scheduling.granted)
        message = 'fell behind: backlog dropped' if late else 'keeping up'
        if refused:
            message += '; realtime priority refused'
        return self.diag_status('stepping', diag.WARN if late or refused else diag.OK, message,
                                values)

    def _input_status(self):
        name = 'seat input'
        if not self.topic_mode:
            return self.diag_status(name, diag.OK, self.source.describe(),
                               diag.key_values([('source', self.settings['excitation.source'])]))
        now_ns = self.get_clock().now().nanoseconds
        values = self.topic_input.diagnostics(now_ns)
        values['topic'] = self.settings['input.topic']
        values['lost_in_transport'] = str(self.subscriber.lost)
        rejected = self.topic_input.gate.rejected
        values['rejected_total'] = str(rejected)
        key_values = [diag.KeyValue(key=k, value=v) for k, v in values.items()]
        state = self.topic_input.state(now_ns)
        frame = self.topic_input.frame
        self._log_vertical(frame)
        self._log_gaps()
        if frame.failure is not None:
            return self.diag_status(name, diag.ERROR, frame.failure, key_values)
        searching = f'; {frame.unresolved()}' if frame.searching else ''
        if state is not InputState.OK:
            seat = ('at rest' if self.settings['input.stale_policy'] == 'zero' or searching
                    else 'holding the last sample')
            return self.diag_status(name, diag.WARN, f'{state.name.lower()}: {state.value}; '
                                    f'seat taken as {seat}{searching}', key_values)
        if searching:
            return self.diag_status(name, diag.WARN, f'receiving, seat at rest{searching}',
                                    key_values)
        if self.topic_input.gaps.recent():
            return self.diag_status(name, diag.WARN, f'receiving; {self._gap_cause()}',
                                    key_values)
        return self.diag_status(name, diag.WARN if rejected else diag.OK,
                                f'receiving; {rejected} samples rejected' if rejected
                                else 'receiving', key_values)

    def _gap_cause(self) -> str:
        return (f'{self.topic_input.gaps.describe()}: the sensor paused, or samples were lost '
                f'on the way (the node\'s input queue, input.qos_depth '
                f'{self.settings["input.qos_depth"]}, overflows unreported while the node is '
                'held up)')

    def _log_gaps(self) -> None:
        """A warning line when gaps came since the last diagnostics."""
        count = self.topic_input.gaps.count
        if count > self.gaps_logged:
            self.get_logger().warning(f'seat input: {self._gap_cause()}')
        self.gaps_logged = count

    def _log_vertical(self, frame) -> None:
        """One log line when the auto vertical is found or found anew."""
        found = (frame.found_ns, frame.reorientations)
        if frame.found_ns is not None and found != self.vertical_logged:
            self.get_logger().info(f'seat input {frame.describe()}')
        self.vertical_logged = found

    def _model_status(self):
        kernels = aot.status()
        values = diag.key_values([('finite', self.sim.is_finite()),
                                  ('divergence_resets', self.divergences),
                                  ('tick_errors', self.tick_errors),
                                  ('pending_until_reset', ','.join(sorted(self.pending_reset))),
                                  ('kernels', kernels),
                                  ('unstable_step', '; '.join(self.unstable))]
                                 + self._seat_values())
        if self.divergences or self.tick_errors:
            return self.diag_status('model', diag.ERROR,
                               f'state went non-finite {self.divergences} time(s), tick failed '
                               f'{self.tick_errors} time(s); restarted each time', values)
        if self.unstable:
            return self.diag_status('model', diag.WARN,
                               'unstable step (integration.allow_unstable): accelerations, '
                               'ratios and comfort figures are meaningless', values)
        if kernels != 'aot':  # works, but numba's JIT makes the node far heavier
            return self.diag_status('model', diag.WARN,
                               f'finite; kernels: {kernels}', values)
        seat = self.sim.seat_summary()
        return self.diag_status('model', diag.OK, 'finite' if seat is None else
                                f'finite; {seat_text(seat)}', values)

    def _seat_values(self) -> list:
        """The seat under the pelvis (Simulator.seat_summary: its suspension's end-stop
        contacts and largest travel since reset), as the replay summary gives it."""
        seat = self.sim.seat_summary()
        if seat is None:
            return [('mounting', 'seat')]
        return [(k if k == 'mounting' else f'seat_{k}', v) for k, v in seat.items()
                if v is not None]

    def _parameter_status(self):
        values = diag.key_values([(f'refused_{i}', p)
                                  for i, p in enumerate(self.parameter_problems[-5:])])
        if self.parameter_problems:
            return self.diag_status('parameters', diag.WARN, self.parameter_problems[-1],
                                    values)
        return self.diag_status('parameters', diag.OK, 'all accepted', values)

    def _log_startup(self) -> None:
        s = self.settings
        p = self.sim.params
        source = ('topic ' + s['input.topic'] + f' ({s["input.type"]}, axis {s["input.axis"]}, '
                  f'delay {s["input.delay_s"] * 1e3:g} ms)' if self.topic_mode
                  else self.source.describe())
        self.get_logger().info(
            f'occupant model {s["model.preset"]} (friction {p.friction.model}, thorax on '
            f'{p.thorax_anchor}), {self.sim.integration.method} dt={self.dt:g} s; seat motion: '
            f'{source}; publishing state at {s["publish_rate_hz"]:g} Hz, ratios over '
            f'{s["ratios.window_s"]:g} s at {s["ratios.rate_hz"]:g} Hz, comfort '
            f'({s["comfort.weighting"]}) at {s["comfort.rate_hz"]:g} Hz'
            + (', ' + self.recorder.describe() if self.recorder else '')
            + ('' if p.seat is None else f'; the input is the floor under the seat {p.seat.name}'))
        if aot.status() != 'aot':
            self.get_logger().warning(f'compiled kernels: {aot.status()}; numba\'s JIT makes '
                                      'the node much larger than the ahead-of-time build '
                                      '(make setup builds it)')
