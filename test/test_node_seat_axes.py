"""The node over real DDS: AccelWithCovarianceStamped at 100 Hz from a tilted sensor, the node
publishing state at 50 Hz, still gives ride comfort of seat (three axes), head and torso, and
/diagnostics states the vertical it found."""

import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelWithCovarianceStamped
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Imu
from std_srvs.srv import Trigger

from helpers import iso_weighting as iso
from helpers.graph import newest_values
from helpers.node_process import NodeProcess
from seat_occupant_msgs.msg import OccupantState, RideComfort

G = 9.80665
TONE_HZ, AMPLITUDE = 4.0, 2.0                     # vertical seat tone, m/s^2
SWAY_HZ, SWAY = 1.5, 0.6                          # fore-aft tone, m/s^2
EULER_DEG = (20.0, 10.0, 165.0)                   # yaw, pitch, roll: nearly upside down
# Each sample goes out LEAD_S before the time it is stamped for (the node takes samples up to
# input.max_future_s ahead, set to twice this): it waits in the node's input until its time
# comes, so a stall of the publisher or of the node shorter than LEAD_S makes no sample late.
LEAD_S = 2.0


class TiltedAccel:
    """Imu or AccelWithCovarianceStamped at rate_hz from a sensor rotated by EULER_DEG, stamped
    on a regular grid; a late timer callback sends every sample that has fallen due since."""

    def __init__(self, probe, msg_type, rate_hz: float = 100.0) -> None:
        self.probe = probe
        self.msg_type = msg_type
        self.rotation = Rotation.from_euler('zyx', EULER_DEG, degrees=True).as_matrix()
        self.publisher = probe.node.create_publisher(msg_type, 'seat/imu', 1000)
        self.period_ns = round(1e9 / rate_hz)
        self.t0_ns = None
        self.sent = 0
        probe.node.create_timer(1.0 / rate_hz, self.publish)

    def publish(self) -> None:
        due_ns = self.probe.node.get_clock().now().nanoseconds + int(LEAD_S * 1e9)
        self.t0_ns = self.t0_ns or due_ns
        while self.t0_ns + self.sent * self.period_ns <= due_ns:
            self._send(self.t0_ns + self.sent * self.period_ns)
            self.sent += 1

    def _send(self, stamp_ns: int) -> None:
        t = (stamp_ns - self.t0_ns) * 1e-9
        world = np.array([SWAY * math.sin(2 * math.pi * SWAY_HZ * t), 0.0,
                          G + AMPLITUDE * math.sin(2 * math.pi * TONE_HZ * t)])
        x, y, z = (world @ self.rotation).tolist()
        msg = self.msg_type()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        msg.header.frame_id = 'seat'
        linear = msg.linear_acceleration if self.msg_type is Imu else msg.accel.accel.linear
        linear.x, linear.y, linear.z = x, y, z
        self.publisher.publish(msg)


