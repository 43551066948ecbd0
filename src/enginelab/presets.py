"""The shipped engine presets: an assembly of :mod:`enginelab.assemblies` with its parameter set.

``preset("si-2l")`` returns a :class:`Preset`: the System, its parameters (from the bundled YAML
file, which states source, licence and whether the numbers are illustrative) and that metadata.
:func:`names` and :func:`describe` list the presets without building them (nor importing JAX).
"""

from __future__ import annotations

import dataclasses
import math
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING

from .errors import ParameterError, Problem, unknown_choice
from .io import load_yaml

if TYPE_CHECKING:
    from .system import System, SystemParams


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
    idle_point: dict[str, float] | None  # pedal released, light load; None without idle control


@dataclasses.dataclass(frozen=True)
class _Entry:
    build: str  # the function of :mod:`enginelab.assemblies`
    data_file: str | None
    metadata: dict
    signals: dict[str, str]
    operating_point: dict[str, float]
    fuel: str = "gasoline"
    idle_point: dict[str, float] | None = None
    has_dynamometer: bool = False  # ``build(on_dynamometer=True)`` puts it on a test bench
    options: dict = dataclasses.field(default_factory=dict)  # further arguments of ``build``

    def system(self, on_dynamometer: bool = False) -> System:
        from . import assemblies

        return getattr(assemblies, self.build)(**self.options, **({"on_dynamometer": True} if on_dynamometer else {}))


_PUBLISHED = {"source": "Crossley & Cook (1991), IEE Control 91, pp. 921-925; coefficients as published "
                        "(cubic throttle term -0.00063)", "illustrative": False,
              "licence": "published coefficients, cited as facts"}
_ENTRIES = {
    "crossley-cook": _Entry(
        "crossley_cook_engine", None, _PUBLISHED,
        signals={"speed": "crankshaft.speed_rad_s", "torque": "torque.torque_nm", "air_flow": "ports.mass_flow_kg_s",
                 "fuel_flow": "torque.fuel_flow_kg_s", "manifold_pressure": "manifold.pressure_pa"},
        operating_point={"throttle.angle_rad": math.radians(8.97), "crankshaft.load_torque_nm": 25.0}),
    "si-2l": _Entry(
        "si_engine", "si-2l.yaml", {},
        signals={"speed": "crankshaft.speed_rad_s", "torque": "combustion.torque_nm",
                 "air_flow": "air.air_flow_kg_s", "fuel_flow": "film.cylinder_fuel_flow_kg_s",
                 "manifold_pressure": "manifold.pressure_pa"},
        operating_point={"idle.pedal_angle_rad": math.radians(15.0), "crankshaft.load_torque_nm": 40.0,
                         "injectors.battery_voltage_v": 14.0, "ecu.coolant_temperature_k": 363.0},
        idle_point={"idle.pedal_angle_rad": math.radians(7.0), "crankshaft.load_torque_nm": 5.0,
                    "injectors.battery_voltage_v": 14.0, "ecu.coolant_temperature_k": 363.0},
        has_dynamometer=True),
    "si-2l-egr": _Entry(
        "si_engine", "si-2l.yaml",
        {"description": "si-2l with an adiabatic intake manifold and a cooled EGR valve from the exhaust; "
                        "the fresh-air share of the charge burns and the ECU meters for it.",
         "source": "si-2l's illustrative parameters; the EGR valve's and the manifold's extra numbers are "
                   "illustrative defaults; not measured data."},
        signals={"speed": "crankshaft.speed_rad_s", "torque": "combustion.torque_nm",
                 "air_flow": "dilution.fresh_air_flow_kg_s", "fuel_flow": "film.cylinder_fuel_flow_kg_s",
                 "manifold_pressure": "manifold.pressure_pa"},
        operating_point={"idle.pedal_angle_rad": math.radians(15.0), "crankshaft.load_torque_nm": 40.0,
                         "injectors.battery_voltage_v": 14.0, "ecu.coolant_temperature_k": 363.0,
                         "egr.command_frac": 0.3},
        has_dynamometer=True, options={"egr": True}),
    "cng-4hf1": _Entry(
        "cng_engine", "cng-4hf1.yaml", {},
        signals={"speed": "crankshaft.speed_rad_s", "torque": "combustion.torque_nm",
                 "air_flow": "backflow.trapped_air_kg_s", "fuel_flow": "gas_injectors.gas_flow_kg_s",
                 "manifold_pressure": "manifold.pressure_pa"},
        operating_point={"idle.pedal_angle_rad": math.radians(20.0), "crankshaft.load_torque_nm": 120.0},
        fuel="natural_gas",
        idle_point={"idle.pedal_angle_rad": math.radians(7.0), "crankshaft.load_torque_nm": 10.0},
        has_dynamometer=True),
    "idle-4": _Entry(
        "idle_engine", "idle-4.yaml", {},
        signals={"speed": "crankshaft.speed_rad_s", "torque": "combustion.torque_nm",
                 "air_flow": "air.air_flow_kg_s", "fuel_flow": "film.cylinder_fuel_flow_kg_s",
                 "manifold_pressure": "manifold.pressure_pa"},
        operating_point={"idle.pedal_angle_rad": 0.0, "crankshaft.load_torque_nm": 10.0,
                         "injectors.battery_voltage_v": 14.0},
        idle_point={"idle.pedal_angle_rad": 0.0, "crankshaft.load_torque_nm": 10.0,
                    "injectors.battery_voltage_v": 14.0}),
    "turbo-diesel-bf6m1015": _Entry(
        "turbo_diesel", "turbo-diesel-bf6m1015.yaml", {},
        signals={"speed": "crankshaft.speed_rad_s", "torque": "combustion.torque_nm",
                 "air_flow": "air.air_flow_kg_s", "fuel_flow": "fueling.fuel_flow_kg_s",
                 "manifold_pressure": "intake.pressure_pa"},
        operating_point={"fueling.pedal_frac": 0.6, "crankshaft.load_torque_nm": 600.0},
        fuel="diesel", has_dynamometer=True),
}


