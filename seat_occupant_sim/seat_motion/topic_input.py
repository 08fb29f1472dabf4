"""Seat input from a topic: gate, seat frame, sample streams, input delay and stale policy.

Each reading (sensor x, y, z, with its angular vector) is gated, moved from the sensor to
the seat by the SeatPosition (rigid-body motion; nothing when the seat is at the sensor),
turned into seat motion by the SeatFrame (vertical rule, levelled horizontals) and kept in
SampleStreams with one stamp rule: the vertical drives the model, it and the horizontals and
the seat's angular acceleration (roll, pitch, yaw) are rated for comfort. While the frame
searches for the vertical (auto) a reading is accepted but left out (the frame counts it;
the seat is then as with no input), so the search never rejects: the first steady run
starts the seat motion.

The node steps the model at its own fixed rate to the *input time* ``now - delay_s`` (in
seconds since ``origin_ns``), asking ``seat_acceleration`` for its substep grid. The delay
lets samples arrive before the model needs them, so the grid is interpolated between
samples on both sides instead of holding the newest; it costs that much latency of the
published state. A sample stamped earlier than the grid already stepped is still used from
then on, and counted as late (raise the delay if that count grows).

Gaps in the accepted stamps (stamp_gaps: the log reader's rule) are counted with the
samples they span: samples that never came, which DDS does not report when they overflowed
the node's own input queue while it was held up (a deeper input.qos_depth keeps them).

The input is STALE when the newest accepted sample is more than stale_timeout_s older than
the input time; with policy 'zero' the seat is then at rest (the occupant settles), with
'hold' it keeps the last value. Model time never jumps: the node keeps stepping, and when
samples resume the grid follows them again from their first stamp.
"""

from __future__ import annotations

import enum
import math

import numpy as np

from seat_occupant_sim import contract
from seat_occupant_sim.seat_motion.sample_gate import SampleGate
from seat_occupant_sim.seat_motion.sample_rule import Rejection
from seat_occupant_sim.seat_motion.sample_stream import SampleStream
from seat_occupant_sim.seat_motion.seat_frame import SeatFrame
from seat_occupant_sim.seat_motion.seat_position import SeatPosition, seat_axes
from seat_occupant_sim.stamp_gaps import StampGaps


class InputState(enum.Enum):
    """State of the topic input for diagnostics."""

    NO_DATA = 'no sample accepted yet'
    OK = 'receiving'
    STALE = 'no sample within the stale timeout'


