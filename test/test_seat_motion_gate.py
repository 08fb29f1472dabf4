"""SampleGate: every rejection reason, its counter, and the flood bucket."""

import math

import pytest

from seat_occupant_sim.seat_motion import Rejection, SampleGate

NOW = 1_700_000_000_000_000_000          # an epoch-like clock reading, ns
MS = 1_000_000


def gate(**limits):
    return SampleGate(**{'expected_frame_id': 'seat', **limits})


def test_a_valid_sample_is_accepted_and_remembered():
    g = gate()
    assert g.check(NOW - 5 * MS, 1.2, 'seat', NOW) is None
    assert g.last_stamp_ns == NOW - 5 * MS
    assert g.accepted == 1 and g.rejected == 0


@pytest.mark.parametrize('accel, frame, stamp, reason', [
    (math.nan, 'seat', NOW, Rejection.NON_FINITE),
    (math.inf, 'seat', NOW, Rejection.NON_FINITE),
    (-math.inf, 'seat', NOW, Rejection.NON_FINITE),
    (1e6, 'seat', NOW, Rejection.ABSURD),
    (-200.5, 'seat', NOW, Rejection.ABSURD),
    (1.0, 'base_link', NOW, Rejection.WRONG_FRAME),
    (1.0, '', NOW, Rejection.WRONG_FRAME),
    (1.0, 'seat', NOW + 600 * MS, Rejection.FUTURE),
    (1.0, 'seat', NOW - 1500 * MS, Rejection.STALE_STAMP),
    (1.0, 'seat', 0, Rejection.STALE_STAMP),
])
def test_each_impossible_sample_is_rejected_for_its_reason(accel, frame, stamp, reason):
    g = gate()
    assert g.check(stamp, accel, frame, NOW) is reason
    assert g.counts[reason.name] == 1
    assert g.rejected == 1 and g.accepted == 0
    assert g.last_stamp_ns is None              # a rejected sample leaves no trace


def test_duplicate_and_out_of_order_stamps_are_rejected():
    g = gate()
    assert g.check(NOW - 10 * MS, 1.0, 'seat', NOW) is None
    assert g.check(NOW - 10 * MS, 2.0, 'seat', NOW) is Rejection.DUPLICATE
    assert g.check(NOW - 11 * MS, 2.0, 'seat', NOW) is Rejection.OUT_OF_ORDER
    assert g.check(NOW - 9 * MS, 2.0, 'seat', NOW) is None
    assert g.counts == {**{r.name: 0 for r in Rejection}, 'DUPLICATE': 1, 'OUT_OF_ORDER': 1,
                        'ACCEPTED': 2}


def test_limits_are_parameters_and_empty_frame_accepts_any():
    g = SampleGate(max_abs_accel_m_s2=5.0, max_future_s=1.0, max_age_s=5.0)
    assert g.check(NOW + 900 * MS, 4.9, 'anything', NOW) is None
    assert g.check(NOW + 950 * MS, 5.1, 'anything', NOW) is Rejection.ABSURD
    assert g.check(NOW - 4000 * MS, 1.0, 'x', NOW + 1) is Rejection.OUT_OF_ORDER
    with pytest.raises(ValueError, match='max_rate_hz'):
        SampleGate(max_rate_hz=0.0)


def test_a_flood_is_cut_to_the_rate_limit_and_recovers():
    g = gate(max_rate_hz=1000.0, burst_s=0.01)           # bucket of 10 samples
    verdicts = [g.check(NOW + i, 0.5, 'seat', NOW) for i in range(100)]   # 100 at one instant
    assert verdicts.count(None) == 10
    assert verdicts.count(Rejection.FLOOD) == 90
    # sustained 10 kHz arrivals for 0.1 s: about the 1 kHz limit gets through
    accepted = sum(g.check(NOW + 1000 + i * 100_000, 0.5, 'seat', NOW + i * 100_000) is None
                   for i in range(1, 1001))
    assert accepted == pytest.approx(100, abs=2)
    # at a legal rate everything passes again
    start = NOW + 200 * MS
    assert all(g.check(start + i * 2 * MS, 0.5, 'seat', start + i * 2 * MS) is None
               for i in range(50))


def test_batched_delivery_within_the_burst_passes():
    g = gate(max_rate_hz=1000.0, burst_s=0.1)
    for batch in range(20):                               # 50 samples every 50 ms = 1 kHz
        now = NOW + batch * 50 * MS
        for i in range(50):
            assert g.check(now - 50 * MS + i * MS, 0.0, 'seat', now) is None


def test_garbage_does_not_consume_flood_tokens():
    g = gate(max_rate_hz=10.0, burst_s=0.1)               # a single token
    for _ in range(5):
        assert g.check(NOW, math.nan, 'seat', NOW) is Rejection.NON_FINITE
    assert g.check(NOW, 0.0, 'seat', NOW) is None


def test_unreported_counts_feed_a_throttled_warning():
    g = gate()
    g.check(NOW, math.nan, 'seat', NOW)
    g.check(NOW, math.nan, 'seat', NOW)
    g.check(NOW, 1.0, 'base', NOW)
    assert g.take_unreported() == {Rejection.NON_FINITE: 2, Rejection.WRONG_FRAME: 1}
    assert g.take_unreported() == {}
    g.check(NOW, 1e9, 'seat', NOW)
    assert g.take_unreported() == {Rejection.ABSURD: 1}
    assert g.counts['NON_FINITE'] == 2


def test_reset_forgets_the_last_stamp_after_a_clock_jump():
    g = gate()
    assert g.check(NOW, 0.0, 'seat', NOW) is None
    earlier = NOW - 3600 * 10**9
    assert g.check(earlier, 0.0, 'seat', earlier) is Rejection.OUT_OF_ORDER
    g.reset()
    assert g.check(earlier, 0.0, 'seat', earlier) is None
    assert g.counts['OUT_OF_ORDER'] == 1
