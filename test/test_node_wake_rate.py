"""stepping.wake_rate_hz: the stepping thread wakes less often and runs the ticks due since
back to back, so the states and outputs are those of a node that woke for every tick, only
leaving in bursts; a wake-up's ticks where nothing reads the model are stepped in one call."""

import contextlib

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu

from helpers.graph import newest_values
from helpers.node_process import NodeProcess
from helpers.state_replay import (assert_state_is, assert_states_follow_the_model,
                                  batch_seat_comfort)
from seat_occupant_msgs.msg import OccupantState, RideComfort
from seat_occupant_sim.model import load_config_file, Simulator
from seat_occupant_sim.ros.tick_rates import ticks_per, wake_rate_problem
from seat_occupant_sim.seat_motion import SteppedSweep

STEPPING_HZ = 200.0
WAKE_HZ = 25.0                      # 8 ticks a wake-up
DEPTH = 10                          # the default state_qos_depth


def test_a_wake_rate_runs_whole_ticks_that_fit_the_state_history():
    assert ticks_per(0.0, STEPPING_HZ) == 1 and ticks_per(25.0, STEPPING_HZ) == 8
    for rate in (0.0, 200.0, 100.0, 25.0, 20.0):
        assert wake_rate_problem(rate, STEPPING_HZ, DEPTH) is None, rate
    for rate in (30.0, 300.0, 199.0):
        problem = wake_rate_problem(rate, STEPPING_HZ, DEPTH)
        assert 'must divide publish_rate_hz = 200 Hz' in problem, (rate, problem)
    problem = wake_rate_problem(10.0, STEPPING_HZ, DEPTH)     # 20 ticks, 10 states held
    assert 'runs 20 ticks a wake-up' in problem and 'raise state_qos_depth to 20' in problem
    assert wake_rate_problem(10.0, STEPPING_HZ, 20) is None


def stepping_values(diagnostics) -> dict:
    return newest_values(diagnostics, 'stepping')


def assert_one_a_period(stamps_s: np.ndarray, period_s: float, what: str) -> None:
    """One a period of model time: none twice, spaced by the period (a tick ends where the
    clock is, so a late wake-up's last tick is longer and the next one's first shorter, as a
    late tick is), and at least half of them there: a stall longer than half a wake period
    skips wake-ups, as it skips ticks, while one message a wake-up instead of one a tick
    would leave an eighth."""
    intervals = np.diff(stamps_s)
    assert np.all(intervals > 0), (what, intervals.min())
    assert abs(np.median(intervals) - period_s) <= 0.5 * period_s, (what, np.median(intervals))
    assert len(intervals) >= 0.5 * (stamps_s[-1] - stamps_s[0]) / period_s, (what, len(intervals))


def test_woken_less_often_the_node_publishes_every_tick_state_of_the_model(tmp_path, probe):
    """States every tick: each of a wake-up's 8 ticks publishes its own."""
    states = probe.listen(OccupantState, 'occupant/state')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path, publish_rate_hz=STEPPING_HZ,
                     stepping__wake_rate_hz=WAKE_HZ) as node:
        probe.wait_for(lambda: len(states) > 400 and stepping_values(diagnostics), 60,
                       '400 states and diagnostics')
        assert node.alive(), node.output()
    stepping = stepping_values(diagnostics)
    assert stepping['ticks_per_wake'] == '8' and float(stepping['nominal_rate_hz']) == WAKE_HZ
    assert_one_a_period(np.array([m.sim_time for m in states[10:]]), 1.0 / STEPPING_HZ,
                        'states')
    assert_states_follow_the_model(states[10:60], backend='numba')


def test_ticks_nothing_reads_are_stepped_together_and_give_the_same_figures(tmp_path, probe):
    """States at 50 Hz from 8-tick wake-ups: most ticks read nothing and are stepped in the
    call of a later one. The states are still the model's, the seat input (published for
    every period a call stepped) has no hole, and the seat comfort is the batch figure (a
    stall of up to 1 s is caught up, not dropped, so that neither can have a hole)."""
    states = probe.listen(OccupantState, 'occupant/state')
    seat_input = probe.listen(Imu, 'occupant/seat_input')
    comfort = probe.listen(RideComfort, 'occupant/ride_comfort')
    with NodeProcess(tmp_path, publish_rate_hz=STEPPING_HZ, stepping__wake_rate_hz=WAKE_HZ,
                     state__rate_hz=50.0, stepping__max_catchup_s=1.0) as node:
        probe.wait_for(lambda: len(states) > 60 and any(
            m.location == 'seat' and m.duration_s > 3.0 for m in comfort), 60,
            '60 states and 3 s of seat comfort')
        assert node.alive(), node.output()
    assert_one_a_period(np.array([m.sim_time for m in states[5:]]), 1.0 / 50.0, 'states')
    assert_states_follow_the_model(states[5:60], backend='numba')
    stamps = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
                       for m in seat_input[10:]])
    assert_one_a_period(stamps, 1.0 / STEPPING_HZ, 'seat input')
    intervals = np.diff(stamps)
    assert intervals.max() <= 1.5 * np.median(intervals), 'a hole in the seat input'
    live = next(m for m in comfort if m.location == 'seat' and m.duration_s > 3.0)
    batch = batch_seat_comfort(live.duration_s)
    for name in ('a_w', 'vdv', 'mtvv', 'crest_factor'):
        assert getattr(live, name) == pytest.approx(getattr(batch, name), rel=1e-6), name


