"""~/predict_comfort of a real occupant_node process over DDS: answers, live starts, refusals,
and its counts in /diagnostics."""

import math
import os
from pathlib import Path
import signal
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from helpers.graph import newest_values, stamp_s
from helpers.node_process import NodeProcess
from seat_occupant_msgs.msg import OccupantState
from seat_occupant_msgs.srv import PredictComfort
from seat_occupant_sim.model import load_config_file
from seat_occupant_sim.prediction import predict_comfort
from seat_occupant_sim.ros.node_options import NODE_OPTIONS
from seat_occupant_sim.ros.prediction_service import STOP_TIMEOUT_S
from test_node_kernels import mapped_libraries, numba_mapped

RATE = 100.0
SERVICE = '/occupant_node/predict_comfort'


def request(seat, rate=RATE, from_live=False, weighting='', count=None):
    seat = np.asarray(seat, dtype=float)
    req = PredictComfort.Request()
    req.sample_rate_hz = float(rate)
    req.candidate_count = count if count is not None else (seat.shape[0] if seat.ndim == 2
                                                           else 1)
    req.seat_acceleration = seat.ravel().tolist()
    req.weighting = weighting
    req.from_live_state = from_live
    return req


def sine(f_hz, amplitude, seconds):
    t = np.arange(round(seconds * RATE) + 1) / RATE
    return -amplitude * np.sin(2 * math.pi * f_hz * t)


@pytest.fixture(scope='module')
def node(tmp_path_factory):
    with NodeProcess(tmp_path_factory.mktemp('prediction')) as process:
        yield process


def test_candidates_are_answered_as_the_core_predicts_them(node, probe):
    seats = np.stack([sine(5.0, 9.80665, 10.0), sine(2.0, 0.5, 10.0)])
    response = probe.call(PredictComfort, SERVICE, request(seats), timeout=60)
    assert response.success, response.message
    expected = predict_comfort(seats, RATE, *load_config_file('config/occupant.yaml'))
    assert len(response.candidates) == 2
    assert response.duration_s == pytest.approx(10.0)
    assert response.analysis_rate_hz == pytest.approx(expected.analysis_rate_hz)
    assert response.start_time_s == 0.0 and 0.0 < response.compute_time_s < 30.0
    for msg, core in zip(response.candidates, expected.candidates):
        np.testing.assert_allclose(msg.peak_ratio, core.peak_ratio, rtol=1e-9)
        np.testing.assert_allclose(msg.rms_ratio, core.rms_ratio, rtol=1e-9)
        for location in ('seat', 'head', 'torso'):
            comfort = getattr(msg, location)
            assert comfort.location == location and comfort.weighting == 'Wk'
            assert comfort.a_w == pytest.approx(core.comfort[location].a_w, rel=1e-9)
            assert comfort.comfort == core.comfort[location].comfort_text
    assert node.alive()


def test_live_state_is_the_running_occupants(node, probe):
    still = np.zeros(201)                        # 2 s of a still seat
    rest = probe.call(PredictComfort, SERVICE, request(still), timeout=60)
    live = probe.call(PredictComfort, SERVICE, request(still, from_live=True), timeout=60)
    assert rest.success and live.success, (rest.message, live.message)
    assert live.start_time_s > 0.0
    # the live occupant rides the node's 5 Hz, 1 g sinusoid: it is still moving as the seat stops
    assert live.candidates[0].head.a_w > 20 * rest.candidates[0].head.a_w


@pytest.mark.parametrize('req, reason', [
    (request(np.zeros(0), count=0), 'no candidate'),
    (request(np.zeros(1001), count=3), 'equal length'),
    (request(np.r_[np.zeros(10), math.nan, np.zeros(90)]), 'not finite'),
    (request(np.zeros(101), rate=1e7), 'sample rate'),
    (request(np.zeros(101), rate=0.0), 'sample rate'),
    (request(np.zeros(100_000)), 'must cover'),
    (request(np.zeros((100, 1001))), 'budget'),
    (request(np.zeros(101), weighting='Wx'), 'weighting'),
])
def test_bad_requests_are_refused_and_the_node_goes_on(node, probe, req, reason):
    states = probe.listen(OccupantState, '/occupant/state')
    response = probe.call(PredictComfort, SERVICE, req, timeout=60)
    assert not response.success and reason in response.message, response.message
    assert not response.candidates
    probe.wait_for(lambda: len(states) > 5, 30, 'states after the refusal')
    assert node.alive()


