"""The SEAT value of a seat (ISO 10326-1): how much of the floor's vibration reaches the seat
surface, a_w(seat surface) / a_w(floor) x 100 %, both through the same vertical weighting.

Only where both are rated: with a seat under the pelvis (input.mounting floor) the comfort
locations hold the seat surface as 'seat' and the input as 'floor'; with input.mounting seat
there is no floor, and no SEAT value (the code gives None, never a made-up 100 %).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from seat_occupant_sim import contract


def seat_value_percent(figures: Mapping) -> float | None:
    """SEAT (%) of figures by location (ComfortFigures, same weighting at 'seat' and
    'floor'); None without a floor location, NaN while the floor has not moved (a_w 0)."""
    floor = figures.get(contract.FLOOR_LOCATION)
    if floor is None:
        return None
    seat = figures[contract.VERTICAL_LOCATIONS[0]]
    if seat.weighting != floor.weighting:
        raise ValueError(f'SEAT needs one weighting at seat and floor, got {seat.weighting} '
                         f'and {floor.weighting}')
    if not floor.a_w > 0.0:
        return math.nan
    return 100.0 * seat.a_w / floor.a_w


def published_seat_values(figures: Mapping) -> dict[str, float]:
    """RideComfort's seat_percent of each location of ``figures``, as both drivers publish
    it: the SEAT value on 'seat' with a floor location, 0 (undefined) everywhere else."""
    value = seat_value_percent(figures)
    seat = contract.VERTICAL_LOCATIONS[0]
    return {location: contract.published(value) if location == seat and value is not None
            else contract.UNDEFINED_OUT for location in figures}
