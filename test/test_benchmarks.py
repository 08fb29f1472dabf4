"""Every benchmark script runs to its end at its smallest size and prints its figures.

Benchmarks print figures and assert nothing, so nothing else notices when one rots (one
crashed for a release on a text value in /diagnostics). Each script here runs with the
smallest arguments that still take every code path it measures; the test asserts only that
it completes and that each line of figures it exists to print is there, never a figure's
value (timings belong to the benchmarks, not to a test's verdict).
"""

import re
import subprocess
import sys
from pathlib import Path

import pytest

from helpers.processes import ros_env

BENCHMARKS = Path(__file__).resolve().parents[1] / 'benchmarks'
NUMBER = r'[-+]?\d+(?:\.\d+)?'

# script -> (smallest arguments, {tmp}: a folder of the test's own; figure lines it prints)
SMALLEST = {
    'bench_model.py': (['--freqs', '5', '--rtol', '1e-4'], [
        rf'speed-up, one thread each: {NUMBER}x',
        rf'largest peak-AR difference: {NUMBER} %',
        rf'RK4 substep: {NUMBER} us',
        rf'kernel vs C reference: {NUMBER} x',
        rf'pure-Python reference: {NUMBER} us per step']),
    'bench_node.py': (['--seconds', '1', '--rates', '200'], [
        rf'^\s+200(\s+{NUMBER}){{13}}$']),
    'bench_node_memory.py': (['--runs', '1', '--settle', '0.5'], [
        rf'median: first state {NUMBER} s \({NUMBER} s CPU\), VmRSS {NUMBER} MB',
        rf'its prediction worker {NUMBER} MB']),
    'bench_replay.py': (['--minutes', '0.1', '--drive-minutes', '0.2', '--record-seconds', '2'], [
        rf'summary only, long log .* the replay costs {NUMBER}x the model',
        rf'with --out, long log .* the replay costs {NUMBER}x the model',
        rf'with --out, long log .* in-run .* wall {NUMBER}x, main-thread CPU {NUMBER}x',
        rf'long drive log: .* the replay costs {NUMBER}x the model',
        r'recorder: .* dropped \d+']),
    'bench_report.py': (['--minutes', '0.2'], [
        rf'report --html: {NUMBER} s wall .* page {NUMBER} MB',
        rf'report --html --png: {NUMBER} s wall']),
    'bench_fleet.py': (['--logs', '2', '--minutes', '0.05', '--dir', '{tmp}'], [
        rf'1 worker\(s\): .* {NUMBER} logs/s',
        rf'2 worker\(s\): .* {NUMBER} logs/s',
        rf'fleet per core / one replay: {NUMBER} / {NUMBER} logs/s = {NUMBER}x',
        rf'2 workers / 1 worker: {NUMBER}x']),
    'bench_predict.py': (['--calls', '1', '--batch-calls', '1', '--seconds', '2'], [
        rf'core,  1 x 10 s at 100 Hz: best\s+{NUMBER} ms',
        rf'over DDS, 1 candidate .* round trip p50\s+{NUMBER}.* round-trip p99 = {NUMBER} x a '
        r'plain 10 s advance',
        rf'burst\s+:\s+\d+ requests of 32, achieved\s+{NUMBER} Hz, overruns\s+\d+']),
    'stall_reference.py': (['200', '100', '0.5'], [r'^\d+ \d+$']),
    'bench_recorder_restart.py': (['--runs', '1'], [
        rf'median: next split file {NUMBER} s after the kill, node not recording {NUMBER} s']),
    'bench_wake_cost.py': (['--ticks', '16'], [
        rf'sleep 20.0 ms:\s+{NUMBER} us',
        rf'busy wait 5.0 ms:\s+{NUMBER} us',
        rf'wake-up of 8 ticks after a sleep of its period:\s+{NUMBER} us']),
    'bench_topic_input.py': (['--samples', '50', '--runs', '1'], [
        rf'seat at the sensor: {NUMBER} us a sample',
        rf'seat at \(1.5, 0.4, 0.3\) m: {NUMBER} us a sample']),
}


def test_every_benchmark_has_a_smallest_size():
    """A new script in benchmarks/ is run here too."""
    assert sorted(p.name for p in BENCHMARKS.glob('*.py')) == sorted(SMALLEST)


@pytest.mark.parametrize('script', sorted(SMALLEST))
def test_benchmark_completes_and_prints_its_figures(script, tmp_path):
    args, figures = SMALLEST[script]
    args = [a.replace('{tmp}', str(tmp_path / 'work')) for a in args]
    done = subprocess.run([sys.executable, str(BENCHMARKS / script), *args], cwd=tmp_path,
                          env=ros_env(), capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    for figure in figures:
        assert re.search(figure, done.stdout, re.MULTILINE), (figure, done.stdout[-3000:])
