"""Benchmark of the model core: the paper's experiment against scipy's Radau, and stepping cost.

Prints figures, asserts nothing. The Radau run integrates the very equations of the fast path
(the compiled derivative, same friction law and forces) with tight tolerances over the same
spans the fast path's steady-state procedure ran (with the forces on, that includes the
forces-off run that fixes the settling time), and takes the ARs at the same instants.
This machine is shared and its speed drifts by up to 2x within minutes, so the fast path
is timed frequency by frequency (best of 3 of run_sweep's per-frequency work), right before
Radau runs the same frequency, and the speed-up is the ratio of the two totals: each pair
sees the same machine. Stepping
figures are best of 5. The kernel is also timed against a plain C loop of the same equations
(c_reference/rk4_loop.py, compiled here with the system's cc), the two runs alternating on
the same seat input and timed in the calling thread's CPU time, which leaves out the time
the machine gives to other processes: the ratio is of the code, not of the load.

    python benchmarks/bench_model.py [--freqs 1:30:1] [--rtol 1e-8]
"""

import argparse
import time

import numpy as np
from c_reference.rk4_loop import CLoop
from numba import njit
from scipy.integrate import solve_ivp

from seat_occupant_sim.cli.model_commands import parse_freqs
from seat_occupant_sim.model import Simulator, model_from_options, run_sweep
from seat_occupant_sim.model import kernels
from seat_occupant_sim.model.aot import sweep_kernels
from seat_occupant_sim.model.experiment import (G_STANDARD, MAX_SETTLE_S, STEADY_TOL,
                                                 measure_frequency, steady_response,
                                                 without_forces)
from seat_occupant_sim.model.forcing import PHASE_WRAP_BEATS, heart_rate_hz
from seat_occupant_sim.model.integrators import STATE_ROW, WORK_SHAPE
from seat_occupant_sim.model.packing import pack
from seat_occupant_sim.model.ratios import peak_ratio


@njit(cache=True)
def _rhs(t, x, omega, amplitude, heart_hz, q, anchor, w):
    w[STATE_ROW, :, 0] = x
    phase = (heart_hz * t) % PHASE_WRAP_BEATS
    pulse_0, pulse_1 = kernels.pulse_forces(q, phase, heart_hz)
    seat = np.full((1, 1), -amplitude * np.sin(omega * t))
    kernels.derivative_of(w, STATE_ROW, seat, 0, pulse_0, pulse_1, q, anchor, 0, 1)
    return w[0, :, 0].copy()


def _radau(params, f_hz, t_end, rtol):
    packed, w = pack(params), np.zeros(WORK_SHAPE + (1,))   # one lane
    args = (2 * np.pi * f_hz, G_STANDARD, heart_rate_hz(f_hz), packed.q, packed.anchor, w)
    solution = solve_ivp(_rhs, (0.0, t_end), np.zeros(12), method='Radau', rtol=rtol,
                         atol=rtol * 1e-3, args=args, dense_output=True)
    return solution, args


def radau_peak_ratios(params, integration, f_hz, rtol):
    """(peak ARs, s for the forced run, s for the whole procedure) by Radau, over the spans and
    at the instants the fast path used. With the forces on, the procedure includes the
    forces-off run that fixes the settling time (experiment.py), as the fast path's does."""
    fast = steady_response(params, integration, f_hz)
    t_window = fast.settle_cycles / f_hz + fast.dt * np.arange(1, fast.seat_acc.size + 1)
    twin_s = 0.0
    if params.heartbeat.enabled or params.diaphragm.enabled:
        start = time.perf_counter()
        _radau(without_forces(params), f_hz, fast.settle_cycles / f_hz, rtol)
        twin_s = time.perf_counter() - start
    start = time.perf_counter()
    solution, args = _radau(params, f_hz, t_window[-1], rtol)
    states = solution.sol(t_window)
    forced_s = time.perf_counter() - start
    acc = np.array([_rhs(t, states[:, i], *args)[6:] for i, t in enumerate(t_window)])
    return peak_ratio(acc + fast.seat_acc[:, None], fast.seat_acc), forced_s, forced_s + twin_s


