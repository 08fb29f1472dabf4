"""Coulomb friction between back and torso, in three steppable forms, and their numerical limits.

The paper's force is F sgn(v_torso - v_back) on the back and the opposite on the torso. A sign
function flips the back's acceleration by 2F/m_back (about 9.7 g) at every step that crosses
zero, so fixed-step integration chatters. ``tanh`` smooths the sign over v_eps but is stiff: the
slope F/v_eps over the reduced mass of back and torso is an eigenvalue near -1.9e5 1/s for the
paper's values, and an explicit RK4 step stays stable only below 2.785/|lambda| (about 1.5e-5 s).
``karnopp`` inside a stick band |dv| < v_eps applies the force that keeps both bodies together
(clipped to +-F) plus a pull dv/stick_tau towards zero slip; it is not stiff, so dt = 1e-4 s is
stable and, for the paper's experiment, agrees with tanh to better than 1 %. ``signum`` keeps
chattering at any step, but the chatter's velocity jumps shrink with dt, so ARs taken from the
velocities (ratios.py) converge to karnopp's once a flip moves the back by little enough.
The laws themselves are in equations.derivative (the one definition of the forces); this
module holds their numerical limits.
"""

import math
import warnings

from seat_occupant_sim.model.params import IntegrationParams, ModelParams
from seat_occupant_sim.model.topology import BACK, TORSO

RK_STABILITY_LIMIT = 2.785
"""|h lambda| at which 4-stage 4th-order Runge-Kutta (RK4 and RK-Gill alike) turns unstable on
the negative real axis."""

FRICTION_CODES = {'tanh': 0, 'karnopp': 1, 'signum': 2}


class FrictionWarning(UserWarning):
    """The friction law and the step chosen will not give meaningful accelerations."""


KARNOPP_VALIDATED = (1e-4, 3.048e-4)
"""(dt s, v_eps m/s) at which karnopp reproduces the paper's experiment (checked against dt =
1e-5). The stick band must not be jumped in one step, so the usable step scales with v_eps;
at twice this step the sweep is off by up to 0.8 %, from five times it chatters."""


SIGNUM_FLIP_DV = 1e-3
"""m/s: the largest velocity jump 2 F dt / m_back of one sign flip of the back allowed. For the
paper's values that is dt = 1.06e-5 s, where signum's velocity-based peak ARs agree with
karnopp's to 0.3 % at 5-15 Hz (rk4 and rkgill); at 1e-4 s they are off by up to 9 %."""


def stable_step_limit(params: ModelParams) -> float:
    """Largest step (s) the friction law allows; inf when it imposes none.

    tanh: RK stability of its slope; karnopp: the validated step scaled with v_eps (and the
    stability of the stick pull, 2.785 stick_tau, which is larger for the allowed taus);
    signum: the step whose flips move the back by SIGNUM_FLIP_DV.
    """
    friction = params.friction
    if friction.force == 0.0:
        return math.inf
    if friction.model == 'signum':
        return SIGNUM_FLIP_DV * params.masses[BACK] / (2.0 * friction.force)
    if friction.model == 'karnopp':
        dt, v_eps = KARNOPP_VALIDATED
        return min(RK_STABILITY_LIMIT * friction.stick_tau, dt * friction.v_eps / v_eps)
    m_back, m_torso = params.masses[BACK], params.masses[TORSO]
    reduced_mass = m_back * m_torso / (m_back + m_torso)
    return RK_STABILITY_LIMIT * friction.v_eps * reduced_mass / friction.force


def friction_warnings(params: ModelParams, integration: IntegrationParams) -> list[str]:
    """Plain-language reasons why this friction law at this step gives meaningless ARs."""
    friction = params.friction
    limit = stable_step_limit(params)
    if integration.dt <= limit * (1 + 1e-9):
        return []
    if friction.model == 'signum':
        return [f'friction_model signum chatters too coarsely at this step: dt = '
                f'{integration.dt:g} s exceeds {limit:.3g} s, where each flip of the sign moves '
                f'the back by {SIGNUM_FLIP_DV:g} m/s; the ARs of back and torso are '
                'meaningless; use a smaller integration.dt or friction_model karnopp']
    if friction.model == 'tanh':
        return [f'friction_model tanh is stiff at this step: dt = {integration.dt:g} s exceeds '
                f'its stable limit {limit:.3g} s, the friction will chatter; use a smaller '
                'integration.dt or friction_model karnopp']
    return [f'friction_model karnopp at dt = {integration.dt:g} s is beyond the step it was '
            f'validated at ({limit:.3g} s for v_eps = {friction.v_eps:g} m/s): the slip may '
            'jump the stick band and chatter; use a smaller integration.dt or a larger v_eps']


def warn_about_friction(params: ModelParams, integration: IntegrationParams) -> None:
    """Emit a FrictionWarning for each reason friction_warnings finds."""
    for message in friction_warnings(params, integration):
        warnings.warn(message, FrictionWarning, stacklevel=3)
