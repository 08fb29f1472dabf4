"""Likely comfort reactions to a vibration total value, ISO 2631-1:1997 Annex C (C.2.3).

The standard's bands overlap on purpose (reactions vary between people), so a value can
fall in two of them and then both are reported. Bands are read as half-open [low, high):
0.315 m/s² is "a little uncomfortable", not "not uncomfortable".
"""

from dataclasses import dataclass
import math


@dataclass(frozen=True)
class ComfortBand:
    """One reaction and the weighted acceleration range (m/s², [low, high)) it covers."""

    reaction: str
    low: float
    high: float


COMFORT_BANDS: tuple[ComfortBand, ...] = (
    ComfortBand('not uncomfortable', 0.0, 0.315),
    ComfortBand('a little uncomfortable', 0.315, 0.63),
    ComfortBand('fairly uncomfortable', 0.5, 1.0),
    ComfortBand('uncomfortable', 0.8, 1.6),
    ComfortBand('very uncomfortable', 1.25, 2.5),
    ComfortBand('extremely uncomfortable', 2.0, math.inf),
)


def comfort_reactions(a_w: float) -> tuple[str, ...]:
    """The Annex C reaction(s) whose band holds a_w (m/s²); () for NaN or negative input."""
    return tuple(band.reaction for band in COMFORT_BANDS if band.low <= a_w < band.high)
