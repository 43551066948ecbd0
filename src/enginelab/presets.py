"""Explicit assemblies of components into engines, and their shipped parameter sets.

``preset("si-2l")`` returns a :class:`Preset`: the System, its parameters (from the bundled YAML
file, which states source, licence and whether the numbers are illustrative) and that metadata.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from functools import cache
from importlib import resources

import yaml

from .components import crossley_cook as cc
from .components.crankshaft import Crankshaft
from .components.cylinders import Cylinders
from .components.dynamometer import Dynamometer
from .components.manifold import IsothermalManifold
from .components.throttle import Throttle
from .errors import ParameterError, unknown_choice
from .system import System, SystemParams


def crossley_cook_engine() -> System:
    """Crossley & Cook's (1991) throttle-to-crankshaft SI engine (published coefficients).

    External inputs: ``throttle.angle_rad`` and ``crankshaft.load_torque_nm``.
    """
    return System(
        [cc.Throttle("throttle"), cc.Manifold("manifold"), cc.PortFlow("ports"), cc.Induction("induction"),
         cc.Torque("torque"), Crankshaft("crankshaft")],
        connections={
            "throttle.manifold_pressure_pa": "manifold.pressure_pa",
            "manifold.inflow_kg_s": "throttle.mass_flow_kg_s",
            "manifold.outflow_kg_s": "ports.mass_flow_kg_s",
            "ports.speed_rad_s": "crankshaft.speed_rad_s",
            "ports.manifold_pressure_pa": "manifold.pressure_pa",
            "induction.speed_rad_s": "crankshaft.speed_rad_s",
            "induction.mass_flow_kg_s": "ports.mass_flow_kg_s",
            "torque.charge_kg": "induction.charge_kg",
            "torque.speed_rad_s": "crankshaft.speed_rad_s",
            "torque.air_flow_kg_s": "ports.mass_flow_kg_s",
            "crankshaft.engine_torque_nm": "torque.torque_nm",
        },
        inputs=["throttle.angle_rad", "crankshaft.load_torque_nm"],
        name="crossley-cook")


def si_engine(on_dynamometer: bool = False) -> System:
    """Mean-value SI engine: orifice throttle, isothermal manifold, speed-density cylinders and a
    crankshaft (inputs ``throttle.angle_rad``, ``crankshaft.load_torque_nm``), or, with
    ``on_dynamometer``, a dynamometer that imposes the speed (input ``dynamometer.set_speed_rad_s``)."""
    speed_source = "dynamometer.speed_rad_s" if on_dynamometer else "crankshaft.speed_rad_s"
    shaft = Dynamometer("dynamometer") if on_dynamometer else Crankshaft("crankshaft")
    connections = {
        "throttle.manifold_pressure_pa": "manifold.pressure_pa",
        "throttle.manifold_temperature_k": "manifold.temperature_k",
        "manifold.inflow_kg_s": "throttle.mass_flow_kg_s",
        "manifold.outflow_kg_s": "cylinders.air_flow_kg_s",
        "cylinders.speed_rad_s": speed_source,
        "cylinders.manifold_pressure_pa": "manifold.pressure_pa",
        "cylinders.manifold_temperature_k": "manifold.temperature_k",
    }
    if on_dynamometer:
        inputs = ["throttle.angle_rad", "dynamometer.set_speed_rad_s"]
    else:
        connections["crankshaft.engine_torque_nm"] = "cylinders.torque_nm"
        inputs = ["throttle.angle_rad", "crankshaft.load_torque_nm"]
    return System([Throttle("throttle"), IsothermalManifold("manifold"), Cylinders("cylinders"), shaft],
                  connections=connections, inputs=inputs, name="si-engine")


@dataclasses.dataclass(frozen=True)
class Preset:
    """An engine ready to run: its system, parameters, provenance, the signals that report its
    key figures and a default operating point (external input values)."""

    name: str
    system: System
    params: SystemParams
    metadata: dict
    signals: dict[str, str]
    operating_point: dict[str, float]
    fuel: str


@dataclasses.dataclass(frozen=True)
class _Entry:
    build: Callable[[], System]
    data_file: str | None
    metadata: dict
    signals: dict[str, str]
    operating_point: dict[str, float]
    fuel: str = "gasoline"


_PUBLISHED = {"source": "Crossley & Cook (1991), IEE Control 91, pp. 921-925; coefficients as published "
                        "(cubic throttle term -0.00063)", "illustrative": False,
              "licence": "published coefficients, cited as facts"}
_ENTRIES = {
    "crossley-cook": _Entry(
        crossley_cook_engine, None, _PUBLISHED,
        signals={"speed": "crankshaft.speed_rad_s", "torque": "torque.torque_nm", "air_flow": "ports.mass_flow_kg_s",
                 "fuel_flow": "torque.fuel_flow_kg_s", "manifold_pressure": "manifold.pressure_pa"},
        operating_point={"throttle.angle_rad": math.radians(8.97), "crankshaft.load_torque_nm": 25.0}),
    "si-2l": _Entry(
        si_engine, "si-2l.yaml", {},
        signals={"speed": "crankshaft.speed_rad_s", "torque": "cylinders.torque_nm",
                 "air_flow": "cylinders.air_flow_kg_s", "fuel_flow": "cylinders.fuel_flow_kg_s",
                 "manifold_pressure": "manifold.pressure_pa"},
        operating_point={"throttle.angle_rad": math.radians(15.0), "crankshaft.load_torque_nm": 40.0}),
}


def names() -> list[str]:
    return list(_ENTRIES)


@cache
def _preset_file(file: str) -> dict:
    return yaml.safe_load(resources.files("enginelab").joinpath(f"data/presets/{file}").read_text())


def preset(name: str) -> Preset:
    """The named engine with its shipped parameters; unknown names raise ParameterError."""
    if name not in _ENTRIES:
        raise ParameterError(unknown_choice("preset", name, names()))
    entry = _ENTRIES[name]
    system = entry.build()
    if entry.data_file is None:
        params, metadata = system.default_params(), dict(entry.metadata)
    else:
        data = _preset_file(entry.data_file)
        params = system.params_from_dict(data["parameters"])
        metadata = {k: v for k, v in data.items() if k != "parameters"}
    return Preset(name, system, params, metadata, dict(entry.signals), dict(entry.operating_point), entry.fuel)
