"""Axis multiplying factors and the vibration total value of ISO 2631-1:1997 (7.2, 8.2).

a_v = √(Σ k_i²·a_wi²) over the axes of one location, each a_wi weighted with the weighting
the standard names for that axis. Translational k are dimensionless; rotational ones are
in m/rad, so a rotational a_wi (rad/s²) enters as m/s².
"""

from collections.abc import Mapping
from dataclasses import dataclass
import math


@dataclass(frozen=True)
class AxisFactor:
    """Weighting and multiplying factor k the standard gives one axis of one location."""

    axis: str
    weighting: str
    k: float


AXIS_FACTORS: dict[str, tuple[AxisFactor, ...]] = {
    # 8.2.2/8.2.3 comfort, seated, seat surface (also standing, floor).
    'seat_comfort': (AxisFactor('x', 'Wd', 1.0), AxisFactor('y', 'Wd', 1.0),
                     AxisFactor('z', 'Wk', 1.0)),
    # 7.2.3 health, seat surface.
    'seat_health': (AxisFactor('x', 'Wd', 1.4), AxisFactor('y', 'Wd', 1.4),
                    AxisFactor('z', 'Wk', 1.0)),
    # 8.2.3 comfort, seat back.
    'seat_back_comfort': (AxisFactor('x', 'Wc', 0.8), AxisFactor('y', 'Wd', 0.5),
                          AxisFactor('z', 'Wd', 0.4)),
    # 8.2.3 comfort, feet of a seated person.
    'feet_comfort': (AxisFactor('x', 'Wk', 0.25), AxisFactor('y', 'Wk', 0.25),
                     AxisFactor('z', 'Wk', 0.4)),
    # 8.2.3 comfort, rotation on the seat surface (k in m/rad).
    'seat_rotation_comfort': (AxisFactor('rx', 'We', 0.63), AxisFactor('ry', 'We', 0.4),
                              AxisFactor('rz', 'We', 0.2)),
}


def vibration_total(a_w: Mapping[str, float], situation: str = 'seat_comfort') -> float:
    """Vibration total value a_v from per-axis weighted RMS values keyed by axis name.

    Axes missing from ``a_w`` count as zero; an axis the situation does not have is refused,
    so an x value cannot be paired with the factor of another axis by mistake.
    """
    try:
        factors = {f.axis: f.k for f in AXIS_FACTORS[situation]}
    except KeyError:
        raise ValueError(f'unknown situation {situation!r}; known: '
                         f'{", ".join(AXIS_FACTORS)}') from None
    unknown = set(a_w) - set(factors)
    if unknown:
        raise ValueError(f'axes {sorted(unknown)} are not part of {situation!r} '
                         f'(axes: {", ".join(factors)})')
    return math.sqrt(sum((factors[axis] * value) ** 2 for axis, value in a_w.items()))
