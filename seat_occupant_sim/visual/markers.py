"""The occupant drawn for RViz and Foxglove: one MarkerArray's content, built without ROS.

A side view in the seat frame (x forward, z up, REP 103): the seat, each body at a schematic
height above it, the joins of topology.py as lines between the bodies they join. Bodies move
with their displacement times ``scale`` (they move millimetres; the default makes that
visible) and are coloured by their running peak AR with AR_COLOURS. Both drivers share this
module: the node converts the result to visualization_msgs messages (ros/markers.py), the
offline replay encodes them straight to CDR for its MCAP (bag/marker_cdr.py).

The heights are a drawing aid, not anthropometry: the model has no geometry, only masses and
joins along one vertical axis.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from seat_occupant_sim.model.params import ModelParams
from seat_occupant_sim.model.topology import BODY_NAMES, FRICTION_BODIES, PELVIS

# visualization_msgs/Marker type constants (the message's own, repeated to stay ROS-free).
CUBE, SPHERE, CYLINDER, LINE_LIST, TEXT_VIEW_FACING = 1, 2, 3, 5, 9
MARKER_TYPE = 'visualization_msgs/msg/MarkerArray'
MOTIONS = ('relative', 'absolute')
DEFAULT_RATE_HZ = 30.0                # the node's markers.rate_hz and replay's, by default
DEFAULT_SCALE = 20.0                  # displacements of millimetres drawn as centimetres

# Body -> (x, z) of its centre at equilibrium in the seat frame, m; shape and size (m).
NOMINAL_XZ = {'head': (0.00, 0.78), 'back': (-0.10, 0.45), 'torso': (0.02, 0.50),
              'thorax': (0.10, 0.46), 'diaphragm': (0.10, 0.32), 'abdomen': (0.10, 0.18)}
SHAPES = {'head': (SPHERE, (0.18, 0.18, 0.22)), 'back': (CYLINDER, (0.06, 0.06, 0.40)),
          'torso': (CUBE, (0.10, 0.26, 0.22)), 'thorax': (SPHERE, (0.10, 0.10, 0.10)),
          'diaphragm': (SPHERE, (0.10, 0.10, 0.05)), 'abdomen': (SPHERE, (0.12, 0.12, 0.12))}
SEAT_SIZE = (0.45, 0.45, 0.05)        # cushion; its top is z = 0, the pelvis sits on it
PELVIS_Z = 0.0
LABEL_DX = 0.25                       # labels stand beside the column, in front of it
LINE_WIDTH = 0.012
JOIN_RGBA = (0.75, 0.75, 0.75, 1.0)   # spring + dashpot of each element (in parallel)
FRICTION_RGBA = (1.0, 0.55, 0.0, 1.0)  # the Coulomb contact between back and torso
SEAT_RGBA = (0.35, 0.35, 0.40, 1.0)
UNDEFINED_RGBA = (0.5, 0.5, 0.5, 1.0)  # AR undefined: the seat has not moved yet

AR_COLOURS = ((0.0, (0.0, 0.2, 1.0)), (1.0, (0.0, 0.8, 0.2)), (2.0, (1.0, 0.85, 0.0)),
              (3.0, (1.0, 0.0, 0.0)))
"""Peak AR -> RGB, linear between the stops: blue (AR 0, isolated), green (1, moves with the
seat), yellow (2), red (3 and above, strongly amplified); grey while undefined."""


def ar_colour(ratio: float) -> tuple[float, float, float, float]:
    """RGBA of a peak acceleration ratio on the AR_COLOURS map."""
    if not math.isfinite(ratio):
        return UNDEFINED_RGBA
    for (a, rgb_a), (b, rgb_b) in zip(AR_COLOURS, AR_COLOURS[1:]):
        if ratio < b:
            w = max(0.0, (ratio - a) / (b - a))
            return (*(ca + w * (cb - ca) for ca, cb in zip(rgb_a, rgb_b)), 1.0)
    return (*AR_COLOURS[-1][1], 1.0)


class MarkerSpec(NamedTuple):
    """One marker: what the message needs beyond header, action and lifetime (a tuple: a
    replay builds one array per marker period, and a frozen dataclass cost 5x to create)."""

    ns: str
    id: int
    type: int
    position: tuple[float, float, float]
    scale: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    points: tuple[tuple[float, float, float], ...] = ()
    text: str = ''


class OccupantMarkers:
    """The marker set of one model: the joins follow its elements (and thorax anchor)."""

    def __init__(self, params: ModelParams, scale: float = DEFAULT_SCALE,
                 motion: str = MOTIONS[0]) -> None:
        if motion not in MOTIONS:
            raise ValueError(f'motion must be one of {MOTIONS}, got {motion!r}')
        self.scale = float(scale)
        self.motion = motion
        self.joins = tuple(sorted({(e.a, e.b) for e in params.elements}))
        self.friction = params.friction.force > 0.0

    def build(self, relative_displacement: Sequence[float], seat_displacement: float,
              peak_ratio: Sequence[float]) -> list[MarkerSpec]:
        """Markers for one state: body displacements relative to the seat (m), the seat's own
        (m, used when motion is 'absolute') and the running peak AR of each body."""
        seat_z = self.scale * float(seat_displacement) if self.motion == 'absolute' else 0.0
        z = {name: NOMINAL_XZ[name][1] + seat_z + self.scale * d
             for name, d in zip(BODY_NAMES, np.asarray(relative_displacement, float).tolist())}
        peak_ratio = np.asarray(peak_ratio, float).tolist()
        specs = [MarkerSpec('seat', 0, CUBE, (0.0, 0.0, seat_z - SEAT_SIZE[2] / 2), SEAT_SIZE,
                            SEAT_RGBA)]
        for i, (name, ratio) in enumerate(zip(BODY_NAMES, peak_ratio)):
            shape, size = SHAPES[name]
            x = NOMINAL_XZ[name][0]
            specs.append(MarkerSpec('bodies', i, shape, (x, 0.0, z[name]), size,
                                    ar_colour(float(ratio))))
            label = f'{name} {ratio:.2f}' if math.isfinite(ratio) else f'{name} -'
            specs.append(MarkerSpec('labels', i, TEXT_VIEW_FACING, (LABEL_DX, 0.0, z[name]),
                                    (0.0, 0.0, 0.05), (1.0, 1.0, 1.0, 1.0), text=label))

        def point(index: int) -> tuple[float, float, float]:
            if index == PELVIS:
                return (0.0, 0.0, seat_z + PELVIS_Z)
            name = BODY_NAMES[index]
            return (NOMINAL_XZ[name][0], 0.0, z[name])

        joins = tuple(p for a, b in self.joins for p in (point(a), point(b)))
        specs.append(MarkerSpec('joins', 0, LINE_LIST, (0.0, 0.0, 0.0),
                                (LINE_WIDTH, 0.0, 0.0), JOIN_RGBA, joins))
        if self.friction:
            a, b = FRICTION_BODIES
            specs.append(MarkerSpec('friction', 0, LINE_LIST, (0.0, 0.0, 0.0),
                                    (2 * LINE_WIDTH, 0.0, 0.0), FRICTION_RGBA,
                                    (point(a), point(b))))
        return specs


def lifetime_s(rate_hz: float) -> float:
    """How long a marker stays without a refresh: a few periods, so a stopped publisher's
    picture vanishes instead of freezing."""
    return max(0.2, 3.0 / rate_hz)
