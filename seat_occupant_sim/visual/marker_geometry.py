"""The occupant drawn for RViz and Foxglove: one MarkerArray's content, built without ROS.

A side view in the seat frame (x forward, z up, REP 103): the seat, each body at a schematic
height above it, the joins of topology.py as lines between the bodies they join; with a seat
under the pelvis (input.mounting floor) the floor below it, the cushion between them as
springs and a suspension seat's frame and scissor linkage, moving by the seat's travel. Bodies move
with their displacement times ``scale`` (they move millimetres; the default makes that
visible) and are coloured by their running peak AR with AR_COLOURS. Both drivers share this
module: the node converts the result to visualization_msgs messages
(ros/marker_publisher.py), the offline replay (offline/replay_markers.py) encodes them straight
to CDR for its MCAP (bag/marker_cdr.py).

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
# A seat under the pelvis, drawn below the seat surface (z = 0) at equilibrium: the cushion's
# springs down to the frame (a suspension seat) or the floor, the linkage to the floor.
CUSHION_H = 0.10
FRAME_SIZE = (0.45, 0.45, 0.03)
SUSPENSION_H = 0.15
FLOOR_SIZE = (0.60, 0.60, 0.02)
SPRING_X = (-0.15, 0.15)              # the cushion's two springs, fore and aft
CUSHION_RGBA = (0.55, 0.45, 0.35, 1.0)
FRAME_RGBA = (0.25, 0.25, 0.30, 1.0)

AR_COLOURS = ((0.0, (0.0, 0.2, 1.0)), (1.0, (0.0, 0.8, 0.2)), (2.0, (1.0, 0.85, 0.0)),
              (3.0, (1.0, 0.0, 0.0)))
"""Peak AR -> RGB, linear between the stops: blue (AR 0, isolated), green (1, moves with the
seat), yellow (2), red (3 and above, strongly amplified); grey while undefined."""


def ar_colours(ratios: np.ndarray) -> np.ndarray:
    """RGBA (..., 4) of peak acceleration ratios (...) on the AR_COLOURS map."""
    ratios = np.asarray(ratios, dtype=float)
    stops = np.array([a for a, _ in AR_COLOURS])
    rgb = np.array([c for _, c in AR_COLOURS])
    clipped = np.clip(np.where(np.isfinite(ratios), ratios, 0.0), stops[0], stops[-1])
    out = np.ones(ratios.shape + (4,))
    for channel in range(3):
        out[..., channel] = np.interp(clipped, stops, rgb[:, channel])
    out[~np.isfinite(ratios)] = UNDEFINED_RGBA
    return out


def ar_colour(ratio: float) -> tuple[float, float, float, float]:
    """RGBA of one peak acceleration ratio on the AR_COLOURS map."""
    return tuple(ar_colours(np.array([ratio]))[0].tolist())


class MarkerSpec(NamedTuple):
    """One marker: what the message needs beyond header, action and lifetime."""

    ns: str
    id: int
    type: int
    position: tuple[float, float, float]
    scale: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    points: tuple[tuple[float, float, float], ...] = ()
    text: str = ''


class MarkerFrames(NamedTuple):
    """The markers of k states at once: ``layout`` (the specs of the first state: names,
    types, scales, point counts) and what moves, per state: positions (k, M, 3), colours
    (k, M, 4), the points of all markers in order (k, P, 3) and the texts (k lists of M)."""

    layout: list[MarkerSpec]
    positions: np.ndarray
    rgba: np.ndarray
    points: np.ndarray
    texts: list[list[str]]

    def specs(self, row: int) -> list[MarkerSpec]:
        """The markers of state ``row``."""
        out, first = [], 0
        for m, spec in enumerate(self.layout):
            count = len(spec.points)
            out.append(spec._replace(
                position=tuple(self.positions[row, m].tolist()),
                rgba=tuple(self.rgba[row, m].tolist()),
                points=tuple(map(tuple, self.points[row, first:first + count].tolist())),
                text=self.texts[row][m]))
            first += count
        return out


class OccupantMarkers:
    """The marker set of one model: the joins follow its elements (and thorax anchor).

    Markers in order: the seat, each body and its label, the joins, the friction contact.
    """

    def __init__(self, params: ModelParams, scale: float = DEFAULT_SCALE,
                 motion: str = MOTIONS[0]) -> None:
        if motion not in MOTIONS:
            raise ValueError(f'motion must be one of {MOTIONS}, got {motion!r}')
        self.scale = float(scale)
        self.motion = motion
        self.joins = tuple(sorted({(e.a, e.b) for e in params.elements}))
        self.friction = params.friction.force > 0.0
        lines = [('joins', LINE_WIDTH, JOIN_RGBA, [i for join in self.joins for i in join])]
        if self.friction:
            lines.append(('friction', 2 * LINE_WIDTH, FRICTION_RGBA, list(FRICTION_BODIES)))
        self._lines = lines
        ends = [i for *_, line in lines for i in line]
        self._end_x = np.array([0.0 if i == PELVIS else NOMINAL_XZ[BODY_NAMES[i]][0]
                                for i in ends])
        self._end_body = np.array(ends)                       # PELVIS (-1): the seat
        layout = [MarkerSpec('seat', 0, CUBE, (0.0, 0.0, 0.0), SEAT_SIZE, SEAT_RGBA)]
        for i, name in enumerate(BODY_NAMES):
            shape, size = SHAPES[name]
            layout.append(MarkerSpec('bodies', i, shape, (0.0, 0.0, 0.0), size, SEAT_RGBA))
            layout.append(MarkerSpec('labels', i, TEXT_VIEW_FACING, (0.0, 0.0, 0.0),
                                     (0.0, 0.0, 0.05), SEAT_RGBA))
        for ns, width, colour, line in lines:
            layout.append(MarkerSpec(ns, 0, LINE_LIST, (0.0, 0.0, 0.0), (width, 0.0, 0.0),
                                     colour, ((0.0, 0.0, 0.0),) * len(line)))
        self.seat = params.seat
        if self.seat is not None:
            if self.seat.suspended:
                layout.append(MarkerSpec('seat_frame', 0, CUBE, (0.0, 0.0, 0.0), FRAME_SIZE,
                                         FRAME_RGBA))
            layout.append(MarkerSpec('floor', 0, CUBE, (0.0, 0.0, 0.0), FLOOR_SIZE, SEAT_RGBA))
            layout.append(MarkerSpec('cushion', 0, LINE_LIST, (0.0, 0.0, 0.0),
                                     (2 * LINE_WIDTH, 0.0, 0.0), CUSHION_RGBA,
                                     ((0.0, 0.0, 0.0),) * 4))
            if self.seat.suspended:
                layout.append(MarkerSpec('suspension', 0, LINE_LIST, (0.0, 0.0, 0.0),
                                         (2 * LINE_WIDTH, 0.0, 0.0), FRAME_RGBA,
                                         ((0.0, 0.0, 0.0),) * 4))
        self._layout = layout            # what frames() fills in, the same for every state

    def build(self, relative_displacement: Sequence[float], seat_displacement: float,
              peak_ratio: Sequence[float], seat_travel: Sequence[float] = (0.0, 0.0)
              ) -> list[MarkerSpec]:
        """Markers for one state: body displacements relative to the seat (m), the seat's own
        (m, used when motion is 'absolute'), the running peak AR of each body and, with a
        seat under the pelvis, the pelvis's and the suspended frame's travel over the floor
        (m; Simulator.seat_travel)."""
        return self.frames(np.asarray(relative_displacement, float)[None],
                           np.array([float(seat_displacement)]),
                           np.asarray(peak_ratio, float)[None],
                           np.asarray(seat_travel, float)[None]).specs(0)

    def frames(self, relative_displacement: np.ndarray, seat_displacement: np.ndarray,
               peak_ratio: np.ndarray, seat_travel: np.ndarray | None = None) -> MarkerFrames:
        """The markers of k states: (k, 6), (k,), (k, 6) and (k, 2) as in build()."""
        k = relative_displacement.shape[0]
        seat_z = (self.scale * seat_displacement if self.motion == 'absolute'
                  else np.zeros(k))
        nominal = np.array([NOMINAL_XZ[name] for name in BODY_NAMES])    # (6, 2): x, z
        z = nominal[:, 1] + seat_z[:, None] + self.scale * relative_displacement
        count = 1 + 2 * len(BODY_NAMES) + len(self._lines)
        positions = np.zeros((k, count, 3))
        rgba = np.empty((k, count, 4))
        positions[:, 0, 2] = seat_z - SEAT_SIZE[2] / 2
        rgba[:, 0] = SEAT_RGBA
        positions[:, 1:13:2, 0] = nominal[:, 0]
        positions[:, 1:13:2, 2] = z
        rgba[:, 1:13:2] = ar_colours(peak_ratio)
        positions[:, 2:13:2, 0] = LABEL_DX
        positions[:, 2:13:2, 2] = z
        rgba[:, 2:13:2] = (1.0, 1.0, 1.0, 1.0)
        for m, (_, _, colour, _) in enumerate(self._lines, 13):
            rgba[:, m] = colour
        points = np.zeros((k, self._end_body.size, 3))
        points[:, :, 0] = self._end_x
        body = self._end_body >= 0
        points[:, body, 2] = z[:, self._end_body[body]]
        points[:, ~body, 2] = (seat_z + PELVIS_Z)[:, None]
        if self.seat is not None:
            positions, rgba, points = self._seat_frames(
                positions, rgba, points, seat_z, np.zeros((k, 2)) if seat_travel is None
                else np.asarray(seat_travel, float))
        texts = [[''] + [t for name, ratio in zip(BODY_NAMES, row)
                         for t in ('', f'{name} {ratio:.2f}' if math.isfinite(ratio)
                                   else f'{name} -')] + [''] * (len(self._layout) - 13)
                 for row in np.asarray(peak_ratio, float).tolist()]
        return MarkerFrames(self._layout, positions, rgba, points, texts)

    def _seat_frames(self, positions, rgba, points, seat_z, travel):
        """The seat's markers appended. At equilibrium the cushion's springs hang CUSHION_H
        below the seat surface's plate down to the frame (a suspension seat, its linkage
        SUSPENSION_H tall below it) or the floor; the floor moves against the seat surface by
        the pelvis's travel over it, the frame by its own less the pelvis's (scaled as the
        bodies are)."""
        underside = seat_z - SEAT_SIZE[2]
        floor = underside - CUSHION_H - self.scale * travel[:, 0]
        cushion_end, markers = floor, []                     # the springs' lower end
        if self.seat.suspended:
            cushion_end = underside - CUSHION_H + self.scale * (travel[:, 1] - travel[:, 0])
            floor = floor - FRAME_SIZE[2] - SUSPENSION_H
            markers.append((cushion_end - FRAME_SIZE[2] / 2, FRAME_RGBA))
        markers.append((floor - FLOOR_SIZE[2] / 2, SEAT_RGBA))
        ends = [(x, z) for x in SPRING_X for z in (underside, cushion_end)]
        colours = [CUSHION_RGBA]
        if self.seat.suspended:                             # a scissor: two crossed bars
            bottom = cushion_end - FRAME_SIZE[2]
            ends += [(SPRING_X[0], bottom), (SPRING_X[1], floor),
                     (SPRING_X[1], bottom), (SPRING_X[0], floor)]
            colours.append(FRAME_RGBA)
        k = seat_z.size
        more = np.zeros((k, len(markers) + len(colours), 3))
        more_rgba = np.empty(more.shape[:2] + (4,))
        for m, (z, colour) in enumerate(markers):
            more[:, m, 2] = z
            more_rgba[:, m] = colour
        more_rgba[:, len(markers):] = colours
        more_points = np.zeros((k, len(ends), 3))
        for q, (x, z) in enumerate(ends):
            more_points[:, q, 0] = x
            more_points[:, q, 2] = z
        return (np.concatenate((positions, more), axis=1),
                np.concatenate((rgba, more_rgba), axis=1),
                np.concatenate((points, more_points), axis=1))


def lifetime_s(rate_hz: float) -> float:
    """How long a marker stays without a refresh: a few periods, so a stopped publisher's
    picture vanishes instead of freezing."""
    return max(0.2, 3.0 / rate_hz)
