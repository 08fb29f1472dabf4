"""The internal seat-motion source named by the node's ``excitation.*`` parameters."""

from seat_occupant_sim.seat_motion import Chirp, RandomRide, Sinusoid, SteppedSweep


def build_source(settings: dict):
    """A seat_motion source from the node settings (excitation.source is not 'topic')."""
    s = settings
    kind = s['excitation.source']
    if kind == 'sinusoid':
        return Sinusoid(s['excitation.frequency_hz'], s['excitation.amplitude_g'])
    if kind == 'random':
        return RandomRide(s['excitation.random.rms_m_s2'], s['excitation.random.band_low_hz'],
                          s['excitation.random.band_high_hz'], seed=s['excitation.random.seed'])
    if s['excitation.sweep.mode'] == 'chirp':
        return Chirp(s['excitation.sweep.start_hz'], s['excitation.sweep.stop_hz'],
                     s['excitation.sweep.duration_s'], s['excitation.amplitude_g'], law='log')
    return SteppedSweep(s['excitation.sweep.start_hz'], s['excitation.sweep.stop_hz'],
                        s['excitation.sweep.step_hz'], s['excitation.sweep.dwell_s'],
                        s['excitation.amplitude_g'])