def best_of(repeats: int, run) -> tuple[float, float]:
    """(best, median) wall time of run() over repeats; the best is the least disturbed by
    other load on the machine."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times), float(np.median(times))


def stepping_figures(params, integration, tick_sizes):
    """Best us per substep in one long call, and {n: us} in node-sized ticks of n steps."""
    sim = Simulator(params, integration)
    dt, steps = integration.dt, 100_000
    seat = -G_STANDARD * np.sin(2 * np.pi * 5.0 * 0.5 * dt * np.arange(2 * steps + 1))
    long_call = best_of(5, lambda: sim.advance(seat))[0] / steps * 1e6
    ticked = {}
    for n in tick_sizes:
        chunks = [seat[2 * n * k:2 * n * (k + 1) + 1] for k in range(steps // n)]
        ticked[n] = best_of(5, lambda: [sim.advance(c) for c in chunks])[0] / steps * 1e6
    return long_call, ticked


C_REPEATS = 30


def c_reference_figures(params, integration, steps=20_000, repeats=C_REPEATS):
    """(kernel us, C us per substep, best of ``repeats`` each in thread CPU time, largest
    acceleration difference relative to the largest acceleration) of Simulator.advance and
    the C loop on one seat input from rest."""
    sim = Simulator(params, integration)
    c_loop = CLoop(pack(params), integration.method, integration.dt)
    dt = integration.dt
    seat = -G_STANDARD * np.sin(2 * np.pi * 5.0 * 0.5 * dt * np.arange(2 * steps + 1))
    acc, states = np.zeros((steps, 6)), np.zeros((steps, 12))
    kernel_s, c_s = [], []
    for _ in range(repeats):
        sim.reset()
        c_loop.state[:] = 0.0
        start = time.thread_time()
        kernel_acc = sim.advance(seat)
        middle = time.thread_time()
        c_loop.advance(seat, 0.0, sim.heart_rate_hz, acc, states)
        kernel_s.append(middle - start)
        c_s.append(time.thread_time() - middle)
    difference = np.abs(kernel_acc - acc).max() / np.abs(acc).max()
    return min(kernel_s) / steps * 1e6, min(c_s) / steps * 1e6, difference


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--freqs', type=parse_freqs, default=parse_freqs('1:30:1'))
    parser.add_argument('--rtol', type=float, default=1e-8, help='Radau rtol (atol = 1e-3 rtol)')
    args = parser.parse_args()
    params, integration = model_from_options({})
    print(f'model {params.name}, friction {params.friction.model}, heart and diaphragm forces '
          f'on, {integration.method} dt = {integration.dt:g} s; {len(args.freqs)} frequencies')

    start = time.perf_counter()
    run_sweep(params, integration, [30.0])
    print(f'kernel load ({sweep_kernels().__name__}): {time.perf_counter() - start:.2f} s')
    fast = run_sweep(params, integration, args.freqs)
    fast2_s, _ = best_of(3, lambda: run_sweep(params, integration, args.freqs, workers=2))

    _radau(params, 30.0, 0.01, args.rtol)  # compile (or load) the Radau right-hand side first
    kernels = sweep_kernels()
    radau = np.zeros_like(fast.peak)
    forced_s = radau_s = fast_s = 0.0
    for i, f in enumerate(args.freqs):
        fast_f = best_of(3, lambda: measure_frequency(f, params, integration, 1.0, STEADY_TOL,
                                                      MAX_SETTLE_S, kernels))[0]
        radau[i], forced, whole = radau_peak_ratios(params, integration, f, args.rtol)
        forced_s, radau_s, fast_s = forced_s + forced, radau_s + whole, fast_s + fast_f
        print(f'  {f:5.1f} Hz: radau {whole:6.2f} s, fast path {fast_f * 1e3:5.1f} ms', flush=True)
    whole_sweep = best_of(3, lambda: run_sweep(params, integration, args.freqs))[0]
    print(f'fast path, one thread: {fast_s:.3f} s summed over the frequencies timed beside '
          f'Radau\'s (the whole sweep in one call: {whole_sweep:.3f} s now, best of 3); '
          f'{fast2_s:.3f} s on two workers; {fast.settle_time_s.sum():.0f} s of settling '
          'simulated')
    difference = np.abs(fast.peak / radau - 1)
    worst = np.unravel_index(difference.argmax(), difference.shape)
    print(f'solve_ivp Radau (rtol {args.rtol:g}, same equations and spans): {radau_s:.1f} s for '
          f'the whole procedure, {forced_s:.1f} s for the forced runs alone')
    print(f'speed-up, one thread each: {radau_s / fast_s:.0f}x ({forced_s / fast_s:.0f}x counting '
          'only Radau\'s forced runs)   target >= 300x')
    print(f'largest peak-AR difference: {100 * difference.max():.4f} % '
          f'({args.freqs[worst[0]]:g} Hz, body {worst[1]})   target <= 0.5 %')

    long_call, ticked = stepping_figures(params, integration, (5, 10, 50))
    print(f'RK4 substep: {long_call:.3f} us; faster than real time at dt = 1e-4 s: '
          f'{integration.dt * 1e6 / long_call:.0f}x   target >= 500x')
    for n_tick, us in ticked.items():
        print(f'  in node ticks of {n_tick:2d} steps (one Simulator.advance per tick): '
              f'{us:.3f} us per substep, {integration.dt * 1e6 / us:.0f}x real time')
    kernel_us, c_us, difference = c_reference_figures(params, integration)
    print(f'kernel vs C reference: {kernel_us / c_us:.2f} x ({kernel_us:.3f} vs {c_us:.3f} us '
          f'a substep, thread CPU time, best of {C_REPEATS} each); accelerations agree to '
          f'{difference:.1e} of their peak   target <= 1.1 x')
    python = Simulator(params, integration, backend='python')
    seat = np.zeros(2001)
    start = time.perf_counter()
    python.advance(seat)
    print(f'pure-Python reference: {(time.perf_counter() - start) / 1000 * 1e6:.1f} us per step')


if __name__ == '__main__':
    main()
