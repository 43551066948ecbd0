"""enginelab: physics-based simulation of engines, powertrains and vehicles.

``import enginelab as el`` gives the names a user needs (:data:`__all__`): ``el.Simulation``,
``el.System``, ``el.Component``, ``el.Result``, ``el.Params``, ``el.presets.load``,
``el.drive_cycles.load``, ``el.trim``, ``el.linearize``, ``el.periodic_steady_state``, ``el.cycles``,
``el.cylinder_cycle``, ``el.units`` and the errors. Each is imported when it is first used, so that importing enginelab
stays fast (the command line's help and listings load no JAX).

Importing enginelab switches JAX to float64 (``jax_enable_x64``): every model computes in
double precision, on the CPU unless JAX finds an accelerator. It also turns on JAX's persistent
compilation cache in the user's cache folder (see :mod:`enginelab.cache`), so that a model compiled
once is not compiled again in the next process. Neither imports JAX: JAX picks both settings up
when a model first needs it.
"""

from importlib import import_module

from .cache import configure_jax

configure_jax()

__version__ = "0.1.0"

#: public name -> (the module below enginelab that defines it, its attribute there; None: the module)
_PUBLIC = {
    "Simulation": ("core.simulation", "Simulation"),
    "System": ("core.system", "System"),
    "Component": ("core.component", "Component"),
    "Result": ("core.results", "Result"),
    "Params": ("params", "Params"),
    "param": ("params", "param"),
    "trim": ("analysis.operating_point", "trim"),
    "linearize": ("analysis.operating_point", "linearize"),
    "periodic_steady_state": ("core.periodic", "periodic_steady_state"),
    "presets": ("presets", None),
    "drive_cycles": ("scenarios.drive_cycles", None),
    "cycles": ("analysis.cycles", None),
    "cylinder_cycle": ("components.cylinder_cycle", None),
    "units": ("units", None),
    "ParameterError": ("errors", "ParameterError"),
    "SimulationError": ("errors", "SimulationError"),
    "WiringError": ("errors", "WiringError"),
}
__all__ = [*_PUBLIC, "configure_jax", "__version__"]


def __getattr__(name: str):
    if name not in _PUBLIC:
        from .errors import unknown_choice

        raise AttributeError(f"module 'enginelab' has no attribute {name!r}; "
                             + unknown_choice("name", name, __all__).allowed)
    module, attribute = _PUBLIC[name]
    value = import_module(f"{__name__}.{module}")
    value = value if attribute is None else getattr(value, attribute)
    globals()[name] = value  # the next lookup finds it directly
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
