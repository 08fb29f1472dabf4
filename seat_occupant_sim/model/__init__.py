"""Muksian & Nash (1974) seated-occupant model: parameters, stepping, experiment (no ROS).

The names below are the contract other packages use (notes/api.md); the submodules hold the
rest: experiment (sweeps), ratios, linear (frequency response, modes), dynamics (equations).
"""

from seat_occupant_sim.model.experiment import SweepResult, run_sweep
from seat_occupant_sim.model.options import (
    MODEL_OPTIONS, Option, load_config_file, model_from_options)
from seat_occupant_sim.model.params import IntegrationParams, ModelParams, ParameterError
from seat_occupant_sim.model.presets import load_preset
from seat_occupant_sim.model.simulator import Simulator
from seat_occupant_sim.model.topology import BODY_NAMES

__all__ = [
    'BODY_NAMES', 'IntegrationParams', 'MODEL_OPTIONS', 'ModelParams', 'Option',
    'ParameterError', 'Simulator', 'SweepResult', 'load_config_file', 'load_preset',
    'model_from_options', 'run_sweep',
]