def _stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def _first_sample_after_reset(states, source, span_start_ns: int) -> tuple[int, int]:
    """From the node's states over the span: when its seat left rest, and the stamp of the
    first sample it took after the reset (the grid stamp between the last state holding that
    sample's value and the first state following the tone whose tone is nearest the value)."""
    def tone(stamp_ns):
        return AMPLITUDE * math.sin(2 * math.pi * TONE_HZ * (stamp_ns - source.t0_ns) * 1e-9)
    span = [(_stamp_ns(m), m.seat_acceleration) for m in states if _stamp_ns(m) >= span_start_ns]
    moving = next(i for i, (_, seat) in enumerate(span) if seat != 0.0)
    held = span[moving][1]
    following = next(i for i in range(moving, len(span)) if span[i][1] != held)
    after, before = span[following][0], span[following - 1][0]
    first_k, last_k = ((stamp - source.t0_ns) // source.period_ns for stamp in (before, after))
    grid = [source.t0_ns + k * source.period_ns for k in range(first_k, last_k + 2)]
    return span[moving][0], min(grid, key=lambda stamp: abs(tone(stamp) - held))


@pytest.mark.parametrize('input_type, msg_type', [('accel_cov', AccelWithCovarianceStamped),
                                                  ('imu', Imu)])
def test_tilted_100_hz_input_gives_three_axis_comfort_at_50_hz_publishing(tmp_path, probe,
                                                                          input_type, msg_type):
    comfort = probe.listen(RideComfort, 'occupant/ride_comfort')
    states = probe.listen(OccupantState, 'occupant/state', depth=5000)
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    source = TiltedAccel(probe, msg_type)
    with NodeProcess(tmp_path, excitation__source='topic', input__type=input_type,
                     publish_rate_hz=50.0, input__max_future_s=2 * LEAD_S) as node:
        # Comfort runs from the node's start; rate the drive from when the input flows (a
        # discovery that takes seconds would otherwise put seconds of rest into the figures).
        # The first sample is stamped LEAD_S ahead: reset once the node's clock is past it.
        # Reset once the vertical is found too (the reset keeps it): the figures then span
        # seat motion only, not the seconds the search leaves out.
        def ready() -> bool:
            values = newest_values(diagnostics, 'seat input')
            return (int(values.get('accepted', 0)) > 100 * (LEAD_S + 1)
                    and 'gravity found' in values.get('vertical', ''))
        probe.wait_for(ready, 90,
                       'input flowing, the node past the first sample, the vertical found')
        assert probe.call(Trigger, '/occupant_node/reset', Trigger.Request()).success
        comfort.clear()
        states.clear()
        probe.wait_for(lambda: any(m.location == 'seat' and m.duration_s > 6.0 for m in comfort),
                       90, '6 s of seat comfort')
        assert node.alive(), node.output()
    last = {}
    for m in comfort:
        last[m.location] = m
    assert set(last) == {'seat', 'head', 'torso', 'seat_x', 'seat_y', 'seat_rx', 'seat_ry',
                         'seat_rz', 'seat_total'}
    # Each figure against the analogue ISO weighting (helpers.iso_weighting, written from the
    # standard) of the tones the node was sent, from rest at the start of the figure's own
    # span (stamp - duration) to its stamp, with the seat the node stepped on after the reset
    # as its states show it: at rest, then held at the first sample it took (the samples
    # queued ahead were dropped), then the tones from that sample's stamp on. Measured (both
    # input types, with 0.14-0.50 s of that hold): seat -0.50 to -0.53 %, seat_x/seat_y -0.09
    # to -0.11 %, seat_total -0.46 to -0.51 % (the node interpolates 100 Hz samples and runs
    # the weighting digitally at its substeps); the hold's end is known to one 10 ms sample.
    # Held at 1.5 %: the largest error measured with a margin of about three times it.
    moving_ns, first_ns = _first_sample_after_reset(states, source,
                                                    _stamp_ns(last['seat'])
                                                    - round(last['seat'].duration_s * 1e9))

    def analogue_a_w(message, weighting, amplitude, f_hz):
        t = np.linspace(0.0, message.duration_s, 20001)
        at_ns = _stamp_ns(message) - round(message.duration_s * 1e9) + t * 1e9
        held_ns = np.where(at_ns < first_ns, first_ns, at_ns)
        tone = (amplitude * np.sin(2 * np.pi * f_hz * (held_ns - source.t0_ns) * 1e-9)
                * (at_ns >= moving_ns))
        return float(np.sqrt(np.mean(iso.weighted(t, tone, **weighting) ** 2)))
    seat = analogue_a_w(last['seat'], iso.WK, AMPLITUDE, TONE_HZ)
    sway = math.hypot(analogue_a_w(last['seat_x'], iso.WD, SWAY, SWAY_HZ),
                      analogue_a_w(last['seat_y'], iso.WD, 0.0, SWAY_HZ))
    total = math.hypot(analogue_a_w(last['seat_total'], iso.WK, AMPLITUDE, TONE_HZ),
                       analogue_a_w(last['seat_total'], iso.WD, SWAY, SWAY_HZ))
    assert last['seat'].a_w == pytest.approx(seat, rel=0.015)
    assert math.hypot(last['seat_x'].a_w, last['seat_y'].a_w) == pytest.approx(sway, rel=0.015)
    assert last['seat_total'].a_w == pytest.approx(total, rel=0.015)   # ISO 8.2, k = 1
    assert last['head'].a_w > 0 and last['torso'].a_w > 0
    values = newest_values(diagnostics, 'seat input')
    assert int(values['late_samples']) == 0, values         # every sample came LEAD_S early
    assert 'auto (gravity found' in values['vertical'], values['vertical']
    up = Rotation.from_euler('zyx', EULER_DEG, degrees=True).as_matrix().T @ [0, 0, 1]
    tilt = float(values['vertical'].split(' deg from sensor z')[0].rsplit(' ', 1)[1])
    assert tilt == pytest.approx(math.degrees(math.acos(up[2])), abs=1.5)
