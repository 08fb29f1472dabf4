"""The offline engine (the counterpart of ros/): seat samples -> model -> ratios and comfort ->
rows and a summary, for ``replay``, ``comfort``, the fleet and the tests. bag/ only reads and
writes files; the rules come from seat_occupant_sim.contract, as the node's do.

``rate_log(path, **options) -> dict`` is the stable entry point: the ``replay --json`` dict.
"""

from seat_occupant_sim.lazy_exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'ReplayOptions': 'replay', 'ReplaySummary': 'replay', 'run_replay': 'replay',
    'rate_log': 'rate', 'rate_samples': 'samples',
})
