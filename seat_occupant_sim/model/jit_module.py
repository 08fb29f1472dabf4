"""Compile the functions of a plain-Python module with numba, calling each other compiled; and
keep numba's disk cache of the package's kernels honest about what they contain.

Why the first: the equations (equations.py) stay importable without numba (the reference and
the lean node never load it), while the kernels need them compiled. numba resolves a
function's globals when it compiles it, so each copy made here looks its callees up in a
namespace where they are numba dispatchers too.

Why the second: numba reuses a cached kernel while the file that defines it is unchanged, but
a kernel contains the code of the functions it inlines from other files (the equations), so an
edit there would leave the old model running. The package's kernels are cached with a stamp
of every package file they import, followed transitively (imported_sources).
"""

import functools
import hashlib
from pathlib import Path
from types import FunctionType, ModuleType, SimpleNamespace

from numba import njit
from numba.core import caching

from seat_occupant_sim.model.source_files import PACKAGE_ROOT, imported_sources


def compile_functions(module: ModuleType, inlined: bool | tuple[str, ...] = (),
                      **options) -> SimpleNamespace:
    """numba dispatchers (``njit(**options)``) of every function defined in ``module``; those
    named in ``inlined`` (all with True) are inlined into their callers (``inline='always'``)."""
    namespace = dict(vars(module))
    names = [name for name, value in vars(module).items()
             if isinstance(value, FunctionType) and value.__module__ == module.__name__]
    for name in names:
        inline = 'always' if inlined is True or name in inlined else 'never'
        namespace[name] = njit(inline=inline, **options)(_copy(namespace[name], namespace))
    return SimpleNamespace(**{name: namespace[name] for name in names})


def with_globals(function: FunctionType, **names) -> FunctionType:
    """A copy of ``function`` that finds ``names`` among its globals: one source compiled once
    per callee, each copy's callee a constant the compiler inlines, where a callee chosen at
    run time (a branch, or a function passed in) would stay a call in the inner loop."""
    return _copy(function, {**function.__globals__, **names})


def _copy(function: FunctionType, namespace: dict) -> FunctionType:
    """``function`` looking its globals up in ``namespace``."""
    copy = FunctionType(function.__code__, namespace, function.__name__, function.__defaults__,
                        function.__closure__)
    copy.__qualname__ = function.__qualname__
    copy.__doc__ = function.__doc__
    return copy


@functools.cache
def _imports_stamp(py_file: str) -> str:
    """Hash of the package files the module in ``py_file`` imports, itself included."""
    module = Path(py_file).resolve().relative_to(PACKAGE_ROOT.parent).with_suffix('')
    digest = hashlib.sha256()
    for path in imported_sources(['.'.join(module.parts)]):
        digest.update(path.read_bytes())
    return digest.hexdigest()


class _StampedWithImports:
    """A numba cache locator whose stamp also covers the files the kernel's module imports
    (only for the package's modules; others fall through to numba's locators)."""

    @classmethod
    def from_function(cls, py_func, py_file):
        if not Path(py_file).resolve().is_relative_to(PACKAGE_ROOT):
            return None
        return super().from_function(py_func, py_file)

    def get_source_stamp(self):
        return super().get_source_stamp(), _imports_stamp(self._py_file)


class _UserProvidedStamped(_StampedWithImports, caching.UserProvidedCacheLocator):
    """NUMBA_CACHE_DIR, stamped with the imports."""


class _InTreeStamped(_StampedWithImports, caching.InTreeCacheLocator):
    """__pycache__ next to the module, stamped with the imports."""


if _UserProvidedStamped not in caching.CacheImpl._locator_classes:
    caching.CacheImpl._locator_classes[:0] = [_UserProvidedStamped, _InTreeStamped]
