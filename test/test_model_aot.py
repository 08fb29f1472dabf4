"""The ahead-of-time kernels: built by make setup, equal to the JIT ones, not used stale."""

import importlib.util
import inspect
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from seat_occupant_sim.model import aot, kernels, model_from_options, Simulator
from seat_occupant_sim.model.experiment import run_sweep
from seat_occupant_sim.model.running_ratios import RunningRatios

FREQS = [1.0, 4.0, 9.0, 17.0, 30.0]
OTHER_OPTIONS = {'model.heartbeat.enabled': False, 'model.diaphragm.enabled': False,
                 'model.thorax_anchor': 'back', 'integration.method': 'rkgill'}


def test_make_setup_built_the_current_aot_module_with_every_export():
    assert aot.is_current(), 'run make setup (tools/build_aot_kernels.py)'
    assert aot.status() == 'aot'
    module = aot.sweep_kernels()
    for name in aot.EXPORTS:
        assert aot.kernel(name) is getattr(module, name), name


def test_the_hash_covers_the_kernels_and_the_modules_they_freeze_constants_from():
    names = {path.name for path in aot.sources()}
    assert {'kernels.py', 'ratio_kernels.py', 'packing.py', 'topology.py',
            'equations.py'} <= names
    assert 'experiment.py' not in names and 'aot.py' not in names


def test_each_export_has_a_caller_with_the_kernels_parameters():
    spec = importlib.util.spec_from_file_location(
        'build_aot_kernels', Path(__file__).parents[1] / 'tools' / 'build_aot_kernels.py')
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    assert set(tool.CALLERS) == set(aot.EXPORTS)
    for name, caller in tool.CALLERS.items():
        kernel = aot.jit_kernel(name).py_func
        assert (inspect.signature(caller).parameters.keys()
                == inspect.signature(kernel).parameters.keys()), name


@pytest.mark.parametrize('options', [{}, OTHER_OPTIONS])
def test_aot_and_jit_sweeps_agree(options):
    params, integration = model_from_options(options)
    compiled = run_sweep(params, integration, FREQS, kernels=aot.sweep_kernels())
    jit = run_sweep(params, integration, FREQS, kernels=kernels)
    for name in ('peak', 'fundamental', 'rms', 'settle_time_s'):
        assert np.allclose(getattr(compiled, name), getattr(jit, name), rtol=1e-12, atol=0), name


@pytest.mark.parametrize('options', [{}, OTHER_OPTIONS])
def test_the_node_stepping_kernel_agrees_with_the_jit_one(options):
    """Simulator ticks of varying length, as the node makes them, AOT against JIT."""
    params, integration = model_from_options(options)
    compiled, jit = (Simulator(params, integration, backend=b) for b in ('numba', 'jit'))
    assert compiled._kernel is aot.kernel('advance')
    rng = np.random.default_rng(1)
    for n in rng.integers(1, 60, size=40):
        seat = 9.8 * np.sin(2 * np.pi * 5.0 * (compiled.time + 0.5e-4 * np.arange(2 * n + 1)))
        a, b = compiled.advance(seat), jit.advance(seat)
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
        assert np.allclose(compiled.displacement, jit.displacement, rtol=1e-12, atol=1e-18)


def ran_inside(call, repeats: int = 5) -> int:
    """How many of ``repeats`` calls another thread ran Python in the middle half of: none
    while the call keeps the GIL (that thread cannot take it before the call returns)."""
    seen, stop = [], threading.Event()

    def count():
        while not stop.wait(0.001):
            seen.append(time.perf_counter())
    counter = threading.Thread(target=count)
    counter.start()
    inside = 0
    try:
        for _ in range(repeats):
            start = time.perf_counter()
            call()
            end = time.perf_counter()
            quarter = (end - start) / 4
            inside += any(start + quarter < t < end - quarter for t in seen)
    finally:
        stop.set()
        counter.join()
    return inside


def test_the_aot_kernels_let_the_gil_go_while_they_compute():
    """As the JIT kernels do (nogil): then the replay's comfort thread runs beside the model.
    A call that keeps the GIL lets the counter in none of them."""
    sosfilt = aot.kernel('sosfilt')
    sos = np.array([[0.5, 0.3, 0.1, 1.0, -0.2, 0.05]] * 4)
    x = np.random.default_rng(0).standard_normal((1_000_000, 3))
    out, zi = np.empty_like(x), np.zeros((4, 2, 3))
    assert ran_inside(lambda: sosfilt(sos, x, zi, out)) >= 1
    params, integration = model_from_options({})
    sim = Simulator(params, integration, backend='numba')
    assert sim._kernel is aot.kernel('advance')
    seat = np.zeros(2 * 200_000 + 1)
    assert ran_inside(lambda: sim.advance(seat)) >= 1


