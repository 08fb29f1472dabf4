"""The sweep's kernels compiled ahead of time (numba.pycc), so a sweep starts without numba.

Of the ~1.3 s that ``seat-occupant sweep --plot`` took with the JIT kernels cached, ~0.55 s
was numba's own start-up: its import, and the first call, which sets up its typing and
lowering registries (importing scipy.linalg to look for BLAS) before it loads the cached
machine code. ``make setup`` runs tools/build_aot_kernels.py, which (when the sources
changed) compiles the same two functions of kernels.py (``advance`` and
``settle_periodic``) for this machine's CPU into ``_kernels_aot`` next to this file and
records a hash of the sources they are built from. ``sweep_kernels()`` uses that module
while the hash matches and the JIT kernels otherwise (after an edit, until the next
``make setup``), so results never depend on which one ran. The AOT functions keep the
GIL: run_sweep gives them processes, not threads.
"""

import functools
import hashlib
import importlib
from pathlib import Path
from types import ModuleType

MODULE = '_kernels_aot'
HERE = Path(__file__).resolve().parent
HASH_FILE = HERE / f'{MODULE}.sha256'
SOURCES = ('kernels.py', 'packing.py', 'forcing.py', 'friction.py', 'integrators.py',
           'params.py', 'topology.py')
_W, _V = 'f8[:, ::1]', 'f8[::1]'
SIGNATURES = {
    'advance': f'b1({_W}, {_V}, f8, f8, f8, i8, {_V}, i8, {_W}, {_W})',
    'settle_periodic': (f'Tuple((i8, b1))({_W}, {_V}, {_V}, f8, f8, i8, {_V}, i8, '
                        f'{_W}, {_W}, {_V}, f8, i8, i8, i8)'),
}


def source_hash() -> str:
    """Hash of every source whose code or constants the compiled kernels contain."""
    digest = hashlib.sha256()
    for name in SOURCES:
        digest.update((HERE / name).read_bytes())
    return digest.hexdigest()


@functools.cache
def sweep_kernels() -> ModuleType:
    """The module whose ``advance`` and ``settle_periodic`` sweeps run: AOT if current."""
    if is_current():
        try:
            return importlib.import_module(f'{__package__}.{MODULE}')
        except ImportError:
            pass
    from seat_occupant_sim.model import kernels
    return kernels


def holds_gil(kernels: ModuleType) -> bool:
    """pycc's wrappers keep the GIL while they run; the JIT kernels are nogil."""
    return kernels.__name__ == f'{__package__}.{MODULE}'


def build() -> Path:
    """Compile the AOT module next to this file; returns its path."""
    from numba.pycc import CC

    from seat_occupant_sim.model import kernels
    cc = CC(MODULE)
    cc.output_dir = str(HERE)
    cc.target_cpu = 'host'  # built where it runs (make setup), like the JIT kernels
    cc.verbose = False
    # Exported: functions that call the JIT kernels, not the kernels' Python bodies. pycc
    # compiles an exported body with its default flags (Python's error model, a zero check
    # on every division: 12 % slower); a callee keeps its decorator's.
    advance, settle_periodic = kernels.advance, kernels.settle_periodic

    def call_advance(w, seat, phase0, heart_hz, dt, method, q, anchor, acc_out, disp_out):
        return advance(w, seat, phase0, heart_hz, dt, method, q, anchor, acc_out, disp_out)

    def call_settle_periodic(w, seat_cycle, seat_disp_cycle, heart_hz, dt, method, q, anchor,
                             acc_buf, disp_buf, head_prev, tol, hold, max_cycles, fixed_cycles):
        return settle_periodic(w, seat_cycle, seat_disp_cycle, heart_hz, dt, method, q, anchor,
                               acc_buf, disp_buf, head_prev, tol, hold, max_cycles, fixed_cycles)

    cc.export('advance', SIGNATURES['advance'])(call_advance)
    cc.export('settle_periodic', SIGNATURES['settle_periodic'])(call_settle_periodic)
    digest = source_hash()
    cc.compile()
    HASH_FILE.write_text(digest + '\n')
    return Path(cc.output_file)


def is_current() -> bool:
    """Whether the built module matches the sources (what make setup checks)."""
    try:
        return HASH_FILE.read_text().strip() == source_hash()
    except OSError:
        return False
