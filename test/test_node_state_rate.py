"""occupant/state at state.rate_hz: decimated on model time, and only to a divisor of the
stepping rate (refused with the reason otherwise; a params file's bad value: every tick)."""

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray

from helpers.graph import newest_values
from helpers.node_process import NodeProcess
from seat_occupant_msgs.msg import OccupantState
from seat_occupant_sim.ros.tick_rates import state_cadence, state_rate_problem
from seat_occupant_sim.ros.tick_planner import NS, TickPlanner

STEPPING_HZ = 200.0
MAX_CATCHUP_S = 0.05   # the default stepping.max_catchup_s: the most one late tick advances


def test_a_state_rate_must_divide_the_stepping_rate():
    for rate in (0.0, 50.0, 200.0, 0.5, 1000.0 / 3.0):
        assert state_rate_problem(rate, 1000.0 if rate > 300 else 200.0) is None, rate
    for rate in (30.0, 70.0, 400.0, 199.0):
        problem = state_rate_problem(rate, 200.0)
        assert 'must divide publish_rate_hz = 200 Hz' in problem, (rate, problem)
    assert state_cadence(0.0) is None  # every tick


def test_states_go_out_once_per_period_of_model_time_whatever_the_ticks():
    """Ticks at 1 kHz that come late (catching up several steps) and one long stall: the
    states fall one in each 10 ms of model time counted from the first tick, none twice."""
    dt, state_period = 1e-4, 0.01
    planner, cadence = TickPlanner(dt, MAX_CATCHUP_S), state_cadence(1.0 / state_period)
    rng = np.random.default_rng(3)
    clock = 5 * NS + np.cumsum(1_000_000 + rng.integers(0, 400_000, 4000))
    clock[2000:] += 30_000_000                     # a 30 ms stall: one tick catches it up
    planner.restart(int(clock[0]))
    model_time, stamps, published = 0.0, [], []
    for now_ns in clock[1:]:
        model_time += planner.plan(int(now_ns), model_time) * dt
        stamps.append(planner.stamp_ns(model_time))
        if cadence.due(stamps[-1]):
            published.append(stamps[-1])
    periods = (np.array(published) - stamps[0]) // round(state_period * NS)
    assert np.all(np.diff(periods) >= 1), 'two states in one period'
    assert np.count_nonzero(np.diff(periods) > 1) <= 1, 'periods without a state besides the stall'
    assert len(published) >= 0.99 * (stamps[-1] - stamps[0]) / NS / state_period


def states_per_model_second(states: list) -> tuple[float, float, float]:
    """(count over span, median interval, span) of states by their model time."""
    sim_times = np.array([m.sim_time for m in states])
    span = sim_times[-1] - sim_times[0]
    return (len(states) - 1) / span, float(np.median(np.diff(sim_times))), span


def assert_states_at(states: list, rate_hz: float, least: float = 0.9) -> None:
    """The states are at rate_hz of model time: their median interval is the period to within
    half a tick (ticks end where the clock is, a few substeps either side), and their number
    over the model time they span at least ``least`` of the rate's (a period one tick stepped
    over whole on this shared machine has none), and more only by the states a catch-up can
    put at both ends of the span."""
    per_second, median, span = states_per_model_second(states)
    assert abs(median - 1.0 / rate_hz) <= 0.5 / STEPPING_HZ, (median, rate_hz)
    assert least * rate_hz * span <= len(states) - 1 \
        <= rate_hz * span + MAX_CATCHUP_S * rate_hz + 1, (len(states), span, per_second)


def test_the_node_publishes_states_at_state_rate_and_changes_it_at_run_time(tmp_path, probe):
    states = probe.listen(OccupantState, 'occupant/state')
    with NodeProcess(tmp_path, publish_rate_hz=STEPPING_HZ, state__rate_hz=50.0) as node:
        probe.wait_for(lambda: len(states) > 60, 60, '60 states')
        at_50 = list(states[5:])
        for change in ({'state__rate_hz': 30.0}, {'publish_rate_hz': 175.0}):
            result = probe.set_parameters('occupant_node', **change)[0]
            assert not result.successful and 'must divide publish_rate_hz' in result.reason, \
                (change, result.reason)
        result = probe.set_parameters('occupant_node', state__rate_hz=100.0)[0]
        assert result.successful, result.reason
        changed = len(states)
        probe.wait_for(lambda: len(states) > changed + 120, 60, '120 states at 100 Hz')
        assert node.alive(), node.output()
    assert_states_at(at_50, 50.0)
    assert_states_at(states[changed + 5:], 100.0)


def test_a_params_file_rate_that_does_not_divide_is_reported_and_every_tick_used(
        tmp_path, probe):
    states = probe.listen(OccupantState, 'occupant/state')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path, publish_rate_hz=STEPPING_HZ, state__rate_hz=30.0) as node:
        probe.wait_for(lambda: len(states) > 200 and diagnostics, 60, 'states, diagnostics')
        assert node.alive(), node.output()
        assert 'state.rate_hz = 30 Hz must divide' in node.output()
    parameters = newest_values(diagnostics, 'parameters')
    assert 'state.rate_hz = 30 Hz must divide' in parameters['_message']
    # every tick: a stall of the starting node loses a state per tick it covers, so at least
    # half the ticks' states, still far above the refused 30 Hz
    assert_states_at(states[5:], STEPPING_HZ, least=0.5)