class TopicInput:
    """Accepts samples as they arrive and serves seat acceleration at input times.

    Args:
        origin_ns: clock reading that is input time 0 (e.g. the node's start).
        gate: the sample validator (a default SampleGate if None).
        frame: the vertical rule (a default SeatFrame, auto, if None); its max_gap_s
            should be stale_timeout_s (a stale input restarts an unfinished gravity window).
        position: where the seat is and what the angular vector is (a SeatPosition: the
            seat at the sensor, angular velocity, if None); its max_gap_s likewise.
        delay_s: how far behind the clock the model is stepped (>= 0).
        stale_timeout_s: the stale limit (> 0); should exceed the sample period.
        stale_policy: 'zero' or 'hold'.
        capacity: samples kept at most.
    """

    def __init__(self, origin_ns: int, gate: SampleGate | None = None,
                 frame: SeatFrame | None = None, position: SeatPosition | None = None,
                 delay_s: float = contract.DELAY_S,
                 stale_timeout_s: float = contract.STALE_TIMEOUT_S,
                 stale_policy: str = contract.DEFAULT_STALE_POLICY, capacity: int = 16384):
        if not (math.isfinite(delay_s) and delay_s >= 0.0):
            raise ValueError(f'delay_s must be finite and >= 0, got {delay_s!r}')
        self.gate = gate if gate is not None else SampleGate()
        self.frame = frame if frame is not None else SeatFrame(max_gap_s=stale_timeout_s)
        self.position = (position if position is not None
                         else SeatPosition(max_gap_s=stale_timeout_s))
        self.delay_s = float(delay_s)
        self._vertical = SampleStream(capacity, stale_timeout_s, stale_policy, origin_ns)
        self.horizontal = tuple(SampleStream(capacity, stale_timeout_s, stale_policy, origin_ns)
                                for _ in range(2))
        self.rotation = tuple(SampleStream(capacity, stale_timeout_s, stale_policy, origin_ns)
                              for _ in range(3))
        self.late = 0
        self.gaps = StampGaps()                 # in the accepted stamps, left out or not
        self.newest_ns: int | None = None      # the newest sample accepted, left out or not
        self.first_ns: int | None = None       # the first (since a reset): where input began
        self._stepped_to_s = -math.inf
        self._pending: list[tuple[int, float, float, float]] = []   # accepted, not yet streamed
        self._pending_turn: list[tuple[int, float, float, float]] = []  # angular, likewise
        self._moving_t: list[int] = []            # accepted readings, not yet at the seat
        self._moving: list[tuple[float, ...]] = []
        self._axes: tuple | None = None           # (frame.up, seat_axes of it)

    def reset(self, origin_ns: int) -> None:
        """Start over (clock jumped back, or the model was reset): new origin, no samples."""
        self._pending = []
        self._pending_turn = []
        self._moving_t, self._moving = [], []
        self.position.reset()
        for stream in self._streams:
            stream.clear()
            stream.origin_ns = int(origin_ns)
        self.gate.reset()
        self.gaps.restart()
        self.newest_ns = None
        self.first_ns = None
        self._stepped_to_s = -math.inf

    @property
    def stream(self) -> SampleStream:
        """The vertical seat acceleration's stream, every accepted sample in it."""
        self._flush()
        return self._vertical

    @property
    def _streams(self) -> tuple[SampleStream, ...]:
        return (self._vertical,) + self.horizontal + self.rotation

    def offer(self, stamp_ns: int, xyz: tuple[float, float, float], frame_id: str,
              now_ns: int, angular: tuple[float, float, float] = (0.0, 0.0, 0.0)
              ) -> Rejection | None:
        """Validate one raw reading (sensor x, y, z; its angular vector as the SeatPosition
        takes it) and keep its seat motion if accepted. The seat at the sensor, a reading's
        seat motion is known at once; away from it, it is found with the angular motion, per
        tick (SeatPosition: with an Imu when the next sample has come), and a refusal of the
        vertical rule is then counted there."""
        x, y, z = xyz
        finite = math.isfinite(x + y + z + sum(angular))
        peak = max(abs(x), abs(y), abs(z)) if finite else math.nan
        reason = self.gate.check(stamp_ns, peak, frame_id, now_ns)
        if reason is not None:
            return reason
        if self.first_ns is None:
            self.first_ns = int(stamp_ns)
        self._moving_t.append(int(stamp_ns))
        self._moving.append((x, y, z, *angular))
        if not self.position.active and not self._to_seat(int(stamp_ns), float(x), float(y),
                                                          float(z)):
            return Rejection.NO_VERTICAL
        return None

    def _to_seat(self, stamp_ns: int, x: float, y: float, z: float,
                 sensor: list[float] | None = None) -> bool:
        """One reading at the seat through the vertical rule into the pending samples (left
        out while the rule searches for the vertical); False (and counted) if it has none."""
        seat = self.frame.transform_one(stamp_ns, x, y, z, sensor)
        if seat is None:
            if self.frame.failure is None:
                self.newest_ns = int(stamp_ns)
                return True               # left out while the vertical is searched: counted
            self.gate.refuse(Rejection.NO_VERTICAL)
            return False
        if self._vertical.seconds(stamp_ns) < self._stepped_to_s:
            self.late += 1
        self.newest_ns = int(stamp_ns)
        self._pending.append((stamp_ns, *seat))
        return True

    def _move(self) -> None:
        """The readings offered since the last tick through the SeatPosition, in one array
        call (a call per message costs the subscriber tens of microseconds)."""
        if not self._moving:
            return
        stamps = np.array(self._moving_t, dtype=np.int64)
        rows = np.array(self._moving, dtype=float).reshape(-1, 6)
        self._moving_t, self._moving = [], []
        self.gaps.update(stamps)
        moved, turn = self.position.push(stamps, rows[:, :3], rows[:, 3:],
                                         np.zeros(stamps.size, dtype=np.int64))
        if self.position.active:
            for stamp, (x, y, z), sensor in zip(moved.t_ns.tolist(), moved.linear.tolist(),
                                                moved.sensor.tolist()):
                self._to_seat(stamp, x, y, z, sensor)
        if turn.t_ns.size and self.frame.failure is None:
            if self._axes is None or self._axes[0] is not self.frame.up:  # found, or reset
                self._axes = (self.frame.up, seat_axes(self.frame.up, self.frame.forward_axis))
            alpha = turn.alpha @ self._axes[1].T
            self._pending_turn += [(t, *a) for t, a in zip(turn.t_ns.tolist(), alpha.tolist())]

    def _flush(self) -> None:
        """Accepted samples into the streams, one numpy call per stream (per tick, not per
        message: the subscriber's cost per message stays a few microseconds)."""
        self._move()
        for pending, streams in ((self._pending, (self._vertical,) + self.horizontal),
                                 (self._pending_turn, self.rotation)):
            if not pending:
                continue
            stamps, *columns = zip(*pending)
            pending.clear()
            if streams is not self.rotation:
                columns = (columns[2], columns[0], columns[1])   # vertical, fore, lateral
            stamps = np.array(stamps, dtype=np.int64)
            for stream, values in zip(streams, columns):
                stream.extend(stamps, np.array(values))

    def input_time_s(self, now_ns: int) -> float:
        """The time (s since origin) the model should be stepped to at clock reading now_ns."""
        return self.stream.seconds(now_ns) - self.delay_s

    def seat_horizontal(self, times_s: np.ndarray) -> np.ndarray:
        """(n, 2) levelled fore-aft and lateral seat acceleration at times_s, by the same
        stamp rule as the vertical; call before seat_acceleration for the same grid."""
        self._flush()
        return np.column_stack([stream.values_at(times_s) for stream in self.horizontal])

    def seat_rotation(self, times_s: np.ndarray) -> np.ndarray:
        """(n, 3) angular acceleration of the seat about its fore-aft, lateral and vertical
        axes (rad/s^2) at times_s, by the same stamp rule; call before seat_acceleration."""
        self._flush()
        return np.column_stack([stream.values_at(times_s) for stream in self.rotation])

    def seat_acceleration(self, times_s: np.ndarray) -> np.ndarray:
        """Seat acceleration on the grid times_s (input times); forgets samples behind it."""
        self._flush()
        values = self.stream.values_at(times_s)
        end = float(np.max(times_s))
        self._stepped_to_s = max(self._stepped_to_s, end)
        for stream in self._streams:
            stream.drop_before(end)
        return values

    def state(self, now_ns: int) -> InputState:
        """NO_DATA, STALE or OK at clock reading now_ns, by the samples accepted (those
        left out while the vertical is searched for included: the input is there)."""
        if self.newest_ns is None:
            return InputState.NO_DATA
        age_s = self.input_time_s(now_ns) - self._vertical.seconds(self.newest_ns)
        return InputState.STALE if age_s > self._vertical.stale_after_s else InputState.OK

    def age_s(self, now_ns: int) -> float:
        """Clock time since the newest accepted sample's stamp (inf if none)."""
        newest = self.newest_ns
        return math.inf if newest is None else (int(now_ns) - newest) * 1e-9

    def diagnostics(self, now_ns: int) -> dict[str, str]:
        """Key/value pairs for a diagnostic_msgs/DiagnosticStatus."""
        values = {'state': self.state(now_ns).name,
                  'vertical': self.frame.describe(),
                  'seat_position': self.position.describe(),
                  **{key: '' if value is None else f'{value:g}'
                     for key, value in self.frame.report().items()},
                  'stale_policy': self.stream.stale_policy,
                  'newest_sample_age_s': f'{self.age_s(now_ns):.4f}',
                  'first_sample_stamp_ns': '' if self.first_ns is None else str(self.first_ns),
                  'late_samples': str(self.late),
                  'gaps': str(self.gaps.count), 'missing_samples': str(self.gaps.missing),
                  'largest_gap_s': f'{self.gaps.largest_s:.4f}',
                  'overflow_dropped': str(self.stream.overflow_dropped)}
        values.update({f'rejected_{name.lower()}': str(n)
                       for name, n in self.gate.counts.items() if name != 'ACCEPTED'})
        values['accepted'] = str(self.gate.accepted)
        values.update({f'points_{name}': str(n) for name, n in self.stream.totals.items()})
        return values
