"""Parameters of the occupant node: each change checked (refused with the reason, noted for
diagnostics) and applied at once or at the next ~/reset, as its option says.
"""

from rcl_interfaces.msg import SetParametersResult

from seat_occupant_sim.ros.model_rule import cross_check
from seat_occupant_sim.ros.parameter_binding import check_value
from seat_occupant_sim.ros.seat_sources import build_source

# The seat frame's settings, in SeatFrame.configure's order: they change no model, so they
# apply at once, to a running input.
AXIS_SETTINGS = ('input.axis', 'input.forward_axis', 'input.remove_gravity')
APPLIES_NOTE = {'runtime': '', 'reset': '(Takes effect at the next ~/reset.)',
                'startup': '(Read at start-up.)'}


class NodeParameters:
    """OccupantNode's parameter callbacks (a mixin: they read and set the node's settings)."""

    def _note_refusals(self, parameters) -> list:
        """Record each value that will be refused for diagnostics and the log.

        Runs before rclpy's own type and range checks, which refuse without calling
        the on-set callback; the check here is the same one _validate applies.
        """
        for parameter in parameters:
            option = self.options.get(parameter.name)
            reason = option and check_value(option, parameter.value)
            if reason:
                self.parameter_problems.append(reason)
                self.get_logger().warning(f'parameter change refused: {reason}')
        return parameters

    def _validate(self, parameters) -> SetParametersResult:
        """Refuse any value that is not acceptable, with the reason."""
        candidate = dict(getattr(self, 'settings', {}))
        for parameter in parameters:
            option = self.options.get(parameter.name)
            if option is None:
                continue  # use_sim_time and other ROS parameters
            reason = check_value(option, parameter.value)
            if reason is not None:
                return SetParametersResult(successful=False, reason=reason)  # noted already
            if hasattr(self, 'settings') and self.applies[parameter.name] == 'startup':
                return self._refuse(f'{parameter.name} is read at start-up; restart the node '
                                    'to change it')
            candidate[parameter.name] = (float(parameter.value) if option.type is float
                                         else parameter.value)
        if hasattr(self, 'settings'):
            reason = cross_check(candidate)
            if reason is not None:
                return self._refuse(reason)
        return SetParametersResult(successful=True)

    def _refuse(self, reason: str) -> SetParametersResult:
        if hasattr(self, 'settings'):
            self.parameter_problems.append(reason)
            self.get_logger().warning(f'parameter change refused: {reason}')
        return SetParametersResult(successful=False, reason=reason)

    def _apply(self, parameters) -> None:
        """Take accepted values: at once, or at the next reset."""
        changed = set()
        for parameter in parameters:
            if parameter.name == 'use_sim_time':
                self._restart_pacer()
            if parameter.name not in self.options:
                continue
            option = self.options[parameter.name]
            self.settings[parameter.name] = (float(parameter.value) if option.type is float
                                             else parameter.value)
            changed.add(parameter.name)
        for name in changed:
            if self.applies[name] == 'reset':
                self.pending_reset.add(name)
        if any(n.startswith('excitation.') and self.applies[n] == 'runtime' for n in changed) \
                and self.source is not None:
            self.source = build_source(self.settings)
        if changed.intersection(AXIS_SETTINGS) and self.topic_mode:
            self.topic_input.frame.configure(*(self.settings[name] for name in AXIS_SETTINGS))
            self.get_logger().info(f'seat axes changed: {self.topic_input.frame.describe()}')
        if 'ratios.window_s' in changed:
            self.ratios.set_window(self.settings['ratios.window_s'])
        if 'stepping.max_catchup_s' in changed:
            self.planner.max_catchup_s = self.settings['stepping.max_catchup_s']
            self._size_step_times()
        if changed & {'publish_rate_hz', 'state.rate_hz', 'stepping.wake_rate_hz',
                      'ratios.rate_hz', 'comfort.rate_hz',
                      'diagnostics.rate_hz', 'log.ratios_period_s', 'markers.rate_hz'}:
            self._size_step_times()
            self._start_timers()
        if any(name.startswith('markers.') for name in changed):
            self.markers.configure(self.sim.params, self.settings)
        if self.pending_reset & changed:
            self.get_logger().info('takes effect at the next ~/reset: '
                                   + ', '.join(sorted(self.pending_reset & changed)))
