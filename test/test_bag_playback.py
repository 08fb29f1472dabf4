"""LogPlayback's pacing rule on an injected clock: no graph, no wall-clock windows."""

import pytest

from seat_occupant_sim.bag.playback import LogPlayback
from test_bag_fixtures import T0_NS, imu_log

LATENCY_NS = 250_000                  # imu_log logs each sample this long after its stamp


class FakeClock:
    """A monotonic clock that only moves when the player sleeps."""

    def __init__(self) -> None:
        self.now = 100.0
        self.slept: list[float] = []

    def monotonic(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.slept.append(seconds)
        self.now += seconds


def _play(path, clock: FakeClock, **options):
    player = LogPlayback(path, speed=options.pop('speed', 1.0), sleep=clock.sleep,
                         monotonic=clock.monotonic, **options)
    return player, [(kind, log_time, clock.now) for kind, _, log_time in player.events()
                    if kind != 'topic']


@pytest.mark.parametrize('speed', [1.0, 2.0, 0.5])
def test_each_message_is_due_at_its_log_time_over_speed(tmp_path, speed):
    clock = FakeClock()
    player, events = _play(imu_log(tmp_path / 'bag', count=200), clock, speed=speed)
    messages = [(log_time, now) for kind, log_time, now in events if kind == 'message']
    assert len(messages) == 200 == player.stats.published['/seat/imu']
    first_log, first_now = messages[0]
    assert first_log == T0_NS + LATENCY_NS
    for log_time, now in messages:
        assert now - first_now == pytest.approx((log_time - first_log) * 1e-9 / speed, abs=1e-9)
    assert player.stats.behind_s == 0.0


def test_clock_ticks_share_the_log_time_axis(tmp_path):
    clock = FakeClock()
    player, events = _play(imu_log(tmp_path / 'bag', count=1000), clock, clock_rate_hz=100)
    ticks = [log_time for kind, log_time, _ in events if kind == 'clock']
    assert ticks[0] == T0_NS + LATENCY_NS
    assert all(b - a == 10_000_000 for a, b in zip(ticks, ticks[1:]))
    assert len(ticks) == player.stats.clock_ticks == 100       # 0.999 s of log at 100 Hz
    order = [log_time for _, log_time, _ in events]
    assert order == sorted(order)                               # a tick never comes late


def test_as_fast_as_possible_never_sleeps(tmp_path):
    clock = FakeClock()
    player, events = _play(imu_log(tmp_path / 'bag', count=50), clock, speed=None)
    assert len(events) == 50 and clock.slept == []


def test_a_stalled_machine_is_measured_as_lateness_not_hidden(tmp_path):
    clock = FakeClock()
    stall_after = 10

    def monotonic() -> float:        # the machine stops for 0.3 s after the 10th message
        return clock.now + (0.3 if len(clock.slept) >= stall_after else 0.0)

    player = LogPlayback(imu_log(tmp_path / 'bag', count=100), sleep=clock.sleep,
                         monotonic=monotonic)
    assert sum(kind == 'message' for kind, _, _ in player.events()) == 100
    assert player.stats.behind_s == pytest.approx(0.3 - 0.001, abs=2e-3)
