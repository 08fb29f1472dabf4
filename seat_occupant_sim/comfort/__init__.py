"""ISO 2631-1:1997 ride comfort: frequency weightings and metrics, with no ROS import.

The names below load on first use (PEP 562): importing one submodule, e.g. weightings for the
list of WEIGHTINGS in a command's help, then does not pull in scipy.signal for the filters.
"""

from seat_occupant_sim.lazy_exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'COMFORT_BANDS': 'annex_c', 'ComfortBand': 'annex_c', 'comfort_reactions': 'annex_c',
    'AXIS_FACTORS': 'axes', 'AxisFactor': 'axes', 'vibration_total': 'axes',
    'WeightingFilter': 'digital', 'design_sos': 'digital', 'digital_response': 'digital',
    'minimum_sample_rate': 'digital', 'weight': 'digital',
    'ComfortFigures': 'metrics', 'ComfortMeter': 'metrics', 'ComfortMeterBank': 'metrics',
    'evaluate': 'metrics', 'TickFeed': 'tick_feed', 'SubstepComfort': 'substep_comfort',
    'Decimator': 'substep_comfort',
    'PARAMETERS': 'weightings', 'WEIGHTINGS': 'weightings', 'weighting_magnitude': 'weightings',
    'weighting_response': 'weightings',
})
