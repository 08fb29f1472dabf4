"""The occupant's predicted head and torso acceleration for a seat record, for the comfort report.

The seat record goes through the same offline driver as replay (seat_motion.simulate_samples):
the model steps on its own dt grid and answers each seat sample with the body accelerations
at the grid point nearest its stamp. So every location comes out at the seat's stamps, and
seat, head and torso are put on one uniform grid (series.to_uniform) and rated alike.
"""

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from seat_occupant_sim.comfort.series import to_uniform, UniformSeries
from seat_occupant_sim.model import BODY_NAMES, Simulator
from seat_occupant_sim.seat_motion.offline import simulate_samples

OCCUPANT_LOCATIONS = ('head', 'torso')


@dataclass(frozen=True)
class OccupantRun:
    """Seat and body accelerations (absolute, m/s²) on a uniform grid, and what happened."""

    locations: dict[str, UniformSeries]     # 'seat' first, then the bodies asked for
    problems: tuple[str, ...]


def run_occupant(chunks: Iterable[tuple[np.ndarray, np.ndarray]], params, integration,
                 bodies: Sequence[str] = OCCUPANT_LOCATIONS, fs: float | None = None,
                 backend: str = 'numba') -> OccupantRun:
    """Drive the occupant model with stamped seat acceleration chunks (t_ns, m/s²).

    ``params``/``integration`` are the model's ModelParams and IntegrationParams; ``fs`` is
    the seat's nominal rate when known (CSV), otherwise it is found from the stamps.
    """
    unknown = [name for name in bodies if name not in BODY_NAMES]
    if unknown:
        raise ValueError(f'unknown body {", ".join(unknown)}; bodies: {", ".join(BODY_NAMES)}')
    columns = [BODY_NAMES.index(name) for name in bodies]
    sim = Simulator(params, integration, backend=backend)
    sim.set_seat_frequency(None)                 # a recorded ride: the parameter heart rate
    run = simulate_samples(sim, chunks)
    stamps, seat, body = [], [], []
    for response in run:
        stamps.append(response.t_ns)
        seat.append(response.sample_acceleration)
        body.append(response.acceleration[:, columns])
    if not stamps:
        raise ValueError('no seat sample could be run through the occupant model: '
                         + '; '.join(run.problems))
    t_ns = np.concatenate(stamps)
    signals = {'seat': np.concatenate(seat)}
    signals.update(zip(bodies, np.concatenate(body).T))
    locations = {name: to_uniform(t_ns, values, fs) for name, values in signals.items()}
    notes = tuple(run.problems) + locations['seat'].notes
    return OccupantRun(locations, notes)
