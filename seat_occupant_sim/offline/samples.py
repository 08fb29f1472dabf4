"""Stamped seat samples that are no file (a test's signal, a series another tool computed) rated
by the engine's rule: through the model, comfort from its substeps (comfort.substep_comfort),
as replay does (a CSV file is read as a log: bag.csv_log)."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from seat_occupant_sim import contract
from seat_occupant_sim.comfort.metrics import ComfortFigures
from seat_occupant_sim.comfort.substep_comfort import SubstepComfort
from seat_occupant_sim.model import Simulator
from seat_occupant_sim.offline.driver import simulate_samples
from seat_occupant_sim.seat_motion import SeatFrame
from seat_occupant_sim.seat_motion.seat_position import SeatPosition


def rate_samples(chunks: Iterable[tuple[np.ndarray, np.ndarray]], params, integration,
                 weighting: str = contract.DEFAULT_WEIGHTING, frame: SeatFrame | None = None,
                 position: SeatPosition | None = None
                 ) -> tuple[dict[str, ComfortFigures], float, list[str]]:
    """(figures by location, analysis rate Hz, problems) of (t_ns, values) chunks; values
    (n,) vertical seat acceleration (m/s^2, gravity-free), (n, 3) raw readings or (n, 6)
    readings and their angular vector (moved to the seat by ``position``)."""
    sim = Simulator(params, integration)
    sim.set_seat_frequency(None)                     # a recorded ride: the parameter heart rate
    run = simulate_samples(sim, chunks, frame=frame, position=position, substeps=True,
                           motion=False)
    meters = None
    for response in run:
        rows = response.substeps.rows()
        if meters is None:   # the seat, the bodies, the floor under a seat, then the axes
            axes = rows.shape[1] - 1 - len(contract.COMFORT_BODY_NAMES) - sim.has_seat
            meters = SubstepComfort(weighting, sim.dt, horizontal=axes > 0, rotation=axes > 2,
                                    floor=sim.has_seat)
        meters.update(rows)
    if meters is None:
        raise ValueError('no seat sample could be run through the occupant model: '
                         + '; '.join(run.problems))
    return meters.figures(), meters.fs, list(run.problems)
