"""``/occupant/markers`` in a replay's OUT file, so a replayed drive plays in a 3D panel.

Composes the node's marker geometry (visual.marker_geometry), the marker cadence and running
peak AR (visual.peak_sampler) and their CDR bytes (bag.marker_cdr): one MarkerArray at the
node's marker rate, each with the state of the row it is written after and the running peak
AR through that row. bag/ only encodes and writes.
"""

from __future__ import annotations

from seat_occupant_sim import contract
from seat_occupant_sim.bag.marker_cdr import MarkerArrayEncoder
from seat_occupant_sim.visual.marker_geometry import (
    DEFAULT_SCALE, MOTIONS, OccupantMarkers, lifetime_s)
from seat_occupant_sim.visual.peak_sampler import PeakSampler


class MarkerStream:
    """One MarkerArray per marker period, as (row, channel, payload) inserts for write_rows."""

    def __init__(self, writer, params, frame_id: str, rate_hz: float, window_s: float,
                 scale: float = DEFAULT_SCALE, motion: str = MOTIONS[0]) -> None:
        self.channel = writer.add_topic(contract.in_log(contract.MARKERS_TOPIC),
                                        contract.MARKERS_TYPE)
        self.geometry = OccupantMarkers(params, scale, motion)
        self.sampler = PeakSampler(window_s, rate_hz)
        self.encoder = MarkerArrayEncoder(frame_id, lifetime_s(rate_hz))

    def inserts(self, r) -> list[tuple[int, int, bytes]]:
        """Marker messages due in the response block ``r`` (a SampleResponse)."""
        rows, peaks = self.sampler.take(r.state_t_ns, r.ratio_seat, r.acceleration)
        if not len(rows):
            return []
        travel = None if r.seat_travel is None else r.seat_travel[rows]
        frames = self.geometry.frames(r.relative_displacement[rows], r.seat_displacement[rows],
                                      peaks, travel)
        payloads = self.encoder.encode(frames, r.state_t_ns[rows])
        return [(row, self.channel, payload) for row, payload in zip(rows.tolist(), payloads)]
