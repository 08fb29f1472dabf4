"""What the report draws, gathered while the replay driver runs over the log.

A tap of run_replay: every answered block goes into envelopes of the accelerations and of the
running peak ARs (bounded memory however long the drive) and into the seat and head series the
transmissibility needs (two float64 arrays, growing with the drive's length).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from seat_occupant_sim.offline.replay import ReplayOptions, ReplaySummary, run_replay
from seat_occupant_sim.model import BODY_NAMES, IntegrationParams, ModelParams
from seat_occupant_sim.report.envelope import Envelope
from seat_occupant_sim.visual.peak_sampler import PeakSampler

HEAD = BODY_NAMES.index('head')
PLOT_BINS = 2000          # to 4000 (min, max) pairs per signal: ~1 bin a pixel, zoomable


class DriveTap:
    """Collects one replay's blocks (call it with each SampleResponse)."""

    def __init__(self, window_s: float, ratios_rate_hz: float) -> None:
        self.accel = Envelope(1 + len(BODY_NAMES), PLOT_BINS)  # seat, then the bodies
        self.peaks = Envelope(len(BODY_NAMES), PLOT_BINS)
        self.sampler = PeakSampler(window_s, ratios_rate_hz)
        self._seat: list[np.ndarray] = []
        self._head: list[np.ndarray] = []
        self._floor: list[np.ndarray] = []      # with a seat under the pelvis

    def __call__(self, r) -> None:
        self.accel.add(r.state_t_ns, np.column_stack((r.ratio_seat, r.acceleration)))
        rows, peaks = self.sampler.take(r.state_t_ns, r.ratio_seat, r.acceleration)
        self.peaks.add(r.state_t_ns[rows], peaks)
        self._seat.append(np.array(r.ratio_seat, float))
        self._head.append(np.array(r.acceleration[:, HEAD], float))
        if r.floor_acceleration is not None:
            self._floor.append(np.array(r.floor_acceleration, float))

    def floor_series(self) -> np.ndarray | None:
        """The floor's acceleration under a seat, every sample (m/s^2); None without a seat."""
        return np.concatenate(self._floor) if self._floor else None

    def series(self) -> tuple[np.ndarray, np.ndarray]:
        """Seat and head acceleration, every sample (m/s^2)."""
        return np.concatenate(self._seat or [np.empty(0)]), np.concatenate(
            self._head or [np.empty(0)])

    @property
    def peak_time_offset_s(self) -> float:
        """Where the peak envelope's zero lies on the acceleration envelope's time axis."""
        if self.peaks.origin is None or self.accel.origin is None:
            return 0.0
        return (self.peaks.origin - self.accel.origin) * 1e-9


@dataclass
class Drive:
    """A replayed log and what was gathered from it."""

    summary: ReplaySummary
    tap: DriveTap
    params: ModelParams
    sample_rate_hz: float | None


def replay_drive(path: str | Path, params: ModelParams, integration: IntegrationParams,
                 exposure_s: float | None = None, seat: dict | None = None,
                 **replay_args) -> Drive:
    """Replay ``path`` (as ``seat-occupant replay`` does, without OUT) and gather the drive;
    ``exposure_s`` is the health assessment's exposure time (default: the rated length),
    ``seat`` the ReplayOptions of where the seat is (cli.inputs.seat_options)."""
    options = ReplayOptions(exposure_s=exposure_s, **(seat or {}))
    tap = DriveTap(options.ratios_window_s, options.ratios_rate_hz)
    summary = run_replay(path, params, integration, options=options, taps=[tap],
                         **replay_args)
    return Drive(summary, tap, params, _rate_from(summary))


def _rate_from(summary: ReplaySummary) -> float | None:
    """The input's rate: the series are per input sample (comfort is rated at its own rate)."""
    bandwidth = summary.seat_input.get('bandwidth_hz') if summary.seat_input else None
    if bandwidth:
        return 2.0 * bandwidth
    if summary.samples > 1 and summary.log_duration_s > 0:
        return (summary.samples - 1) / summary.log_duration_s
    return None
