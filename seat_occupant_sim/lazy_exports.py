"""Package names that load their submodule on first use (PEP 562).

A package's __init__ lists which submodule defines each public name; importing the
package then costs nothing until a name is used, so a command that needs one submodule
does not pay for its siblings (scipy.signal for the comfort filters, the mcap reader and
writer for the bag package).
"""

from importlib import import_module


def lazy_exports(package: str, sources: dict[str, str]):
    """(__getattr__, __dir__, __all__) for ``package``, whose name -> submodule map is
    ``sources``."""
    names = sorted(sources)

    def __getattr__(name: str):
        if name not in sources:
            raise AttributeError(f'module {package!r} has no attribute {name!r}')
        module = import_module(package)
        value = getattr(import_module(f'{package}.{sources[name]}'), name)
        setattr(module, name, value)
        return value

    def __dir__() -> list[str]:
        return sorted({*vars(import_module(package)), *names})

    return __getattr__, __dir__, names
