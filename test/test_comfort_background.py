"""BackgroundComfort: the meters on a thread of their own give what they give in line."""

import dataclasses
import threading

import numpy as np
import pytest

from seat_occupant_sim.comfort.background_comfort import BackgroundComfort
from seat_occupant_sim.comfort.substep_comfort import SubstepComfort

DT = 1e-4


def substep_rows(seconds: float = 6.0) -> np.ndarray:
    """Seat, head and torso at the substep rate: a ride of a few tones and noise."""
    t = np.arange(round(seconds / DT)) * DT
    noise = np.random.default_rng(2).standard_normal((t.size, 3))
    return np.column_stack([np.sin(2 * np.pi * 4 * t), 1.3 * np.sin(2 * np.pi * 6 * t + 1),
                            0.5 * np.sin(2 * np.pi * 11 * t) ** 3]) + 0.2 * noise


def blocks(rows: np.ndarray, seed: int = 1):
    rng = np.random.default_rng(seed)
    start = 0
    while start < len(rows):
        n = int(rng.integers(1, 5000))
        yield rows[start:start + n]
        start += n


def test_figures_equal_the_meters_in_line_whatever_is_read_between():
    """The rows are made on the meters' thread (the caller hands over what makes them), in
    the order handed over, and give the figures in line."""
    rows = substep_rows()
    in_line = SubstepComfort('Wk', DT, horizontal=False)
    background = BackgroundComfort(SubstepComfort('Wk', DT, horizontal=False))
    made_on = set()

    def maker(block):
        def make():
            made_on.add(threading.current_thread().name)
            return block
        return make
    try:
        for k, block in enumerate(blocks(rows)):
            in_line.update(block)
            background.update(maker(block))
            if k % 7 == 0:              # read midway, as the replay's 1 Hz messages do
                assert background.wait().figures() == in_line.figures()
        assert background.wait().figures() == in_line.figures()
    finally:
        background.close()
    assert made_on == {'comfort'}
    figures = in_line.figures()
    assert figures['seat'].duration_s == pytest.approx(6.0, abs=0.01)
    assert all(np.isfinite(dataclasses.astuple(f)[1:5]).all() for f in figures.values())


def test_an_error_on_the_thread_reaches_the_caller_and_stops_the_metering():
    background = BackgroundComfort(SubstepComfort('Wk', DT, horizontal=False))
    try:
        background.update(lambda: np.zeros((100, 3)))
        background.update(lambda: np.full((100, 3), 'x'))     # no number: the meters refuse it
        with pytest.raises(ValueError):
            background.wait()
        with pytest.raises(ValueError):
            background.update(lambda: np.zeros((100, 3)))
    finally:
        background.close()


def test_figures_at_cuts_equal_the_meters_in_line_read_there():
    """figures_at gives, for each cut inside a block, what the meters in line give read at
    that row; the caller queues every block before it asks for the first figures."""
    rows = substep_rows()
    rng = np.random.default_rng(3)
    in_line = SubstepComfort('Wk', DT, horizontal=False)
    background = BackgroundComfort(SubstepComfort('Wk', DT, horizontal=False))
    try:
        later, expected = [], []
        for block in blocks(rows):
            cuts = sorted(set(rng.integers(0, len(block) + 1, size=3).tolist()))
            done, seen = 0, []
            for cut in cuts:
                in_line.update(block[done:cut])
                seen.append(in_line.figures())
                done = cut
            in_line.update(block[done:])
            later.append(background.figures_at(lambda block=block: block, cuts))
            expected.append(seen)
        assert [future.result(timeout=60) for future in later] == expected
        assert background.wait().figures() == in_line.figures()
    finally:
        background.close()


def test_a_failure_on_the_thread_reaches_the_figures_waited_for():
    background = BackgroundComfort(SubstepComfort('Wk', DT, horizontal=False))
    try:
        failing = background.figures_at(lambda: np.full((100, 3), np.nan), [100])  # NaN: refused
        with pytest.raises(ValueError, match='NaN'):
            failing.result(timeout=60)
    finally:
        background.close()
