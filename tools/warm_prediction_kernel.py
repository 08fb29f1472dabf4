"""Compile the comfort prediction's JIT kernels into numba's on-disk cache (make setup).

The prediction kernel is parallel (prange), which numba's ahead-of-time compiler does not
build, so it stays a cached JIT kernel; compiling it takes about a minute on a loaded
machine, which the first ~/predict_comfort request of a fresh checkout would otherwise pay.
With the cache current this only loads it (a few seconds).
"""

import numpy as np

from seat_occupant_sim.model import model_from_options
from seat_occupant_sim.prediction import predict_comfort

if __name__ == '__main__':
    predict_comfort(np.zeros((2, 11)), 100.0, *model_from_options({}))
