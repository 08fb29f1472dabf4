"""The node runs the ahead-of-time kernels, without numba, and gives the JIT kernels' states.

Fails when a compiled kernel the node calls has no export in aot.EXPORTS: numba is then
imported (and llvmlite's library mapped) although the AOT module is current. Also fails
when the node imports scipy.signal again (its filters are compiled kernels too).
"""

from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from helpers.graph import newest_values
from helpers.node_process import NodeProcess
from seat_occupant_msgs.msg import OccupantState
from seat_occupant_sim.model import aot, load_config_file, Simulator
from seat_occupant_sim.model.forcing import heart_rate_hz, PHASE_WRAP_BEATS
from seat_occupant_sim.model.simulator import SimState
from seat_occupant_sim.seat_motion import Sinusoid

COMPARED_STATES = 40


def mapped_libraries(pid: int) -> set[str]:
    """Paths of the files mapped into process ``pid``."""
    lines = Path(f'/proc/{pid}/maps').read_text().splitlines()
    return {line.split(maxsplit=5)[5] for line in lines if len(line.split(maxsplit=5)) == 6}


def numba_mapped(pid: int) -> list[str]:
    return sorted(p for p in mapped_libraries(pid) if '/numba/' in p or '/llvmlite/' in p)


def scipy_signal_mapped(pid: int) -> list[str]:
    return sorted(p for p in mapped_libraries(pid) if '/scipy/signal/' in p)


def replay_with_jit(states: list) -> None:
    """From the first state heard (ticks before it may go unheard while discovery runs),
    the node's ticks again (their lengths from sim_time) with the JIT kernel: states equal."""
    params, integration = load_config_file('config/occupant.yaml')
    dt, first = integration.dt, states[0]
    source = Sinusoid(5.0, 1.0)                  # config/occupant.yaml's excitation
    relative_velocity = np.array(first.velocity) - first.seat_velocity
    relative_acceleration = np.array(first.acceleration) - first.seat_acceleration
    phase = heart_rate_hz(5.0) * first.sim_time % PHASE_WRAP_BEATS
    sim = Simulator(params, integration, backend='jit')
    sim.restore(SimState(first.sim_time, (*first.relative_displacement, *relative_velocity),
                         tuple(relative_acceleration), phase, 5.0))
    for msg in states[1:]:
        n = round((msg.sim_time - sim.time) / dt)
        times = sim.time + 0.5 * dt * np.arange(2 * n + 1)
        accel = sim.advance(source.kinematics(times)[2])
        assert msg.sim_time == pytest.approx(sim.time, abs=1e-9)
        for live, offline in ((msg.acceleration, accel[-1]),
                              (msg.relative_displacement, sim.displacement)):
            scale = np.abs(offline).max()
            assert np.allclose(live, offline, rtol=1e-12, atol=1e-12 * scale), msg.sim_time


def test_the_node_runs_the_aot_kernels_without_numba_and_matches_jit(tmp_path, probe):
    assert aot.status() == 'aot', 'run make setup'
    states = probe.listen(OccupantState, 'occupant/state')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path) as node:
        probe.wait_for(lambda: len(states) > COMPARED_STATES and diagnostics, 60,
                       'states and diagnostics')
        mapped = numba_mapped(node.process.pid)
        signal_mapped = scipy_signal_mapped(node.process.pid)
        assert node.alive(), node.output()
    assert mapped == [], f'numba imported although the AOT module is current: {mapped[:3]}'
    assert signal_mapped == [], f'scipy.signal imported (~70 MB): {signal_mapped[:3]}'
    model = newest_values(diagnostics, 'model')
    assert model['kernels'] == 'aot' and model['_level'] == DiagnosticStatus.OK
    replay_with_jit(states[:COMPARED_STATES])


def test_forced_jit_kernels_are_reported_and_load_numba(tmp_path, probe):
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    with NodeProcess(tmp_path, env={aot.FORCE_JIT_ENV: 'jit'}) as node:
        probe.wait_for(lambda: diagnostics, 60, 'diagnostics')
        mapped = numba_mapped(node.process.pid)
        output = node.output()
    model = newest_values(diagnostics, 'model')
    assert model['kernels'].startswith('jit') and model['_level'] == DiagnosticStatus.WARN
    assert any('/llvmlite/' in p for p in mapped)
    assert 'compiled kernels: jit' in output
