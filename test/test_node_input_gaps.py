"""Samples that never come are said: a hole in the input's stamps is counted on /diagnostics
(gaps, missing samples, the largest), WARN with the cause while it is recent, a log line, and
OK again once GAP_WARN_S of samples followed, the counts kept. Over real DDS."""

from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Imu

from helpers.graph import diagnostic_values
from helpers.node_process import NodeProcess
from seat_occupant_sim import contract
from seat_occupant_sim.ros import diagnostics as diag

G = 9.80665
PERIOD_NS = 5_000_000              # 200 Hz
SKIPPED = 30                       # samples left out once


class UniformStamps:
    """Imu at rest on gravity, stamped t0 + k * PERIOD_NS: each timer call sends every stamp
    the clock has passed (a timer late on a loaded machine makes no gap); ``skip()`` leaves
    SKIPPED stamps out once."""

    def __init__(self, probe) -> None:
        self.probe = probe
        self.publisher = probe.node.create_publisher(Imu, 'seat/imu', 100)
        self.t0_ns = None
        self.k = 0
        self.sent = 0
        self.skip_at = None
        probe.node.create_timer(PERIOD_NS * 1e-9, self.publish_due)

    def skip(self) -> None:
        self.skip_at = self.k

    def publish_due(self) -> None:
        now_ns = self.probe.node.get_clock().now().nanoseconds
        self.t0_ns = self.t0_ns or now_ns
        while self.t0_ns + self.k * PERIOD_NS <= now_ns:
            if self.k == self.skip_at:
                self.k += SKIPPED
                self.skip_at = None
                continue
            msg = Imu()
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(
                self.t0_ns + self.k * PERIOD_NS, 1_000_000_000)
            msg.header.frame_id = 'seat'
            msg.linear_acceleration.z = G
            self.publisher.publish(msg)
            self.k += 1
            self.sent += 1


def test_a_hole_in_the_stamps_is_counted_warned_and_cleared(tmp_path, probe):
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    sender = UniformStamps(probe)

    def seat_input():
        for array in reversed(diagnostics):
            for status in array.status:
                if status.name.endswith('seat input'):
                    return status, diagnostic_values(array, 'seat input')
        return None, {}

    with NodeProcess(tmp_path, excitation__source='topic', input__frame_id='seat',
                     input__axis='z', input__delay_s=0.2) as node:
        probe.wait_for(lambda: int(seat_input()[1].get('accepted', 0)) > 400, 90,
                       'two seconds of samples accepted')
        assert seat_input()[1]['gaps'] == '0'
        sender.skip()
        probe.wait_for(lambda: seat_input()[1].get('gaps') == '1', 60, 'the gap counted')
        status, values = seat_input()
        assert status.level == diag.WARN and 'sample(s) missing' in status.message
        assert 'input.qos_depth 100' in status.message
        assert values['missing_samples'] == str(SKIPPED)
        assert float(values['largest_gap_s']) == (SKIPPED + 1) * PERIOD_NS * 1e-9
        gap_at = sender.sent
        # recovers by itself: GAP_WARN_S of samples after the gap, OK with the counts kept
        probe.wait_for(lambda: sender.sent > gap_at + (contract.GAP_WARN_S + 1) * 200
                       and seat_input()[0].level == diag.OK, 120, 'OK again after the gap')
        assert seat_input()[1]['gaps'] == '1'
        assert node.stop() == 0, node.output()
    assert node.log_path.read_text().count('seat input: 1 gap(s) in the stamps') == 1
