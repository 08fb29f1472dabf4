"""occupant_node with the shipped YAML, in its own process, over real DDS."""

import math
import os
import signal

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from std_srvs.srv import Trigger

from helpers.graph import assert_published_at, diagnostic_values, newest_values
from helpers.node_process import NodeProcess
from helpers.state_replay import batch_seat_comfort
from seat_occupant_msgs.msg import AccelerationRatios, OccupantState, RideComfort
from seat_occupant_sim.model import load_config_file, run_sweep
from seat_occupant_sim.ros.node_options import NODE_OPTIONS

MODEL_WINDOW_S = 3.0


def finite_state(msg) -> bool:
    values = [msg.sim_time, msg.seat_displacement, msg.seat_velocity, msg.seat_acceleration,
              *msg.displacement, *msg.velocity, *msg.acceleration, *msg.relative_displacement]
    return all(math.isfinite(v) for v in values)


def test_state_at_the_configured_rate_with_finite_values(tmp_path, probe):
    states = probe.listen(OccupantState, 'occupant/state')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path) as node:
        probe.wait_for(lambda: len(states) > 20, 60, 'first states')
        first = len(states)
        probe.wait_for(lambda: len(states) > first + 1
                       and states[-1].sim_time - states[first].sim_time > MODEL_WINDOW_S,
                       120, f'{MODEL_WINDOW_S} s of model time')
        window = states[first:]
        reports = len(diagnostics)
        probe.wait_for(lambda: len(diagnostics) > reports, 30, 'diagnostics after the window')
        skipped = float(newest_values(diagnostics, 'stepping')['skipped_model_time_s'])
        assert node.alive(), node.output()
    # the rate in the node's own stamps (helpers.graph.assert_published_at), not arrivals
    assert_published_at(window, 1 / 200.0)
    assert all(finite_state(m) for m in states)
    stamps = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in states])
    assert np.all(np.diff(stamps) > 0), 'stamps must increase'
    sim_times = np.array([m.sim_time for m in states])
    # stamps advance with model time, and by the backlog a stalled machine dropped (the node
    # counts it): the offset between them only grows, by what the node reports as skipped
    offset = stamps - sim_times
    assert np.all(np.diff(offset) > -1e-6), 'stamps advance with model time'
    assert offset[-1] - offset[0] <= skipped + 1e-6, (offset[-1] - offset[0], skipped)
    last = states[-1]
    assert np.allclose(np.array(last.displacement) - last.seat_displacement,
                       last.relative_displacement)


def test_running_head_ratio_settles_on_the_sweep_value_at_5_hz(tmp_path, probe):
    params, integration = load_config_file('config/occupant.yaml')
    expected = run_sweep(params, integration, [5.0], g=1.0, ratio='peak').ratios[0]
    states = probe.listen(OccupantState, 'occupant/state')
    ratios = probe.listen(AccelerationRatios, 'occupant/acceleration_ratios')
    with NodeProcess(tmp_path):
        probe.wait_for(lambda: states and states[-1].sim_time > 8.0, 60, '8 s of model time')
        probe.wait_for(lambda: len(ratios) > 2, 10, 'ratios')
    latest = ratios[-1]
    assert latest.window_s == pytest.approx(2.0)
    assert latest.definition and latest.sample_count > 0
    assert latest.peak[0] == pytest.approx(expected[0], rel=0.01)
    assert np.allclose(latest.peak, expected, rtol=0.01), (list(latest.peak), list(expected))


def test_ride_comfort_and_diagnostics_are_published(tmp_path, probe):
    comfort = probe.listen(RideComfort, 'occupant/ride_comfort')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path):
        probe.wait_for(lambda: len({m.location for m in comfort}) == 3 and len(diagnostics) >= 3,
                       60, 'comfort for three locations and diagnostics')
    locations = {m.location: m for m in comfort}
    assert set(locations) == {'seat', 'head', 'torso'}
    seat = locations['seat']
    assert seat.weighting == 'Wk' and seat.a_w > 0 and seat.duration_s > 0
    assert all(math.isfinite(getattr(seat, f)) for f in ('a_w', 'mtvv', 'vdv', 'crest_factor'))
    stepping = newest_values(diagnostics, 'stepping')
    # the achieved rate is a wall-clock figure (benchmarks/ measure it); the configured rate
    # is held in the node's own stamps by test_state_at_the_configured_rate_with_finite_values
    assert math.isfinite(float(stepping['achieved_rate_hz']))
    assert 'period_error_p99_ms' in stepping and 'overruns_total' in stepping
    model = newest_values(diagnostics, 'model')
    assert model['finite'] == 'True'


