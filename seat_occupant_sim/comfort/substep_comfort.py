"""Ride comfort from the model's own substeps, whatever the input rate: one rule, live and offline.

The ISO weightings need a sample rate of their own (>= 2.5 f2, 250 Hz for Wk), not the
input's or the publish rate's. The model steps at 1/dt (10 kHz) whatever the input rate,
so every location is rated from the substeps: the seat as the model sees it (the
interpolated input), head and torso as the model computes them. The substep rows are
decimated to the analysis rate (contract.COMFORT_ANALYSIS_RATE_HZ, 1 kHz: the digital Wk is
within 0.35 % of the analogue definition over 0.5-40 Hz, 1.4 % to 80 Hz; docs/comfort.md)
through an anti-alias low pass (scipy's decimate filter: order-8 Chebyshev I, 0.05 dB
ripple, corner 0.8 x the new Nyquist, designed in closed form by comfort.chebyshev, its gain
set to 1 at DC, and run by the compiled sosfilt, so the node never imports scipy.signal)
that keeps its state between blocks, so blocks of any size give the same figures. What the input cannot show (above half
its rate) the interpolated seat does not hold either: the caller reports that bandwidth.

Locations: seat, head, torso (vertical weighting), with a seat under the pelvis
(input.mounting floor) also floor (the input; seat is then the seat surface), and with
horizontal input seat_x,
seat_y (Wd) and seat_total, the point vibration total value of ISO 2631-1 8.2 (k of
contract.COMFORT_SITUATION); with angular input also the seat's roll, pitch and yaw
seat_rx, seat_ry, seat_rz (We on the angular acceleration, rad/s²), and seat_total is then
the total over the seat's six axes (8.2.3, k of contract.ROTATION_SITUATION in m/rad). The
occupant model is vertical only.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from seat_occupant_sim import contract
from seat_occupant_sim.comfort.annex_c import comfort_reactions
from seat_occupant_sim.comfort.axes import AXIS_FACTORS
from seat_occupant_sim.comfort.chebyshev import cheby1_lowpass_sos
from seat_occupant_sim.comfort.metrics import ComfortFigures, ComfortMeterBank
from seat_occupant_sim.model import aot
from seat_occupant_sim.model.topology import BODY_NAMES

# Decimated rows are metered in batches this long: a meter call has a fixed cost whatever
# its length (the running RMS windows hold 1 s), which short batches would pay over and
# over; figures() meters what is pending.
METER_BATCH_S = 4.0
# The model's bodies rated (contract.COMFORT_BODY_NAMES), as columns of its accelerations.
COMFORT_BODIES = tuple(BODY_NAMES.index(name) for name in contract.COMFORT_BODY_NAMES)
ANTI_ALIAS = (8, 0.05, 0.8)   # order, ripple (dB), corner / new Nyquist: scipy.signal.decimate's


def decimation_factor(substep_rate_hz: float,
                      analysis_rate_hz: float = contract.COMFORT_ANALYSIS_RATE_HZ) -> int:
    """Largest whole factor that keeps the rate at or above the analysis rate (at least 1)."""
    return max(1, int(substep_rate_hz / analysis_rate_hz + 1e-9))


def unity_dc(sos: np.ndarray) -> np.ndarray:
    """The sections with their gain set for 1 at DC. An even-order Chebyshev I (scipy's
    decimate filter) passes DC its ripple low, 0.05 dB = 0.57 %, and stays there to ~20 Hz,
    where Wk and Wd weigh most: figures rated from the decimated rows read that much low.
    Set to 1 at DC, the gain is within 0.1 % to 20 Hz and its ripple peak, +0.58 %, falls at
    ~80 Hz, the top of the comfort band."""
    dc = float(np.prod(sos[:, :3].sum(axis=1) / sos[:, 3:].sum(axis=1)))
    out = sos.copy()
    out[0, :3] /= dc
    return out


class Decimator:
    """Streaming anti-aliased decimation by a whole factor, rows of ``channels`` at a time."""

    def __init__(self, factor: int, channels: int) -> None:
        self.factor = int(factor)
        self.channels = int(channels)
        if self.factor > 1:
            order, ripple_db, corner = ANTI_ALIAS
            self.sos = unity_dc(cheby1_lowpass_sos(order, ripple_db, corner / self.factor))
            self._zi = np.zeros((self.sos.shape[0], 2, self.channels))
            self._sosfilt = aot.kernel('sosfilt')
            # kept from block to block: a new one each time added half the filter's time
            # (the kernel's first touch of fresh pages)
            self._filtered = np.empty((0, self.channels))
        self.reset()

    def reset(self) -> None:
        self._phase = 0
        if self.factor > 1:
            self._zi[:] = 0.0

    def process(self, block: np.ndarray) -> np.ndarray:
        """Every factor-th low-passed row (the last row of each group of factor rows)."""
        if self.factor == 1:
            return block
        if self._filtered.shape[0] < block.shape[0]:
            self._filtered = np.empty((block.shape[0], self.channels))
        filtered = self._filtered[:block.shape[0]]
        self._sosfilt(self.sos, block, self._zi, filtered)
        first = (self.factor - 1 - self._phase) % self.factor
        self._phase = (self._phase + block.shape[0]) % self.factor
        return filtered[first::self.factor].copy()


class SubstepComfort:
    """ISO 2631-1 figures of the seat and occupant from substep rows.

    ``update`` takes rows (n, channels) at the substep rate: seat vertical, head, torso,
    when ``floor`` the floor (the input under a seat), when ``horizontal`` seat fore-aft
    and lateral, and when ``rotation`` (which needs
    ``horizontal``) the seat's angular acceleration about fore-aft, lateral and vertical.
    Its ``channels`` and ``update`` let a TickFeed gather the node's ticks in front of it.
    """

    def __init__(self, weighting: str, substep_dt_s: float, horizontal: bool,
                 rotation: bool = False, floor: bool = False) -> None:
        if rotation and not horizontal:
            raise ValueError('rotation is rated with the horizontal axes (a six-axis seat)')
        self.weighting = weighting
        self.horizontal = bool(horizontal)
        self.rotation = bool(rotation)
        self.vertical_locations = contract.VERTICAL_LOCATIONS + (
            (contract.FLOOR_LOCATION,) if floor else ())
        self.substep_rate_hz = 1.0 / substep_dt_s
        factor = decimation_factor(self.substep_rate_hz)
        self.fs = self.substep_rate_hz / factor
        self.vertical = ComfortMeterBank(weighting, self.fs, len(self.vertical_locations))
        n_h = len(contract.HORIZONTAL_LOCATIONS)
        self.level = (ComfortMeterBank(contract.HORIZONTAL_WEIGHTING, self.fs, n_h)
                      if self.horizontal else None)
        n_r = len(contract.ROTATION_LOCATIONS)
        self.turn = (ComfortMeterBank(contract.ROTATION_WEIGHTING, self.fs, n_r)
                     if self.rotation else None)
        self.channels = (len(self.vertical_locations) + (n_h if self.horizontal else 0)
                         + (n_r if self.rotation else 0))
        self.decimator = Decimator(factor, self.channels)
        self._pending: list[np.ndarray] = []        # decimated rows not yet in the meters
        self._pending_rows = 0
        self._batch_rows = round(METER_BATCH_S * self.fs)

    def reset(self) -> None:
        self._pending, self._pending_rows = [], 0
        self.decimator.reset()
        self.vertical.reset()
        for bank in (self.level, self.turn):
            if bank is not None:
                bank.reset()

    def update(self, rows: np.ndarray) -> None:
        """Add substep rows (n, channels), all finite."""
        rows = np.asarray(rows, dtype=float)
        if rows.shape[0]:
            rows = self.decimator.process(rows)
        if rows.shape[0]:
            self._pending.append(rows)
            self._pending_rows += rows.shape[0]
        if self._pending_rows >= self._batch_rows:
            self._meter()

    def _meter(self) -> None:
        """The decimated rows through the meters (a call has a fixed cost: METER_BATCH_S)."""
        if not self._pending:
            return
        rows = np.concatenate(self._pending)
        self._pending, self._pending_rows = [], 0
        n_v = len(self.vertical_locations)
        n_h = n_v + len(contract.HORIZONTAL_LOCATIONS)
        self.vertical.update(rows[:, :n_v])
        if self.level is not None:
            self.level.update(rows[:, n_v:n_h])
        if self.turn is not None:
            self.turn.update(rows[:, n_h:])

    def figures(self) -> dict[str, ComfortFigures]:
        """Figures by location name (contract order), seat_total last when horizontal."""
        self._meter()
        out = dict(zip(self.vertical_locations, self.vertical.figures()))
        if self.level is not None:
            out.update(zip(contract.HORIZONTAL_LOCATIONS, self.level.figures()))
            axes = {'x': out['seat_x'], 'y': out['seat_y'], 'z': out['seat']}
            if self.turn is not None:
                # Annex C classes a translational a_w (m/s^2), not one axis of rotation
                out.update((name, dataclasses.replace(figures, comfort=()))
                           for name, figures in zip(contract.ROTATION_LOCATIONS,
                                                    self.turn.figures()))
                axes.update(zip(('rx', 'ry', 'rz'),
                                (out[name] for name in contract.ROTATION_LOCATIONS)))
            out[contract.TOTAL_LOCATION] = vibration_total_figures(axes)
        return out


SEAT_AXIS_FACTORS = {f.axis: f.k for situation in (contract.COMFORT_SITUATION,
                                                   contract.ROTATION_SITUATION)
                     for f in AXIS_FACTORS[situation]}


def vibration_total_figures(axes: dict[str, ComfortFigures]) -> ComfortFigures:
    """The point vibration total value a_v = √Σ(k a_w)² (ISO 2631-1 8.2) as ComfortFigures,
    over the seat axes given by name (x, y, z; rx, ry, rz with k in m/rad, 8.2.3).

    a_w and the running RMS combine this way; the VDV combines as (Σ (k VDV)⁴)^¼ (6.3.2);
    MTVV, peak and the ratios of a combined signal are not defined by the standard: NaN.
    """
    k = SEAT_AXIS_FACTORS
    z = axes['z']

    def rss(name: str) -> float:
        return math.sqrt(sum((k[a] * getattr(f, name)) ** 2 for a, f in axes.items()))

    a_v = rss('a_w')
    vdv = sum((k[a] * f.vdv) ** 4 for a, f in axes.items()) ** 0.25
    nan = math.nan
    return ComfortFigures(
        weighting='+'.join(f.weighting for f in axes.values()), a_w=a_v,
        running_rms=rss('running_rms'), mtvv=nan, vdv=vdv, crest_factor=nan, mtvv_ratio=nan,
        vdv_ratio=nan, comfort=comfort_reactions(a_v), duration_s=z.duration_s, peak=nan,
        msdv=nan, running_rms_exp=rss('running_rms_exp'), mtvv_exp=nan,
        sample_count=z.sample_count)
