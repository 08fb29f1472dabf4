"""The seat motion the occupant node steps with: an internal source's exact kinematics, or a
topic's samples (gated, levelled, integrated), with a throttled log of rejected samples.
"""

import time

import numpy as np

from seat_occupant_sim.ros.seat_input import TopicSeatSubscriber, topic_input_from

REJECTION_LOG_PERIOD_S = 5.0


class NodeSeatMotion:
    """OccupantNode's seat motion (a mixin: it reads the node's settings and input)."""

    def _start_topic_input(self) -> None:
        """Fresh input state (limits from the settings); one subscription for the node's life."""
        self.topic_input = topic_input_from(self.settings, self.epoch_ns)
        self.gaps_logged = 0
        if self.subscriber is None:
            self.subscriber = TopicSeatSubscriber(self, self.settings, self.topic_input, self.lock,
                                                  self._on_rejected_sample)
        self.subscriber.input = self.topic_input

    def _on_rejected_sample(self, rejection, stamp_ns: int, xyz, frame: str) -> None:
        now = time.monotonic()
        if now - self.last_rejection_log.get(rejection, -1e9) >= REJECTION_LOG_PERIOD_S:
            self.last_rejection_log[rejection] = now
            count = self.topic_input.gate.counts[rejection.name]
            why = self.topic_input.frame.failure if self.topic_input.frame.failure else ''
            self.get_logger().warning(
                f'seat sample rejected ({rejection.name}: {rejection.value}): '
                f'linear acceleration={tuple(xyz)!r} m/s^2, stamp={stamp_ns} ns, '
                f'frame={frame!r}; {count} rejected for this reason so far'
                + (f'; {why}' if why else ''))

    def _seat_points(self, times: np.ndarray) -> np.ndarray:
        """Seat acceleration at the tick's substep points (model time ``times``).

        An internal source also gives the exact seat displacement and velocity at the
        tick's end; topic input integrates them (with drift control) instead.
        """
        if not self.topic_mode:
            displacement, velocity, accel = self.source.kinematics(times)
            self.seat_end = (float(displacement[-1]), float(velocity[-1]), float(accel[-1]))
            return accel
        offset = (self.planner.origin_ns - self.epoch_ns) * 1e-9
        self.seat_xy = np.hstack((self.topic_input.seat_horizontal(times[2::2] + offset),
                                  self.topic_input.seat_rotation(times[2::2] + offset)))
        return self.topic_input.seat_acceleration(times + offset)

    def _seat_kinematics(self, seat: np.ndarray) -> tuple[float, float, float]:
        """Seat surface (displacement, velocity, acceleration) at the end of the tick: the
        input's, and with a seat under the pelvis the pelvis's motion over it added."""
        if not self.topic_mode:
            base = self.seat_end
        else:
            velocity, displacement = self.integrator.update(seat)
            base = float(displacement[-1]), float(velocity[-1]), float(seat[-1])
        if not self.sim.has_seat:
            return base
        return tuple(b + p for b, p in zip(base, self.sim.pelvis_relative))
