"""The occupant node's slower outputs (ratios, comfort and health, markers, the ratios log)
and the schedule that times them and the stepping pacer from the settings.
"""

import numpy as np

from seat_occupant_sim import contract
from seat_occupant_sim.comfort.health import assess_meter_figures, message_fields
from seat_occupant_sim.comfort.seat_value import published_seat_values
from seat_occupant_sim.comfort.substep_comfort import COMFORT_BODIES
from seat_occupant_sim.model import BODY_NAMES
from seat_occupant_sim.ros.gc_tuning import schedule_collections
from seat_occupant_sim.ros.messages import fill_comfort, fill_health, fill_ratios
from seat_occupant_sim.ros.output_schedule import never
from seat_occupant_sim.ros.pacing import start_pacer
from seat_occupant_sim.ros.tick_rates import state_cadence

LISTENERS_PERIOD_S = 0.1  # a new subscriber gets state within this (see _count_listeners)
COMFORT_FILTER_PERIOD_S = 0.05  # how often the buffered ticks go through the comfort filters


class NodeOutputs:
    """OccupantNode's outputs after the state (a mixin: they read the node's parts)."""

    def _count_listeners(self) -> None:
        """Whether anyone subscribes to the per-tick topics; nobody: no message is built.
        Refreshed at LISTENERS_PERIOD_S: asking rmw every tick costs a call per topic."""
        self.state_heard = self.state_pub.get_subscription_count() > 0
        self.seat_heard = self.seat_pub is not None and self.seat_pub.get_subscription_count() > 0

    def _add_comfort_rows(self, seat_ends, accel, floor_ends) -> None:
        """The tick's substep rows to the comfort filters: seat, the rated bodies, the floor
        (with a seat under the pelvis) and (from a topic) the levelled horizontals."""
        columns = [accel[:, COMFORT_BODIES]]
        if floor_ends is not None:
            columns.append(floor_ends[:, None])
        if self.topic_mode:
            columns.append(self.seat_xy)
        self.comfort.add(seat_ends, columns[0] if len(columns) == 1 else np.hstack(columns))

    def _publish_ratios(self) -> None:
        if self.started:
            fill_ratios(self.ratios_msg, self.planner.stamp_ns(self.sim.time), self.ratios)
            self.ratios_pub.publish(self.ratios_msg)

    def _filter_comfort(self) -> None:
        self.comfort.flush()  # self.comfort is replaced when a reset rebuilds the model

    def _publish_comfort(self) -> None:
        if not self.started:
            return
        stamp = self.planner.stamp_ns(self.sim.time)
        every = self.comfort.figures()
        seat_values = published_seat_values(every)
        for location, figures in every.items():
            fill_comfort(self.comfort_msg, stamp, location, figures, seat_values[location])
            self.comfort_pub.publish(self.comfort_msg)
        health = assess_meter_figures(every)      # the exposure so far (comfort.health)
        if health is not None:
            fill_health(self.health_msg, stamp, message_fields(health))
            self.health_pub.publish(self.health_msg)

    def _publish_markers(self) -> None:
        if self.started:
            self.markers.publish(self.planner.stamp_ns(self.sim.time), self.sim.displacement,
                                 self.seat_now[0], self.ratios.peak(), self.sim.seat_travel)

    def _log_ratios(self) -> None:
        peak = ', '.join(f'{n} {r:.3f}' for n, r in zip(BODY_NAMES, self.ratios.peak()))
        self.get_logger().info(f't={self.sim.time:.1f} s  peak AR over '
                               f'{self.ratios.window_s:g} s: {peak}')

    def _start_timers(self) -> None:
        """(Re)time the stepping pacer and the slower outputs from the settings."""
        s = self.settings
        self.state_cadence = state_cadence(s['state.rate_hz'])
        if self.pacer is None:
            with self.lock:  # the first tick (which reads self.pacer) waits for the name
                self.pacer = start_pacer(self, self._wake_period(), self._on_tick, self.lock,
                                         s['stepping.realtime_priority'])
            self._log_scheduling()
        else:
            self.pacer.set_period(self._wake_period())
        period_ns = contract.period_ns      # a rate's message period on the node's clock
        self.outputs.set('ratios', period_ns(s['ratios.rate_hz']), self._publish_ratios)
        self.outputs.set('comfort', period_ns(s['comfort.rate_hz']), self._publish_comfort)
        self.outputs.set('comfort_filter', _ns(COMFORT_FILTER_PERIOD_S), self._filter_comfort,
                         reads_model=never)
        self.outputs.set('listeners', _ns(LISTENERS_PERIOD_S), self._count_listeners,
                         reads_model=never)
        self.outputs.set('diagnostics', period_ns(s['diagnostics.rate_hz']),
                         self._publish_diagnostics)
        self.outputs.set('log', _ns(s['log.ratios_period_s']), self._log_ratios)
        self.outputs.set('markers', period_ns(s['markers.rate_hz']), self._publish_markers,
                         reads_model=self.markers.heard)
        schedule_collections(self.outputs)

    def _restart_pacer(self) -> None:
        """use_sim_time changed: the tick moves between its thread and a ROS timer."""
        self.pacer.stop(wait=False)  # under the lock, which the thread may be waiting for
        self.pacer = start_pacer(self, self._wake_period(), self._on_tick, self.lock,
                                 self.settings['stepping.realtime_priority'])
        self._log_scheduling()

    def _log_scheduling(self) -> None:
        scheduling = self.pacer.scheduling
        if scheduling.requested and not scheduling.granted:
            self.get_logger().warning(f'stepping.realtime_priority: {scheduling.describe()}')
        elif scheduling.granted:
            self.get_logger().info(f'stepping thread under {scheduling.describe()}')


def _ns(seconds: float) -> int:
    """A period in seconds as the OutputSchedule counts it."""
    return round(seconds * 1e9)