def test_a_wake_rate_that_does_not_fit_is_refused_with_the_reason(tmp_path, probe):
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path, publish_rate_hz=STEPPING_HZ,
                     stepping__wake_rate_hz=WAKE_HZ) as node:
        probe.wait_for(lambda: stepping_values(diagnostics), 60, 'diagnostics')
        for change, reason in (({'stepping__wake_rate_hz': 30.0}, 'must divide'),
                               ({'stepping__wake_rate_hz': 10.0}, 'raise state_qos_depth'),
                               ({'publish_rate_hz': 190.0}, 'must divide')):
            result = probe.set_parameters('occupant_node', **change)[0]
            assert not result.successful and reason in result.reason, (change, result.reason)
        result = probe.set_parameters('occupant_node', stepping__wake_rate_hz=50.0)[0]
        assert result.successful, result.reason
        probe.wait_for(lambda: stepping_values(diagnostics).get('ticks_per_wake') == '4', 30,
                       'four ticks a wake-up')
        assert node.alive(), node.output()


SWEEP = dict(start_hz=4.0, stop_hz=9.0, step_hz=1.0, dwell_s=0.1035)
"""Five frequency steps in 0.6 s, each inside a 5 ms tick (0.1035 s, 0.207 s, ...: none at a
tick's end); most of the ticks after them are ones that 8-tick wake-ups with states at 50 Hz
merge with the ticks before (three of the five, as the node's first tick falls)."""


def test_ticks_are_not_merged_across_a_change_of_seat_frequency(tmp_path, probe):
    """The heart rate follows the seat frequency at the start of each step call, so a call
    that merged the ticks on both sides of a sweep's frequency step would run the later ones
    at the earlier heart rate. Under sim time, this test's /clock wakes the node one wake
    period at a time, so its ticks are the clock's 5 ms: the states must be those of the model
    stepped tick by tick, each tick at the heart rate of the frequency at its start."""
    states = probe.listen(OccupantState, 'occupant/state')
    clock_pub = probe.node.create_publisher(Clock, '/clock', 10)
    wake_ns, now_ns = round(1e9 / WAKE_HZ), 1000 * 10**9
    with NodeProcess(tmp_path, use_sim_time=True, publish_rate_hz=STEPPING_HZ,
                     stepping__wake_rate_hz=WAKE_HZ, state__rate_hz=50.0,
                     excitation__source='sweep',
                     **{f'excitation__sweep__{name}': value for name, value in SWEEP.items()}
                     ) as node:
        probe.wait_for(lambda: clock_pub.get_subscription_count() and probe.node.count_publishers(
            '/occupant/state'), 60, 'the node on /clock and occupant/state')
        while not states or states[-1].sim_time < 0.6:
            heard = len(states)
            now_ns += wake_ns
            clock_pub.publish(Clock(clock=Time(sec=now_ns // 10**9, nanosec=now_ns % 10**9)))
            # a wake-up's 2 states; until the first, the next clock only once this one has
            # long been taken (a clock that replaced an unread one would merge two wake-ups)
            if heard:
                probe.wait_for(lambda: len(states) >= heard + 2, 60, 'the states of a wake-up')
            else:
                with contextlib.suppress(AssertionError):
                    probe.wait_for(lambda: states, 2.0)
            assert node.alive(), node.output()
    assert_states_follow_the_ticks(states, SteppedSweep(**SWEEP), 1.0 / STEPPING_HZ)


def assert_states_follow_the_ticks(states: list, source, period_s: float) -> None:
    """The model stepped one tick (``period_s``) per call from rest at time 0, the heart rate
    set from the source's frequency at each tick's start: every state equals it."""
    params, integration = load_config_file('config/occupant.yaml')
    dt = integration.dt
    per_tick = round(period_s / dt)
    sim = Simulator(params, integration, backend='numba')
    by_time = {round(msg.sim_time / period_s): msg for msg in states}
    assert len(by_time) == len(states), 'two states at one tick'
    for tick in range(1, max(by_time) + 1):
        times = sim.time + 0.5 * dt * np.arange(2 * per_tick + 1)
        sim.set_seat_frequency(source.frequency_hz(times[0]))
        accel = sim.advance(source.kinematics(times)[2])
        if tick in by_time:
            assert_state_is(by_time[tick], sim, accel[-1])
