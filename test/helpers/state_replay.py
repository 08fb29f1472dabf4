"""The default node's outputs (config/occupant.yaml: a 5 Hz, 1 g sinusoid) computed again by
the model core, to hold the node's values to it: its states stepped again from the first one
heard to each next, its seat comfort rated in one batch."""

import numpy as np
import pytest

from seat_occupant_sim.comfort import SubstepComfort
from seat_occupant_sim.model import load_config_file, Simulator
from seat_occupant_sim.model.forcing import heart_rate_hz, PHASE_WRAP_BEATS
from seat_occupant_sim.model.simulator import SimState
from seat_occupant_sim.seat_motion import Sinusoid


def assert_states_follow_the_model(states: list, backend: str) -> None:
    """From the first state heard (ticks before it may go unheard while discovery runs),
    the model again with ``backend``'s kernel, one advance from a state to the next (their
    distance from sim_time): the states' accelerations and displacements equal its."""
    params, integration = load_config_file('config/occupant.yaml')
    dt, first = integration.dt, states[0]
    source = Sinusoid(5.0, 1.0)                  # config/occupant.yaml's excitation
    relative_velocity = np.array(first.velocity) - first.seat_velocity
    relative_acceleration = np.array(first.acceleration) - first.seat_acceleration
    phase = heart_rate_hz(5.0) * first.sim_time % PHASE_WRAP_BEATS
    sim = Simulator(params, integration, backend=backend)
    sim.restore(SimState(first.sim_time, (*first.relative_displacement, *relative_velocity),
                         tuple(relative_acceleration), phase, 5.0))
    for msg in states[1:]:
        n = round((msg.sim_time - sim.time) / dt)
        times = sim.time + 0.5 * dt * np.arange(2 * n + 1)
        accel = sim.advance(source.kinematics(times)[2])
        assert_state_is(msg, sim, accel[-1])


STATE_RTOL = 1e-10
"""How near a live state must be to the model stepped again. The node and the test split the
steps into different calls, so their times and heart phases round differently (a loaded
machine splits them most); a tick stepped at the wrong heart rate moves the states by orders
of magnitude more (both measured in docs/performance.md)."""


def assert_state_is(msg, sim, acceleration) -> None:
    """The state ``msg`` is the model ``sim`` now, ``acceleration`` its last step's."""
    assert msg.sim_time == pytest.approx(sim.time, abs=1e-9)
    for live, offline in ((msg.acceleration, acceleration),
                          (msg.relative_displacement, sim.displacement)):
        scale = np.abs(offline).max()
        assert np.allclose(live, offline, rtol=STATE_RTOL, atol=STATE_RTOL * scale), \
            msg.sim_time


def batch_seat_comfort(duration_s: float):
    """The seat's comfort figures of the default sinusoid over ``duration_s``, its substeps
    rated in one batch by the node's rule (substeps to 1 kHz)."""
    dt = 1e-4
    seat = Sinusoid(5.0, 1.0).acceleration(dt * np.arange(1, round(duration_s / dt) + 1))
    rater = SubstepComfort('Wk', dt, horizontal=False)
    rater.update(np.column_stack((seat, seat, seat)))       # (bodies: only the seat is checked)
    return rater.figures()['seat']
