"""TickFeed: ticks gathered and filtered in blocks give the figures of one whole-signal pass."""

import numpy as np
import pytest

from seat_occupant_sim.comfort import ComfortMeterBank, TickFeed

FS = 2000.0


def signals(seconds: float = 3.0) -> np.ndarray:
    t = np.arange(round(seconds * FS)) / FS
    return np.column_stack([np.sin(2 * np.pi * 4 * t), 1.3 * np.sin(2 * np.pi * 6 * t + 1),
                            0.5 * np.sin(2 * np.pi * 9 * t) ** 3])


@pytest.mark.parametrize('capacity', [1, 64, 5000])
def test_ticks_through_the_feed_equal_one_batch(capacity):
    x = signals()
    batch = ComfortMeterBank('Wk', FS, 3)
    batch.update(x)
    feed = TickFeed(ComfortMeterBank('Wk', FS, 3), capacity=capacity)
    rng = np.random.default_rng(1)
    start = 0
    while start < len(x):
        n = int(rng.integers(1, 40))
        block = x[start:start + n]
        feed.add(block[:, 0], block[:, 1:])
        start += n
        if rng.random() < 0.05:
            feed.flush()
    for fed, whole in zip(feed.figures(), batch.figures()):
        for name in ('a_w', 'running_rms', 'mtvv', 'vdv', 'duration_s'):
            assert getattr(fed, name) == pytest.approx(getattr(whole, name), rel=1e-12)


def test_reset_drops_what_is_buffered():
    feed = TickFeed(ComfortMeterBank('Wk', FS, 3))
    x = signals(1.0)
    feed.add(x[:, 0], x[:, 1:])
    feed.reset()
    assert all(f.duration_s == 0.0 for f in feed.figures())