def test_stepping_goes_on_during_a_burst_of_requests(node, probe):
    """States keep coming while 16-candidate predictions run: in the node's own stamps, no gap
    between two states comes near the compute time the node reports for one prediction, as
    it would if a prediction held the model's lock. (The node's overruns and period error
    during a burst are measured in benchmarks/bench_predict.py: on a shared VM they are not a
    pass/fail matter.)"""
    states = probe.listen(OccupantState, '/occupant/state')
    probe.wait_for(lambda: len(states) > 20, 30, 'states')
    burst = request(np.tile(sine(4.0, 2.0, 10.0), (16, 1)))
    client = probe.node.create_client(PredictComfort, SERVICE)
    probe.wait_for(client.service_is_ready, 30, 'service')
    start_s = time.time()                   # the node stamps its states on this clock
    futures = [client.call_async(burst) for _ in range(2)]
    probe.wait_for(lambda: all(f.done() for f in futures), 180, 'the burst')
    responses = [f.result() for f in futures]
    assert all(r.success for r in responses), [r.message for r in responses]
    one_prediction = min(r.compute_time_s for r in responses)
    probe.wait_for(lambda: stamp_s(states[-1]) > start_s + 2 * one_prediction, 60,
                   'states stamped after the burst')
    during = [stamp_s(m) for m in states if start_s <= stamp_s(m) <= start_s + 2 * one_prediction]
    assert len(during) > 10
    assert np.diff(during).max() < 0.5 * one_prediction, (np.diff(during).max(), one_prediction)
    assert node.alive()


def test_diagnostics_count_requests_refusals_and_the_last_compute_time(node, probe):
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    probe.wait_for(lambda: diagnostics, 30, 'diagnostics')
    before = newest_values(diagnostics, 'prediction')
    answered = probe.call(PredictComfort, SERVICE, request(sine(3.0, 1.0, 2.0)), timeout=60)
    refused = probe.call(PredictComfort, SERVICE, request(np.zeros(101), weighting='Wx'),
                         timeout=60)
    assert answered.success and not refused.success
    count = len(diagnostics)
    probe.wait_for(lambda: len(diagnostics) > count, 30, 'a report after the requests')
    after = newest_values(diagnostics, 'prediction')
    for key, added in (('requests', 2), ('answered', 1), ('refused', 1), ('failed', 0)):
        assert int(after[key]) == int(before[key]) + added, (key, before, after)
    assert float(after['last_compute_time_s']) == pytest.approx(refused.compute_time_s,
                                                                rel=1e-3)
    assert 'weighting' in after['last_refusal']
    assert after['_level'] == DiagnosticStatus.OK


def worker_pids(node) -> list[int]:
    """The node's prediction worker: its child process that runs predict_comfort (the
    spawn context's resource tracker is a child too). A child is listed under the thread
    that started it (the executor's, not the main thread), so every thread is read."""
    tasks = Path(f'/proc/{node.process.pid}/task')
    pids = [int(p) for task in tasks.iterdir() for p in (task / 'children').read_text().split()]
    return [p for p in pids if 'resource_tracker' not in Path(f'/proc/{p}/cmdline').read_text()]


def test_predictions_run_in_a_worker_at_low_priority_and_numba_stays_out(node, probe):
    response = probe.call(PredictComfort, SERVICE, request(sine(3.0, 1.0, 2.0)), timeout=60)
    assert response.success, response.message
    [worker] = worker_pids(node)
    default_nice = next(o.option.default for o in NODE_OPTIONS
                        if o.option.name == 'prediction.nice')
    node_nice = os.getpriority(os.PRIO_PROCESS, node.process.pid)
    assert os.getpriority(os.PRIO_PROCESS, worker) == min(19, node_nice + default_nice)
    assert numba_mapped(worker), 'the worker runs the compiled kernel'
    assert not [p for p in mapped_libraries(worker) if '/rclpy/' in p], 'rclpy in the worker'
    assert numba_mapped(node.process.pid) == [], 'numba loaded into the node'