def names() -> list[str]:
    return list(_ENTRIES)


@cache
def _preset_file(file: str) -> dict:
    return load_yaml(resources.files("enginelab").joinpath(f"data/presets/{file}").read_text())


def describe(name: str) -> dict:
    """A preset's provenance (source, citation, licence, whether illustrative) without building it."""
    if name not in _ENTRIES:
        raise ParameterError(unknown_choice("preset", name, names()))
    entry = _ENTRIES[name]
    if entry.data_file is None:
        return dict(entry.metadata)
    data = _preset_file(entry.data_file)
    return {**{k: v for k, v in data.items() if k != "parameters"}, **entry.metadata, "name": name}


#: properties of the fuel, which every component of a preset takes from the fuel table
#: (``data/fuels.yaml``) unless the preset's file states another value with its source
FUEL_PROPERTIES = ("stoichiometric_afr_ratio", "lower_heating_value_j_kg")


def _fuel_parameters(system: System, fuel_name: str) -> dict[str, dict[str, float]]:
    from .physics.fuels import fuel

    properties = fuel(fuel_name)
    values = {name: {field: getattr(properties, field) for field in FUEL_PROPERTIES
                     if field in component.Params.field_names()} for name, component in system.components.items()}
    return {name: fields for name, fields in values.items() if fields}


def preset(name: str) -> Preset:
    """The named engine with its shipped parameters; unknown names raise ParameterError."""
    if name not in _ENTRIES:
        raise ParameterError(unknown_choice("preset", name, names()))
    entry = _ENTRIES[name]
    system = entry.system()
    params = system.params_from_dict(_fuel_parameters(system, entry.fuel))
    if entry.data_file is not None:
        params = system.params_from_dict(_preset_file(entry.data_file)["parameters"], base=params)
    metadata = describe(name)
    return Preset(name, system, params, metadata, dict(entry.signals), dict(entry.operating_point), entry.fuel,
                  entry.idle_point)


def parameters(name: str) -> list[dict]:
    """Every parameter of the named preset: its dotted key, the preset's value, its SI unit, the
    component's default, its bounds, what it means and where the value comes from (the preset's
    file, the fuel table, or the component's default)."""
    from .params import Params, bounds_text
    from .units import unit_of

    chosen = preset(name)
    entry = _ENTRIES[name]
    from_file = _preset_file(entry.data_file)["parameters"] if entry.data_file else {}
    from_fuel = _fuel_parameters(chosen.system, chosen.fuel)
    rows = []

    def walk(path: str, values: Params, defaults: Params, given: dict, fuel: dict):
        for field in dataclasses.fields(values):
            key, value = f"{path}.{field.name}", getattr(values, field.name)
            if isinstance(value, Params):
                walk(key, value, getattr(defaults, field.name), given.get(field.name, {}), {})
                continue
            origin = ("the preset's file" if field.name in given else
                      "the fuel table" if field.name in fuel else "the component's default")
            rows.append({"parameter": key, "value": value, "unit": unit_of(field.name),
                         "default": getattr(defaults, field.name), "meaning": field.metadata["doc"],
                         "allowed": bounds_text(field.metadata).removeprefix("must be "), "origin": origin})
    for component, values in chosen.params.items():
        walk(component, values, type(values)(), from_file.get(component, {}), from_fuel.get(component, {}))
    return rows


def on_dynamometer(chosen: Preset, speed_rad_s: float) -> Preset:
    """The same engine on a test bench: a dynamometer holds ``speed_rad_s`` in place of the
    crankshaft and its load (input ``dynamometer.set_speed_rad_s``)."""
    entry = _ENTRIES[chosen.name]
    if not entry.has_dynamometer:
        raise ParameterError(Problem("preset", chosen.name, "has no dynamometer variant"))
    system = entry.system(on_dynamometer=True)
    params = {**{k: v for k, v in chosen.params.items() if k in system.components},
              "dynamometer": system.default_params()["dynamometer"]}
    point = {**{k: v for k, v in chosen.operating_point.items() if k in system.inputs},
             "dynamometer.set_speed_rad_s": float(speed_rad_s)}
    signals = {**chosen.signals, "speed": "dynamometer.speed_rad_s"}
    return dataclasses.replace(chosen, system=system, params=params, signals=signals, operating_point=point,
                               idle_point=None)
