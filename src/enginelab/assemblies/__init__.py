"""Engines assembled from components: the Systems behind the presets, one module per family.

Each function returns a :class:`~enginelab.core.system.System` with its components wired by name; the
shipped parameter sets that go with them are in ``data/presets`` (:mod:`enginelab.presets`).
:func:`on_dynamometer` puts any of them on a test bench.
"""

from .crossley_cook import crossley_cook_engine
from .diesel import turbo_diesel
from .shaft import SPEED, on_dynamometer
from .spark_ignition import cng_engine, idle_engine, si_engine
from .vehicle import automated_manual_vehicle, automatic_vehicle

__all__ = ["SPEED", "automated_manual_vehicle", "automatic_vehicle", "cng_engine", "crossley_cook_engine",
           "idle_engine", "on_dynamometer", "si_engine", "turbo_diesel"]
