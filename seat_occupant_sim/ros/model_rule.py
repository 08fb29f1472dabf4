"""The node's model rule: the model and step its settings give, or the reason they give
none (checks that need several settings at once).
"""

from seat_occupant_sim.comfort import minimum_sample_rate
from seat_occupant_sim.model import MODEL_OPTIONS, ParameterError, model_from_options
from seat_occupant_sim.model.step import SIGNUM_STEP_ENDS, step_end_problems
from seat_occupant_sim.ros.tick_rates import state_rate_problem, wake_rate_problem

MODEL_OPTIONS_NAMES = frozenset(o.name for o in MODEL_OPTIONS)


def model_for(values: dict):
    """(ModelParams, IntegrationParams) of the settings, or ParameterError.

    Comfort is rated from the substeps (decimated to 1 kHz when 1/dt allows), so dt is
    also bounded by what the comfort weighting needs. An auto step is the offline tools'
    (model.step: the tick does not enter it).
    """
    params, integration = model_from_options(
        {k: v for k, v in values.items() if k in MODEL_OPTIONS_NAMES})
    signum = [p for p in step_end_problems(params, integration)
              if p.startswith(SIGNUM_STEP_ENDS)]
    if signum and not values['integration.allow_unstable']:
        raise ParameterError(f'model.friction_model: {signum[0]}; set '
                             'integration.allow_unstable to run it anyway')
    weighting = values['comfort.weighting']
    if 1.0 / integration.dt < minimum_sample_rate(weighting):
        raise ParameterError(
            f'integration.dt = {integration.dt:g} s is too long for the {weighting} comfort '
            f'weighting, which needs dt <= {1.0 / minimum_sample_rate(weighting):g} s')
    return params, integration


def cross_check(values: dict) -> str | None:
    """Checks that need several values at once; the reason, or None."""
    try:
        model_for(values)
    except ParameterError as error:
        return str(error)
    rates = (state_rate_problem(values['state.rate_hz'], values['publish_rate_hz'])
             or wake_rate_problem(values['stepping.wake_rate_hz'], values['publish_rate_hz'],
                                  values['state_qos_depth']))
    if rates is not None:
        return rates
    if values['excitation.random.band_low_hz'] >= values['excitation.random.band_high_hz']:
        return 'excitation.random.band_low_hz must be below excitation.random.band_high_hz'
    if values['excitation.sweep.start_hz'] > values['excitation.sweep.stop_hz']:
        return 'excitation.sweep.start_hz must not exceed excitation.sweep.stop_hz'
    return None
