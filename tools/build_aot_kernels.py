"""Build the ahead-of-time kernels (seat_occupant_sim/model/aot.py) if stale."""

import sys
import warnings

from seat_occupant_sim.model import aot

if __name__ == '__main__':
    if not aot.is_current():
        warnings.simplefilter('ignore')  # pycc's pending-deprecation notice
        path = aot.build()
        print(f'built {path.name} ({", ".join(aot.EXPORTS)}) from '
              f'{", ".join(p.name for p in aot.sources())}', file=sys.stderr)
