"""ISO 2631-1:1997 ride comfort: frequency weightings and metrics, with no ROS import."""

from seat_occupant_sim.comfort.annex_c import COMFORT_BANDS, comfort_reactions, ComfortBand
from seat_occupant_sim.comfort.axes import AXIS_FACTORS, AxisFactor, vibration_total
from seat_occupant_sim.comfort.digital import (design_sos, digital_response,
                                               minimum_sample_rate, weight, WeightingFilter)
from seat_occupant_sim.comfort.metrics import (ComfortFigures, ComfortMeter, ComfortMeterBank,
                                               evaluate)
from seat_occupant_sim.comfort.weightings import (PARAMETERS, weighting_magnitude,
                                                  weighting_response, WEIGHTINGS)

__all__ = [
    'AXIS_FACTORS', 'AxisFactor', 'COMFORT_BANDS', 'ComfortBand', 'ComfortFigures',
    'ComfortMeter', 'ComfortMeterBank', 'PARAMETERS', 'WEIGHTINGS', 'WeightingFilter',
    'comfort_reactions', 'design_sos', 'digital_response', 'evaluate', 'minimum_sample_rate',
    'vibration_total', 'weight', 'weighting_magnitude', 'weighting_response',
]
