"""Time-stamped samples (e.g. from an MCAP log) to the uniformly sampled series the metrics need.

The weighting filters assume a constant sample rate. A log's stamps jitter and may miss
samples, so the interval is found robustly (the median interval tells how many nominal
intervals each step spans; the total time over their count is the interval), and the samples
are interpolated linearly onto that grid unless they already sit on it, every stamp within
1 % of an interval of its grid point and none missing.
"""

from dataclasses import dataclass

import numpy as np

#: Stamps off the uniform grid by less than this fraction of an interval are used as they are.
GRID_TOLERANCE = 0.01


@dataclass(frozen=True)
class UniformSeries:
    """Samples on a uniform grid starting at ``start_ns``, with what was done to get there."""

    samples: np.ndarray
    fs: float
    start_ns: int
    notes: tuple[str, ...]


def to_uniform(stamps_ns: np.ndarray, values: np.ndarray,
               fs: float | None = None) -> UniformSeries:
    """Put stamped samples (strictly increasing stamps, ns) on a uniform grid.

    ``fs`` is the nominal rate when known (e.g. given with a CSV file); without it the rate
    is found from the stamps.
    """
    stamps_ns = np.asarray(stamps_ns, dtype=np.int64)
    values = np.asarray(values, dtype=float)
    if stamps_ns.shape != values.shape or stamps_ns.ndim != 1:
        raise ValueError('stamps and values must be 1-D arrays of one length')
    if stamps_ns.size < 2:
        raise ValueError(f'need at least 2 samples to find a sample rate, got {stamps_ns.size}')
    steps = np.diff(stamps_ns)
    if np.any(steps <= 0):
        raise ValueError('stamps must be strictly increasing')
    nominal = np.median(steps) if fs is None else 1e9 / fs
    spans = np.maximum(np.rint(steps / nominal), 1.0)
    elapsed = (stamps_ns - stamps_ns[0]).astype(float)
    step = elapsed[-1] / spans.sum() if fs is None else nominal
    grid_index = np.concatenate([[0.0], np.cumsum(spans)])
    notes = []
    gaps = spans > 1.0
    if gaps.any():
        notes.append(f'{np.count_nonzero(gaps)} gap(s) of missing samples (longest '
                     f'{steps.max() * 1e-9:.3g} s), bridged by linear interpolation')
    deviation = np.abs(elapsed - step * grid_index).max()
    if not gaps.any() and deviation <= GRID_TOLERANCE * step:
        samples = values
    else:
        samples = np.interp(step * np.arange(grid_index[-1] + 1), elapsed, values)
        if deviation > GRID_TOLERANCE * step:
            notes.append(f'stamps off a uniform {1e9 / step:.6g} Hz grid by up to '
                         f'{deviation * 1e-9:.3g} s: resampled linearly onto it')
    rate = 1e9 / step if fs is None else float(fs)
    return UniformSeries(samples, rate, int(stamps_ns[0]), tuple(notes))
