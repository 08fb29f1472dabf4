"""The node runs the ahead-of-time kernels, without numba, and gives the JIT kernels' states.

Fails when a compiled kernel the node calls has no export in aot.EXPORTS: numba is then
imported (and llvmlite's library mapped) although the AOT module is current. Also fails
when the node imports scipy.signal again (its filters are compiled kernels too).
"""

from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from helpers.graph import newest_values
from helpers.node_process import NodeProcess
from helpers.state_replay import assert_states_follow_the_model
from seat_occupant_msgs.msg import OccupantState
from seat_occupant_sim.model import aot

COMPARED_STATES = 40


def mapped_libraries(pid: int) -> set[str]:
    """Paths of the files mapped into process ``pid``."""
    lines = Path(f'/proc/{pid}/maps').read_text().splitlines()
    return {line.split(maxsplit=5)[5] for line in lines if len(line.split(maxsplit=5)) == 6}


def numba_mapped(pid: int) -> list[str]:
    return sorted(p for p in mapped_libraries(pid) if '/numba/' in p or '/llvmlite/' in p)


def scipy_signal_mapped(pid: int) -> list[str]:
    return sorted(p for p in mapped_libraries(pid) if '/scipy/signal/' in p)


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
    assert_states_follow_the_model(states[:COMPARED_STATES], backend='jit')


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