def test_a_worker_that_dies_fails_its_request_and_the_next_starts_a_new_one(node, probe):
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    assert probe.call(PredictComfort, SERVICE, request(sine(3.0, 1.0, 2.0)), timeout=60).success
    [worker] = worker_pids(node)
    client = probe.node.create_client(PredictComfort, SERVICE)
    probe.wait_for(client.service_is_ready, 30, 'service')
    running = client.call_async(request(np.tile(sine(4.0, 2.0, 10.0), (16, 1))))
    os.kill(worker, signal.SIGKILL)
    probe.wait_for(running.done, 60, 'the answer to the request the worker had')
    assert not running.result().success
    assert 'worker process ended' in running.result().message
    again = probe.call(PredictComfort, SERVICE, request(sine(3.0, 1.0, 2.0)), timeout=60)
    assert again.success, again.message
    assert worker_pids(node) != [worker]
    count = len(diagnostics)
    probe.wait_for(lambda: len(diagnostics) > count, 30, 'a report after the requests')
    values = newest_values(diagnostics, 'prediction')
    assert int(values['failed']) >= 1 and values['worker_running'] == 'True'
    assert int(values['worker_starts']) >= 2
    assert node.alive()


def test_a_warmed_up_node_has_its_worker_before_a_request_and_ends_it_on_stop(tmp_path, probe):
    states = probe.listen(OccupantState, '/warm/occupant/state')
    with NodeProcess(tmp_path, remap=('__ns:=/warm',), prediction__warm_up=True,
                     prediction__nice=5) as node:
        probe.wait_for(lambda: states, 60, 'a state')
        [worker] = worker_pids(node)               # started before the node stepped
        node_nice = os.getpriority(os.PRIO_PROCESS, node.process.pid)
        assert os.getpriority(os.PRIO_PROCESS, worker) == min(19, node_nice + 5)
        response = probe.call(PredictComfort, '/warm/occupant_node/predict_comfort',
                              request(sine(3.0, 1.0, 2.0)), timeout=60)
        assert response.success, response.message
        assert worker_pids(node) == [worker]
        assert node.stop(signal.SIGINT) == 0, node.output()
    assert _ended(worker)


def test_a_node_killed_outright_takes_its_worker_with_it(tmp_path, probe):
    states = probe.listen(OccupantState, '/killed/occupant/state')
    with NodeProcess(tmp_path, remap=('__ns:=/killed',), prediction__warm_up=True) as node:
        probe.wait_for(lambda: states, 60, 'a state')
        [worker] = worker_pids(node)
        node.process.kill()
        node.process.wait()
        probe.wait_for(lambda: _ended(worker), 20, 'the orphaned worker to end')


def _ended(pid: int) -> bool:
    """Gone, or a zombie nobody has reaped yet."""
    try:
        return Path(f'/proc/{pid}/stat').read_text().split(')')[1].split()[0] == 'Z'
    except FileNotFoundError:
        return True


def test_a_node_stops_on_time_even_when_its_worker_does_not_end(tmp_path, probe):
    states = probe.listen(OccupantState, '/stuck/occupant/state')
    with NodeProcess(tmp_path, remap=('__ns:=/stuck',), prediction__warm_up=True) as node:
        probe.wait_for(lambda: states, 60, 'a state')
        [worker] = worker_pids(node)
        os.kill(worker, signal.SIGSTOP)             # a worker that cannot end by itself
        started = time.monotonic()
        assert node.stop(signal.SIGINT) == 0, node.output()
        assert time.monotonic() - started < STOP_TIMEOUT_S + 10.0
        assert 'did not end' in node.output()
    assert _ended(worker)
