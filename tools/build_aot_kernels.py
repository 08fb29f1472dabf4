"""Build the ahead-of-time kernels (seat_occupant_sim/model/aot.py) if stale, with numba.pycc.

Each kernel of aot.EXPORTS is exported through a caller below rather than as itself: pycc
compiles an exported body with its own default flags (Python's error model: a zero check on
every division, 12 % slower), while a function it calls keeps its decorator's. The callers are
written out (a table of plain functions), one per export; a test checks they match EXPORTS.

The exports release the GIL while they run, as the JIT kernels do (``nogil=True``): pycc has
no option for it, so its compiler is given flags with aot.BUILD_FLAGS (numba's own
``release_gil``) set. Then
another thread runs Python, or a kernel of its own, while one steps the model (the replay
rates comfort beside the model; a sweep's frequencies run on threads).
"""

import sys
import warnings
from pathlib import Path

from seat_occupant_sim.comfort import filter_kernels
from seat_occupant_sim.model import aot, kernels, ratio_kernels
from seat_occupant_sim.seat_motion import integrator_kernels, stream_kernels


def advance(w, seat, phase0, heart_hz, dt, method, q, anchor, acc_out, disp_out):
    return kernels.advance(w, seat, phase0, heart_hz, dt, method, q, anchor, acc_out, disp_out)


def settle_periodic(w, seat_cycle, seat_disp_cycle, heart_hz, dt, method, q, anchor, acc_buf,
                    disp_buf, head_prev, tol, hold, max_cycles, fixed_cycles):
    return kernels.settle_periodic(w, seat_cycle, seat_disp_cycle, heart_hz, dt, method, q,
                                   anchor, acc_buf, disp_buf, head_prev, tol, hold, max_cycles,
                                   fixed_cycles)


def push_tick(t_end, n, peak, sumsq, lo, hi, tick_end, seat, body, window_s):
    return ratio_kernels.push_tick(t_end, n, peak, sumsq, lo, hi, tick_end, seat, body,
                                   window_s)


def first_in_window(t_end, lo, hi, window_s):
    return ratio_kernels.first_in_window(t_end, lo, hi, window_s)


def push_ticks(t_end, n, peak, sumsq, lo, hi, tick_ends, bounds, seat, body, window_s,
               window_peak, window_sumsq, window_n):
    return ratio_kernels.push_ticks(t_end, n, peak, sumsq, lo, hi, tick_ends, bounds, seat,
                                    body, window_s, window_peak, window_sumsq, window_n)


def sosfilt(sos, x, zi, out):
    return filter_kernels.sosfilt(sos, x, zi, out)


def window_sums(squares, ring, count, total, out):
    return filter_kernels.window_sums(squares, ring, count, total, out)


def first_order(b0, b1, pole_step, u, state, out):
    return integrator_kernels.first_order(b0, b1, pole_step, u, state, out)


def interp_grid(t, a, k0, per, dt, out):
    return stream_kernels.interp_grid(t, a, k0, per, dt, out)


CALLERS = {function.__name__: function for function in (
    advance, settle_periodic, push_tick, first_in_window, push_ticks, sosfilt, window_sums,
    first_order, interp_grid)}


def _with_build_flags(flags_class):
    """numba's compiler flags with aot.BUILD_FLAGS set (release_gil: the wrappers pycc emits
    then let the GIL go around the compiled call, like the wrappers of nogil JIT kernels)."""
    class BuildFlags(flags_class):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            for flag in aot.BUILD_FLAGS:
                setattr(self, flag, True)
    return BuildFlags


def build() -> Path:
    """Compile the AOT module next to aot.py; returns its path."""
    from numba.pycc import CC, compiler
    compiler.Flags = _with_build_flags(compiler.Flags)
    cc = CC(aot.MODULE)
    cc.output_dir = str(aot.HERE)
    cc.target_cpu = 'host'  # built where it runs (make setup), like the JIT kernels
    cc.verbose = False
    for name, (_, signature) in aot.EXPORTS.items():
        cc.export(name, signature)(CALLERS[name])
    digest = aot.source_hash()
    cc.compile()
    aot.HASH_FILE.write_text(digest + '\n')
    return Path(cc.output_file)


if __name__ == '__main__':
    if not aot.is_current():
        warnings.simplefilter('ignore')  # pycc's pending-deprecation notice
        path = build()
        print(f'built {path.name} ({", ".join(aot.EXPORTS)}) from '
              f'{", ".join(p.name for p in aot.sources())}', file=sys.stderr)
