"""The ahead-of-time sweep kernels: built by make setup, equal to the JIT ones, not used stale."""

import numpy as np
import pytest

from seat_occupant_sim.model import aot, kernels, model_from_options
from seat_occupant_sim.model.experiment import run_sweep

FREQS = [1.0, 4.0, 9.0, 17.0, 30.0]


def test_make_setup_built_the_current_aot_module():
    assert aot.is_current(), 'run make setup (tools/build_aot_kernels.py)'
    assert aot.holds_gil(aot.sweep_kernels())


@pytest.mark.parametrize('options', [{}, {'model.heartbeat.enabled': False,
                                          'model.diaphragm.enabled': False,
                                          'model.thorax_anchor': 'back',
                                          'integration.method': 'rkgill'}])
def test_aot_and_jit_sweeps_agree(options):
    params, integration = model_from_options(options)
    compiled = run_sweep(params, integration, FREQS, kernels=aot.sweep_kernels())
    jit = run_sweep(params, integration, FREQS, kernels=kernels)
    for name in ('peak', 'fundamental', 'rms', 'settle_time_s'):
        assert np.allclose(getattr(compiled, name), getattr(jit, name), rtol=1e-12, atol=0), name


def test_forked_workers_give_the_single_worker_result():
    params, integration = model_from_options({})
    one = run_sweep(params, integration, FREQS, workers=1)
    two = run_sweep(params, integration, FREQS, workers=2)
    assert np.array_equal(one.peak, two.peak) and np.array_equal(one.phase_deg, two.phase_deg)


def test_a_stale_module_is_not_used(tmp_path, monkeypatch):
    stale = tmp_path / 'hash'
    stale.write_text('0' * 64 + '\n')
    monkeypatch.setattr(aot, 'HASH_FILE', stale)
    aot.sweep_kernels.cache_clear()
    try:
        assert aot.sweep_kernels() is kernels
    finally:
        aot.sweep_kernels.cache_clear()
