"""Gaps in the stamps, one rule for a log and a live topic: samples that never came are
counted where DDS says nothing (the node's input queue overflowing while it is held up)."""

import numpy as np
import pytest

from seat_occupant_sim.bag import read_seat_motion
from seat_occupant_sim.seat_motion import SeatFrame, TopicInput
from seat_occupant_sim.stamp_gaps import StampGaps
from test_bag_fixtures import GRAVITY, imu, T0_NS, write_foreign

MS = 1_000_000
# 200 Hz for 4 s, the 28 samples from 2.000 to 2.135 s missing (what the live parity test's
# node once lost in its own queue while a loaded machine held its executor up)
RATE_STAMPS = T0_NS + 5 * MS * np.delete(np.arange(800), np.arange(400, 428))


def test_a_hole_is_one_gap_spanning_the_missing_samples_in_any_blocks():
    for blocks in ([RATE_STAMPS], np.array_split(RATE_STAMPS, 37), np.split(RATE_STAMPS, [400])):
        gaps = StampGaps()
        for block in blocks:
            gaps.update(block)
        assert (gaps.count, gaps.missing) == (1, 28)
        assert gaps.largest_s == pytest.approx(0.145)
        assert gaps.nominal_period_s == pytest.approx(0.005)
        assert gaps.last_gap_ns == int(RATE_STAMPS[400]) and gaps.recent()
    assert '1 gap(s) in the stamps longer than 3 sample periods, 28 sample(s) missing, ' \
           'the largest 0.145 s' == gaps.describe()


def test_jitter_repeats_and_restarts_are_no_gaps():
    rng = np.random.default_rng(3)
    jittered = T0_NS + np.cumsum(rng.integers(4 * MS, 6 * MS, 500))
    gaps = StampGaps()
    gaps.update(jittered)
    gaps.update(jittered[-3:])                       # repeated and backwards stamps
    gaps.restart()                                   # the input started over ...
    gaps.update(jittered[-1] + 5 * 10**9 + np.arange(20) * 5 * MS)   # ... 5 s later
    assert gaps.count == 0 and gaps.missing == 0 and not gaps.recent()
    gaps.update(jittered[-1] + 5 * 10**9 + (20 + np.arange(3)) * 5 * MS + 60 * MS)
    # 65 ms after the sample before: the periods it spans by the stream's own period (the
    # median of its first 16 jittered intervals), less the one that came
    assert gaps.count == 1 and gaps.missing == round(0.065 / gaps.nominal_period_s) - 1


def test_an_old_gap_stops_the_warning_but_stays_counted():
    gaps = StampGaps()
    gaps.update(RATE_STAMPS)
    gaps.update(RATE_STAMPS[-1] + 5 * MS * np.arange(1, 2100))       # 10.5 s of samples more
    assert gaps.count == 1 and not gaps.recent()


def test_the_log_reader_and_the_live_input_count_the_same_gaps(tmp_path):
    """The same stamps written by rosbags and read as a log, and offered one by one to the
    node's TopicInput tick by tick (its injected clock): the same gaps and missing samples."""
    log = write_foreign(tmp_path / 'bag', {'/seat/imu': [
        (int(t), imu(int(t), GRAVITY)) for t in RATE_STAMPS]})
    read = read_seat_motion(log)
    list(read.blocks())
    assert read.stats.gaps == 1 and read.stats.largest_gap_s == pytest.approx(0.145)
    live = TopicInput(T0_NS, frame=SeatFrame('z', remove_gravity=False))
    arrived = 0
    for now in range(int(T0_NS), int(RATE_STAMPS[-1]) + 10 * MS, 5 * MS):
        while arrived < RATE_STAMPS.size and RATE_STAMPS[arrived] <= now:
            assert live.offer(int(RATE_STAMPS[arrived]), (0.0, 0.0, GRAVITY), '', now) is None
            arrived += 1
        live.seat_acceleration(np.array([(now - T0_NS) * 1e-9]))
    values = live.diagnostics(now)
    assert (values['gaps'], values['missing_samples'], values['largest_gap_s']) == (
        '1', '28', '0.1450')
    assert live.gaps.largest_s == read.stats.largest_gap_s