KERNELS = ('push_tick', 'push_ticks', 'first_in_window')


def test_the_ratio_accumulation_kernels_agree_with_the_jit_ones():
    """push_tick on a strided seat slice (as the node passes it), push_ticks (the offline
    samplers') and first_in_window."""
    rows, channels = 8, 7
    results = []
    for push, pushes, first in ((aot.kernel(name) for name in KERNELS),
                                (aot.jit_kernel(name) for name in KERNELS)):
        t_end, n = np.arange(rows) * 0.01, np.zeros(rows, dtype=np.int64)
        peak, sumsq = np.zeros((rows, channels)), np.zeros((rows, channels))
        local = np.random.default_rng(3)
        lo = 0
        for hi in range(rows - 1):
            seat = local.normal(size=21)[2::2]
            body = local.normal(size=(10, channels - 1))
            lo = push(t_end, n, peak, sumsq, lo, hi, 0.01 * (hi + 1), seat, body, 0.035)
        window_peak, window_sumsq = np.empty((3, channels)), np.empty((3, channels))
        window_n = np.empty(3, dtype=np.int64)
        bounds = np.array([0, 4, 5, 12])
        lo = pushes(t_end, n, peak, sumsq, lo, rows - 4, 0.01 * np.arange(5, 8),
                    bounds, local.normal(size=12), local.normal(size=(12, channels - 1)),
                    0.035, window_peak, window_sumsq, window_n)
        results.append((lo, first(t_end, 0, rows - 1, 0.02), peak, sumsq, n, window_peak,
                        window_sumsq, window_n))
    (lo_a, first_a, *arrays_a), (lo_j, first_j, *arrays_j) = results
    assert (lo_a, first_a) == (lo_j, first_j)
    for a, j in zip(arrays_a, arrays_j):
        assert np.array_equal(a, j)


def test_the_filter_kernels_agree_with_the_jit_ones():
    """sosfilt (comfort weighting, exponential running RMS), window_sums (linear running RMS)
    and first_order (seat integrator)."""
    from seat_occupant_sim.comfort import design_sos
    rng = np.random.default_rng(4)
    sos, x = design_sos('Wk', 10000.0), rng.normal(size=(300, 3))
    u, z0 = rng.normal(size=101), complex(0.1, -0.2)
    outputs = []
    for get in (aot.kernel, aot.jit_kernel):
        zi, out = np.zeros((sos.shape[0], 2, 3)), np.empty((300, 3))
        get('sosfilt')(sos, x[:, :], zi, out)
        modes = np.empty(101, dtype=complex)
        last = get('first_order')(complex(1e-4, 2e-5), complex(-3e-5, 1e-6),
                                  complex(0.999, 0.01), u[::1], z0, modes)
        squares, ring, total = x ** 2, np.ones((7, 3)), np.full(3, 7.0)
        means = np.empty((300, 3), order='F')
        get('window_sums')(squares, ring, 5, total, means)
        outputs.append((out, zi, modes, np.array([last]), means, ring, total))
    for a, j in zip(*outputs):
        assert np.allclose(a, j, rtol=1e-12, atol=0)


def test_running_ratios_use_the_aot_kernels():
    ratios = RunningRatios(1.0)
    assert ratios._push_tick is aot.kernel('push_tick')


def test_forked_workers_give_the_single_worker_result():
    params, integration = model_from_options({})
    one = run_sweep(params, integration, FREQS, workers=1)
    two = run_sweep(params, integration, FREQS, workers=2)
    assert np.array_equal(one.peak, two.peak) and np.array_equal(one.phase_deg, two.phase_deg)


@pytest.fixture
def fresh_choice():
    """aot decides again (and again after the test)."""
    aot._compiled.cache_clear()
    yield
    aot._compiled.cache_clear()


def test_a_stale_module_is_not_used(tmp_path, monkeypatch, fresh_choice):
    stale = tmp_path / 'hash'
    stale.write_text('0' * 64 + '\n')
    monkeypatch.setattr(aot, 'HASH_FILE', stale)
    assert aot.sweep_kernels() is kernels
    assert aot.kernel('push_tick') is aot.jit_kernel('push_tick')
    assert aot.status().startswith('jit (AOT module stale')


def test_a_missing_module_and_the_environment_switch_fall_back_to_jit(tmp_path, monkeypatch,
                                                                      fresh_choice):
    monkeypatch.setattr(aot, 'HASH_FILE', tmp_path / 'absent')
    assert aot.status().startswith('jit (no AOT module built')
    aot._compiled.cache_clear()
    monkeypatch.undo()
    monkeypatch.setenv(aot.FORCE_JIT_ENV, 'jit')
    assert aot.kernel('advance') is kernels.advance
    assert 'SEAT_OCCUPANT_SIM_KERNELS=jit' in aot.status()
