"""The integration step: ``auto`` picks one the friction law allows, an explicit one is checked.

Every entry point (CLI, config files, the node) resolves ``integration.dt`` here, by the
contract's rule, so they agree on which step is meaningful and step alike. AUTO (0) means:
AUTO_STEP_S where the friction law allows it, else the largest whole fraction of
AUTO_STEP_S within AUTO_STEP_MARGIN of the law's limit (friction.stable_step_limit), so that
a node's tick of whole 0.1 ms is whole steps too. The sweep then shortens the step a little more per
frequency so that a seat period is a whole number of steps. An explicit step above the limit
is refused with the reason, unless allow_unstable asks for it on purpose; every output then
carries the reason (friction.friction_warnings).
"""

import math

from seat_occupant_sim.contract import AUTO_STEP_MARGIN, AUTO_STEP_S
from seat_occupant_sim.model.friction import friction_warnings, stable_step_limit
from seat_occupant_sim.model.params import (DT_RANGE, IntegrationParams, ModelParams,
                                            ParameterError)

AUTO = 0.0


def auto_step(params: ModelParams) -> float:
    """AUTO_STEP_S if the friction law allows it, else the largest whole fraction of it under
    AUTO_STEP_MARGIN of the law's limit."""
    limit = stable_step_limit(params)
    if AUTO_STEP_S <= limit * (1 + 1e-9):
        return AUTO_STEP_S
    steps = math.ceil(AUTO_STEP_S / (AUTO_STEP_MARGIN * limit) - 1e-9)
    return max(DT_RANGE[0], AUTO_STEP_S / steps)


def resolve_step(params: ModelParams, method: str, dt: float,
                 allow_unstable: bool = False) -> IntegrationParams:
    """The IntegrationParams to run: dt AUTO chosen by auto_step, an explicit dt checked.

    ParameterError when an explicit dt is beyond the friction law's limit and allow_unstable
    is not set; the message says why and how to get a meaningful step.
    """
    if dt == AUTO:
        return IntegrationParams(method, auto_step(params))
    if not DT_RANGE[0] <= dt <= DT_RANGE[1]:
        raise ParameterError(f'integration.dt: 0 (auto) or within [{DT_RANGE[0]:g}, '
                             f'{DT_RANGE[1]:g}] s, got {dt!r}')
    integration = IntegrationParams(method, dt)
    reasons = friction_warnings(params, integration)
    if reasons and not allow_unstable:
        raise ParameterError(f'integration.dt: {reasons[0]}. Leave integration.dt at 0 (auto: '
                             f'{auto_step(params):.4g} s here), or set '
                             'integration.allow_unstable (CLI: --allow-unstable) to run it '
                             'anyway')
    return integration



SIGNUM_STEP_ENDS = 'signum with accelerations taken at step ends'


def step_end_problems(params: ModelParams, integration: IntegrationParams) -> list[str]:
    """Why accelerations sampled at step ends (the node, replay, comfort) are meaningless for
    this model and step; empty when they are not.

    friction_warnings, plus signum at any step: its step-end accelerations sample the jumps of
    2F/m_back at every flip (the back's peak AR reads about 7); only the sweep's
    velocity-based ARs converge for it.
    """
    problems = friction_warnings(params, integration)
    if params.friction.model == 'signum' and params.friction.force > 0.0:
        problems.append(f'{SIGNUM_STEP_ENDS}: they sample the friction\'s jumps, so '
                        'accelerations, ratios and comfort figures are meaningless; use '
                        'karnopp (or tanh) here, signum in seat-occupant sweep')
    return problems
