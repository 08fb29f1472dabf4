"""The compiled kernels built ahead of time (numba.pycc), so sweeps and the node run without numba.

numba's own start-up (its import, and the first call, which sets up its typing and lowering
registries before it loads cached machine code) is most of a short sweep's time, and in the
live node llvmlite and the compiler state behind JIT kernels are most of its memory
(docs/performance.md has the figures).

``make setup`` runs tools/build_aot_kernels.py, which (when the sources changed) compiles
every kernel listed in EXPORTS for this machine's CPU into ``_kernels_aot`` next to this
file (numba.pycc; docs/model.md says why it stays) and records a hash of the sources they
are built from (the kernels' modules and the package modules they import, followed
transitively). ``kernel(name)`` returns the AOT
function while the hash matches and the JIT kernel otherwise (after an edit, until the next
``make setup``), so results never depend on which one ran; ``status()`` says which, and why.
A new compiled kernel needs one line in EXPORTS: the node test that checks numba is never
imported fails until it has one. The AOT functions release the GIL as the JIT ones do
(BUILD_FLAGS), so threads run them side by side. SEAT_OCCUPANT_SIM_KERNELS=jit forces the
JIT kernels.
"""

import functools
import hashlib
import importlib
import os
from pathlib import Path
from types import ModuleType

from seat_occupant_sim.model.source_files import PACKAGE_ROOT, imported_sources

MODULE = '_kernels_aot'
HERE = Path(__file__).resolve().parent
HASH_FILE = HERE / f'{MODULE}.sha256'
FORCE_JIT_ENV = 'SEAT_OCCUPANT_SIM_KERNELS'
_W, _V, _M = 'f8[:, ::1]', 'f8[::1]', 'f8[:, :]'
#: numba compiler flags the build sets on every export (pycc has no option of its own for
#: them); part of the hash, so a module built without them is rebuilt.
BUILD_FLAGS = ('release_gil',)
#: name -> (module defining the JIT kernel of that name, pycc signature). Module names, not
#: imports: importing a kernel module imports numba, which the lean node never does.
EXPORTS = {
    'advance': ('seat_occupant_sim.model.kernels',
                f'b1({_W}, {_V}, f8, f8, f8, i8, {_V}, i8, {_W}, {_W})'),
    'settle_periodic': ('seat_occupant_sim.model.kernels',
                        f'Tuple((i8, b1))({_W}, {_V}, {_V}, f8, f8, i8, {_V}, i8, '
                        f'{_W}, {_W}, {_V}, f8, i8, i8, i8)'),
    'push_tick': ('seat_occupant_sim.model.ratio_kernels',
                  f'i8({_V}, i8[::1], {_W}, {_W}, i8, i8, f8, f8[:], {_M}, f8)'),
    'first_in_window': ('seat_occupant_sim.model.ratio_kernels', f'i8({_V}, i8, i8, f8)'),
    'push_ticks': ('seat_occupant_sim.model.ratio_kernels',
                   f'i8({_V}, i8[::1], {_W}, {_W}, i8, i8, {_V}, i8[::1], f8[:], {_M}, f8, '
                   f'{_W}, {_W}, i8[::1])'),
    'sosfilt': ('seat_occupant_sim.comfort.filter_kernels',
                f'void({_W}, {_M}, f8[:, :, ::1], {_W})'),
    'window_sums': ('seat_occupant_sim.comfort.filter_kernels',
                    f'void({_M}, {_W}, i8, {_V}, f8[::1, :])'),
    'first_order': ('seat_occupant_sim.seat_motion.integrator_kernels',
                    'c16(c16, c16, c16, f8[:], c16, c16[::1])'),
    'interp_grid': ('seat_occupant_sim.seat_motion.stream_kernels',
                    f'f8({_V}, {_V}, f8, f8, f8, f8[:])'),
}


def sources() -> list[Path]:
    """Every file the compiled kernels of EXPORTS are built from."""
    return imported_sources(module for module, _ in EXPORTS.values())


def source_hash() -> str:
    """Hash of the sources (names and contents) the built module is compiled from."""
    digest = hashlib.sha256(repr(BUILD_FLAGS).encode())
    for path in sources():
        digest.update(path.relative_to(PACKAGE_ROOT).as_posix().encode() + b'\0')
        digest.update(path.read_bytes())
    return digest.hexdigest()


def is_current() -> bool:
    """Whether the built module matches the sources (what make setup checks)."""
    try:
        return HASH_FILE.read_text().strip() == source_hash()
    except OSError:
        return False


@functools.cache
def _compiled() -> tuple[ModuleType | None, str]:
    """(the AOT module or None, what runs and why)."""
    if os.environ.get(FORCE_JIT_ENV, '').lower() == 'jit':
        return None, f'jit ({FORCE_JIT_ENV}=jit)'
    if not HASH_FILE.exists():
        return None, 'jit (no AOT module built: run make setup)'
    if not is_current():
        return None, 'jit (AOT module stale, sources changed: run make setup)'
    try:
        return importlib.import_module(f'{__package__}.{MODULE}'), 'aot'
    except ImportError as error:
        return None, f'jit (AOT module failed to load: {error})'


def status() -> str:
    """'aot' when the AOT kernels run, else 'jit (why)'."""
    return _compiled()[1]


def jit_kernel(name: str):
    """numba's JIT kernel ``name`` (imports numba)."""
    return getattr(importlib.import_module(EXPORTS[name][0]), name)


def kernel(name: str):
    """Kernel ``name`` of EXPORTS: the AOT function if the module is current, else the JIT one."""
    module = _compiled()[0]
    return getattr(module, name) if module is not None else jit_kernel(name)


def sweep_kernels() -> ModuleType:
    """The module whose ``advance`` and ``settle_periodic`` sweeps run: AOT if current."""
    module = _compiled()[0]
    if module is not None:
        return module
    from seat_occupant_sim.model import kernels
    return kernels