def test_reset_service_restarts_model_time(tmp_path, probe):
    states = probe.listen(OccupantState, 'occupant/state')
    with NodeProcess(tmp_path):
        probe.wait_for(lambda: states and states[-1].sim_time > 2.0, 60, '2 s of model time')
        response = probe.call(Trigger, '/occupant_node/reset', Trigger.Request())
        assert response.success
        count = len(states)
        # states from before the reset may still be in the listener's queue (DDS orders
        # each topic, not the service reply against it): wait for the restarted model's
        probe.wait_for(lambda: any(m.sim_time < 1.0 for m in states[count:]), 20,
                       'a state from the restarted model')
        restarted = next(i for i, m in enumerate(states) if i >= count and m.sim_time < 1.0)
        probe.wait_for(lambda: len(states) > restarted + 10, 20, 'states after the restart')
    after = [m.sim_time for m in states[restarted:restarted + 10]]
    assert after == sorted(after) and after[-1] < 1.0, after


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_signal_ends_the_node_cleanly(tmp_path, probe, sig):
    states = probe.listen(OccupantState, 'occupant/state')
    with NodeProcess(tmp_path) as node:  # stopped even if no state comes
        probe.wait_for(lambda: len(states) > 10, 60, 'states')
        assert node.stop(sig) == 0, node.output()
        assert 'Traceback' not in node.output()


def test_every_node_parameter_is_declared_with_a_description(tmp_path, probe):
    from rcl_interfaces.srv import DescribeParameters
    with NodeProcess(tmp_path):
        names = [n.option.name for n in NODE_OPTIONS] + ['model.preset', 'integration.dt']
        request = DescribeParameters.Request(names=names)
        response = probe.call(DescribeParameters, '/occupant_node/describe_parameters', request)
    for descriptor in response.descriptors:
        assert descriptor.description, descriptor.name
    numeric = [d for d in response.descriptors if d.type in (2, 3)]  # integer, double
    assert all(d.floating_point_range or d.integer_range for d in numeric), \
        [d.name for d in numeric if not (d.floating_point_range or d.integer_range)]


def test_live_seat_comfort_equals_batch_evaluation_of_the_same_signal(tmp_path, probe):
    comfort = probe.listen(RideComfort, 'occupant/ride_comfort')
    with NodeProcess(tmp_path):
        probe.wait_for(lambda: any(m.location == 'seat' and m.duration_s > 3.0 for m in comfort),
                       60, '3 s of seat comfort figures')
    live = next(m for m in comfort if m.location == 'seat' and m.duration_s > 3.0)
    batch = batch_seat_comfort(live.duration_s)
    for name in ('a_w', 'vdv', 'mtvv', 'crest_factor'):
        assert getattr(live, name) == pytest.approx(getattr(batch, name), rel=1e-6), name
    assert live.comfort == ' / '.join(batch.comfort)


def test_a_diverging_model_is_reported_reset_and_the_node_goes_on(tmp_path, probe):
    """dt = 4 ms is past RK4's stability limit for the back (3 dampers: c/m ~ 1600 1/s), and
    past karnopp's: it takes allow_unstable."""
    states = probe.listen(OccupantState, 'occupant/state')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path, integration__dt=0.004, integration__allow_unstable=True) as node:
        probe.wait_for(lambda: any(diagnostic_values(d, 'model')['divergence_resets'] != '0'
                                   for d in diagnostics), 60, 'a divergence reset')
        count = len(states)
        probe.wait_for(lambda: len(states) > count + 20, 20, 'states after the reset')
        assert node.alive()
    assert 'went non-finite' in node.output()
    status = next(diagnostic_values(d, 'model') for d in reversed(diagnostics))
    assert status['_level'] == DiagnosticStatus.ERROR
    assert all(finite_state(m) for m in states)


def test_realtime_priority_goes_to_the_stepping_thread_alone_and_diagnostics_say_so(tmp_path,
                                                                                   probe):
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path, stepping__realtime_priority=10) as node:
        probe.wait_for(lambda: diagnostics, 60, 'diagnostics')
        tasks = os.listdir(f'/proc/{node.process.pid}/task')
        fifo = [t for t in tasks if os.sched_getscheduler(int(t)) == os.SCHED_FIFO]
        output = node.output()
    stepping = newest_values(diagnostics, 'stepping')
    if stepping['scheduling'] == 'SCHED_FIFO 10':
        assert len(fifo) == 1 and len(tasks) > 5, 'only the stepping thread'
        assert stepping['_level'] == DiagnosticStatus.OK
        assert 'stepping thread under SCHED_FIFO 10' in output
    else:                                   # e.g. a container without CAP_SYS_NICE
        assert fifo == [] and 'refused' in stepping['scheduling']
        assert stepping['_level'] == DiagnosticStatus.WARN
        assert 'realtime priority refused' in stepping['_message']
