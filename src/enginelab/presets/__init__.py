"""The shipped presets: one registry of every bundled parameter set with the model it builds.

:func:`registry` lists every preset of every kind (:data:`FOLDERS`: engines in ``data/presets``,
vehicles in ``data/vehicles``, crank-angle cylinders in ``data/cylinders``, free pistons in
``data/free_pistons``) from its file alone, without building it (nor importing JAX): its name and
kind, what it builds, its file, its default scenario, its description and whether its numbers are
illustrative; each file states its source and licence (:func:`describe`). A name is unique within
its kind, and :func:`load` resolves it in the kind asked, an engine unless told: a mean-value
engine and its crank-angle cylinder share a name (``load("si-2l")``, ``load("si-2l",
kind="cylinder")``). ``load`` returns an engine or a vehicle as a :class:`Preset` (the System,
its parameters and that metadata), a cylinder as a
:class:`~enginelab.presets.cylinders.CylinderPreset`, a free piston as a
:class:`~enginelab.presets.free_pistons.FreePistonPreset`.
"""

from __future__ import annotations

import dataclasses
import inspect
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING

from ..errors import ParameterError, Problem, unknown_choice, unknown_key
from ..io import load_yaml

if TYPE_CHECKING:
    from ..core.system import System, SystemParams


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
    #: the names every preset gives the same user input (``pedal_angle_rad``, ``load_torque_nm``, …)
    #: -> this model's dotted input
    inputs: dict[str, str] = dataclasses.field(default_factory=dict)


#: what a preset's file says besides its provenance
_KEYS = ("assembly", "options", "fuel", "signals", "inputs", "operating_point", "idle_point", "extends",
         "engine_preset", "parameters", "premixed", "firing_order", "conditions")


#: kind of preset -> its folder in the package
FOLDERS = {"engine": "data/presets", "vehicle": "data/vehicles", "cylinder": "data/cylinders",
           "free-piston": "data/free_pistons"}
#: what a preset of a kind whose files name no assembly builds (the type of its ``model``)
MODELS = {"cylinder": "CylinderModel", "free-piston": "FreePistonModel"}
#: the free piston's default scenario: the run from the air start (``enginelab free-piston run``)
FREE_PISTON_SCENARIO = "from the air start until it settles: its standard running (ME-240 §3.4)"


@cache
def _preset_file(file: str, kind: str = "engine") -> dict:
    return load_yaml(resources.files("enginelab").joinpath(f"{FOLDERS[kind]}/{file}").read_text())


@cache
def _files(kind: str = "engine") -> dict[str, str]:
    """Preset name -> its file in the kind's folder."""
    if kind not in FOLDERS:
        raise ParameterError(unknown_choice("kind", kind, list(FOLDERS)))
    folder = resources.files("enginelab").joinpath(FOLDERS[kind])
    return {_preset_file(entry.name, kind)["name"]: entry.name
            for entry in sorted(folder.iterdir(), key=lambda e: e.name) if entry.name.endswith(".yaml")}


def names(kind: str = "engine") -> list[str]:
    return list(_files(kind))


def _data(name: str, kind: str = "engine") -> dict:
    """The file of ``name`` among the presets of ``kind``; an unknown name raises ParameterError
    with the names there are, and the kinds that have a preset of that name."""
    if name not in _files(kind):
        problem = unknown_choice("vehicle" if kind == "vehicle" else "preset", name, names(kind))
        elsewhere = [other for other in FOLDERS if other != kind and name in _files(other)]
        if elsewhere:
            problem = Problem(problem.path, name, f"{problem.allowed}; {name} is a preset of kind "
                              f"{' and '.join(map(repr, elsewhere))} (load it with kind={elsewhere[0]!r})")
        raise ParameterError(problem)
    return _preset_file(_files(kind)[name], kind)


def file_data(name: str, kind: str = "engine") -> dict:
    """The bundled file of the named preset of ``kind``, as read; an unknown name raises ParameterError."""
    return _data(name, kind)


def describe(name: str, kind: str = "engine") -> dict:
    """A preset's provenance (source, citation, licence, whether illustrative) without building it."""
    return _provenance(_data(name, kind))


def _provenance(data: dict) -> dict:
    return {k: v for k, v in data.items() if k not in _KEYS}


def engine_scenarios(name: str) -> list[str]:
    """The built-in scenarios the named engine preset runs: ``idle`` only with an idle point."""
    from ..scenarios import BUILT_IN

    return [s for s in BUILT_IN if s != "idle" or _data(name).get("idle_point") is not None]


@dataclasses.dataclass(frozen=True)
class Entry:
    """One bundled preset as the registry lists it, read from its file without building it."""

    name: str
    kind: str  # a key of FOLDERS
    builds: str  # the assembly of enginelab.assemblies, or the model (MODELS), it builds
    file: str  # its parameter file in the package
    scenario: str  # what it runs by default
    description: str
    illustrative: bool
    source: str
    licence: str


def registry(kind: str | None = None) -> list[Entry]:
    """Every bundled preset (of ``kind``, one of :data:`FOLDERS`, if given), kind by kind, each
    from its file; an unknown kind raises ParameterError."""
    entries = []
    for each in FOLDERS if kind is None else [kind]:
        for name, file in _files(each).items():
            data = _preset_file(file, each)
            entries.append(Entry(name, each, data.get("assembly", MODELS.get(each)), f"{FOLDERS[each]}/{file}",
                                 _default_scenario(name, each, data), data["description"],
                                 bool(data["illustrative"]), data["source"], data["licence"]))
    return entries


def _default_scenario(name: str, kind: str, data: dict) -> str:
    """What a preset runs by default: an engine's built-in scenarios, the drive cycle of
    ``enginelab drive``, a cylinder's operating point, the free piston's run from its air start."""
    if kind == "engine":
        return ", ".join(engine_scenarios(name))
    if kind == "vehicle":
        from ..scenarios.drive_cycles import DEFAULT_CYCLE

        return DEFAULT_CYCLE
    if kind == "cylinder":
        return _conditions_text(data["conditions"])
    return FREE_PISTON_SCENARIO


def _conditions_text(conditions: dict) -> str:
    """A cylinder's operating point (its periodic cycle's) in a few words: its speed and intake
    pressure as its file gives them."""
    from ..units import unit_of

    def shown(key: str) -> str:
        value = conditions[key]
        return value if isinstance(value, str) else f"{value:g} {unit_of(key)}"
    return f"{shown('speed_rad_s')}, {shown('intake_pressure_pa')} intake"


def _inputs(values: dict) -> dict[str, float]:
    """An operating point's input values in SI units (a file may give them with units)."""
    from ..units import parse_quantity, unit_of

    return {k: parse_quantity(v, unit_of(k)) if isinstance(v, str) else float(v) for k, v in values.items()}


#: properties of the fuel, which every component of a preset takes from the fuel table
#: (``data/fuels.yaml``) unless the preset's file states another value with its source
FUEL_PROPERTIES = ("stoichiometric_afr_ratio", "lower_heating_value_j_kg")


def _fuel_parameters(system: System, fuel_name: str) -> dict[str, dict[str, float]]:
    from ..physics.fuels import fuel

    properties = fuel(fuel_name)
    values = {name: {field: getattr(properties, field) for field in FUEL_PROPERTIES
                     if field in component.Params.field_names()} for name, component in system.components.items()}
    return {name: fields for name, fields in values.items() if fields}


def _extended_file(data: dict, kind: str) -> dict:
    """The bundled file a file extends, named by its file name or by its preset's name."""
    extended = str(data["extends"])
    return _preset_file(extended, kind) if extended.endswith(".yaml") else _data(extended, kind)


def _parameters_in_file(data: dict, kind: str = "engine") -> dict:
    """The parameters a file gives: those of the engine preset its vehicle carries, those of the
    file it extends, then its own."""
    given = []
    if "engine_preset" in data:
        given.append(_parameters_in_file(_data(str(data["engine_preset"]))))
    if "extends" in data:
        given.append(_parameters_in_file(_extended_file(data, kind), kind))
    merged = {}
    for parameters in [*given, data.get("parameters") or {}]:
        for name, values in parameters.items():
            merged.setdefault(name, {}).update(values)
    return merged


def load(name: str, kind: str = "engine"):
    """The named preset of a kind of :data:`FOLDERS` with its shipped parameters: an engine or a
    vehicle as a :class:`Preset`, a cylinder as a
    :class:`~enginelab.presets.cylinders.CylinderPreset`, a free piston as a
    :class:`~enginelab.presets.free_pistons.FreePistonPreset`. An unknown kind or name raises
    ParameterError with the names there are."""
    if kind == "cylinder":
        from .cylinders import cylinder_preset

        return cylinder_preset(name)
    if kind == "free-piston":
        from .free_pistons import free_piston_preset

        return free_piston_preset(name)
    return _built(name, _data(name, kind), kind)


def _built(name: str, data: dict, kind: str) -> Preset:
    from .. import assemblies

    parameters = _parameters_in_file(data, kind)
    assembly = getattr(assemblies, data["assembly"])
    _check_options(assembly, data.get("options") or {})
    options = _vehicle_options(data, parameters) if kind == "vehicle" else data.get("options", {})
    system = assembly(**options)
    if kind == "vehicle":
        parameters = _for_its_engine(parameters, data, system)
    params = system.params_from_dict(_fuel_parameters(system, data["fuel"]))
    params = system.params_from_dict(parameters, base=params)
    idle = data.get("idle_point")
    return Preset(name, system, params, _provenance(data),
                  dict(data.get("signals", {})), _inputs(data.get("operating_point", {})), data["fuel"],
                  None if idle is None else _inputs(idle), dict(data.get("inputs", {})))


#: the assemblies a vehicle file may name
VEHICLE_ASSEMBLIES = ("automatic_vehicle", "automated_manual_vehicle")
#: what a vehicle file that extends no preset must give: what the vehicle is, with no default to
#: stand in for it (the engine's fuel by its kind, :data:`enginelab.assemblies.vehicle.ENGINES`)
VEHICLE_REQUIRED = ("body.mass_kg", "body.drag_coefficient_ratio", "body.frontal_area_m2",
                    "body.rolling_resistance_ratio", "body.wheel_radius_m", "gearbox.gear_ratio",
                    "gearbox.final_drive_ratio", "engine.curve_speed_rad_s", "engine.full_load_torque_nm",
                    "engine.motoring_torque_nm")
ENGINE_REQUIRED = {"fuel-map": ("engine.map_speed_rad_s", "engine.map_torque_nm", "engine.map_fuel_flow_kg_s"),
                   "efficiency-curve": ("engine.rated_power_w", "engine.power_nodes_frac",
                                        "engine.brake_efficiency_frac")}
#: the engines a vehicle run may choose: ``map``, the vehicle's mapped engine (its file's, or a fuel
#: map where its file's engine is a mean-value one); ``mean-value``, the engine preset it carries
ENGINE_CHOICES = ("map", "mean-value")


def _check_options(assembly, options: dict) -> None:
    """A file's ``options`` against its assembly's keywords: a name it has not, or a switch that is
    not true or false, is refused by name."""
    keywords = inspect.signature(assembly).parameters
    problems = []
    for key, value in options.items():
        if key not in keywords:
            problems.append(unknown_choice("options", key, list(keywords)))
        elif isinstance(keywords[key].default, bool) and not isinstance(value, bool):
            problems.append(Problem(f"options.{key}", value, "must be true or false"))
    if problems:
        raise ParameterError(problems)


def _missing(keys, parameters: dict) -> list[str]:
    return [key for key in keys if key.split(".")[1] not in (parameters.get(key.split(".")[0]) or {})]


def _vehicle_options(data: dict, parameters: dict) -> dict:
    """A vehicle file's ``options`` with its engine resolved: a mean-value engine is that of the
    file's ``engine_preset``, and a mapped engine's figures must all be given."""
    options = dict(data.get("options") or {})
    engine = options.setdefault("engine", "fuel-map")
    if engine == "mean-value":
        from ..assemblies.vehicle import MEAN_VALUE_ENGINES

        carried = [name for name in names() if _data(name)["assembly"] in MEAN_VALUE_ENGINES]
        if str(data.get("engine_preset")) not in carried:
            given = data.get("engine_preset")
            raise ParameterError(Problem("engine_preset", given, ("missing: a vehicle with a mean-value engine names "
                                         "the engine preset it carries" if given is None else "must be an engine "
                                         "preset a vehicle can carry") + f", one of {', '.join(carried)}"))
        options["mean_value_engine"] = _data(str(data["engine_preset"]))["assembly"]
    missing = _missing(ENGINE_REQUIRED.get(engine, ()), parameters)
    if missing:
        raise ParameterError([Problem(key, None, f"missing: the {engine} engine needs it") for key in missing])
    return options


def _for_its_engine(parameters: dict, data: dict, system: System) -> dict:
    """A vehicle's parameters without those of the engine it does not run: the parts of its
    carried engine preset when it runs its mapped engine, the mapped engines' own figures when it
    runs another (a file may give both engines)."""
    from ..assemblies.vehicle import ENGINES

    carried = _parameters_in_file(_data(str(data["engine_preset"]))) if "engine_preset" in data else {}
    parameters = {k: v for k, v in parameters.items() if k in system.components or k not in carried}
    mapped = set().union(*(kind.Params.field_names() for kind in ENGINES.values()))
    own = system.components["engine"].Params.field_names()
    return {**parameters, "engine": {k: v for k, v in parameters.get("engine", {}).items()
                                     if k in own or k not in mapped}}


def vehicle(name_or_file: str, engine: str | None = None) -> Preset:
    """A vehicle preset by name, or a vehicle file (:func:`vehicle_from_file`), with the engine of
    :data:`ENGINE_CHOICES` chosen (None: the vehicle's own)."""
    from pathlib import Path

    is_file = name_or_file.lower().endswith((".yaml", ".yml", ".toml"))
    name, data = _vehicle_file(Path(name_or_file)) if is_file else (name_or_file, _data(name_or_file, "vehicle"))
    if engine is not None:
        own = (data.get("options") or {}).get("engine", "fuel-map")
        if engine not in ENGINE_CHOICES:
            raise ParameterError(unknown_choice("engine", engine, list(ENGINE_CHOICES)))
        chosen = "mean-value" if engine == "mean-value" else own if own != "mean-value" else "fuel-map"
        data = {**data, "options": {**(data.get("options") or {}), "engine": chosen}}
    return _built(name, data, "vehicle")


_PROVENANCE = ("name", "description", "illustrative", "source", "citation", "licence")


def vehicle_from_file(path, field: str = "--vehicle") -> Preset:
    """A vehicle from a YAML or TOML file of the presets' form (``assembly``, ``options``, ``fuel``,
    ``engine_preset`` for a mean-value engine, ``parameters`` with units, and its provenance), or
    one that ``extends`` a vehicle preset by name and changes some of its parameters. Unknown keys,
    an unknown assembly, engine or fuel, and a figure of :data:`VEHICLE_REQUIRED` (or the engine's
    :data:`ENGINE_REQUIRED`) left out raise ParameterError naming them."""
    return _built(*_vehicle_file(path, field), "vehicle")


def _vehicle_file(path, field: str = "--vehicle") -> tuple[str, dict]:
    from pathlib import Path

    from ..params import load_mapping
    from ..physics.fuels import fuel

    data = load_mapping(path, field)
    for key in data:
        if key not in _KEYS + _PROVENANCE:
            raise ParameterError(unknown_key(key, data[key], list(_PROVENANCE + _KEYS)))
    if "extends" in data:
        base = _data(str(data["extends"]), "vehicle")
        options = {**(base.get("options") or {}), **(data.get("options") or {})}  # a file's options add to its base's
        data = {**{k: v for k, v in base.items() if k not in ("name", "parameters")}, **data, "options": options}
    else:
        missing = [key for key in ("assembly", "fuel") if key not in data]
        engine = (data.get("options") or {}).get("engine", "fuel-map")
        missing += _missing(VEHICLE_REQUIRED + ENGINE_REQUIRED.get(engine, ()), data.get("parameters") or {})
        if missing:
            raise ParameterError([Problem(key, None, "missing: a vehicle file that extends no preset must give it")
                                  for key in missing])
    if data["assembly"] not in VEHICLE_ASSEMBLIES:
        raise ParameterError(unknown_choice("assembly", data["assembly"], list(VEHICLE_ASSEMBLIES)))
    fuel(data["fuel"])  # an unknown fuel is refused, with the known ones
    return str(data.get("name", Path(path).stem)), data


def parameters(name: str) -> list[dict]:
    """Every parameter of the named preset: its dotted key, the preset's value, its SI unit, the
    component's default, its bounds, what it means and where the value comes from (the preset's
    file, the fuel table, or the component's default)."""
    from ..params import Params, bounds_text
    from ..units import unit_of

    chosen = load(name)
    from_file = _parameters_in_file(_data(name))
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
    crankshaft and its load (input ``dynamometer.set_speed_rad_s``; see
    :func:`enginelab.assemblies.on_dynamometer`)."""
    from ..assemblies import on_dynamometer as bench

    system = bench(chosen.system)
    params = {**{k: v for k, v in chosen.params.items() if k in system.components},
              "dynamometer": system.default_params()["dynamometer"]}
    point = {**{k: v for k, v in chosen.operating_point.items() if k in system.inputs},
             "dynamometer.set_speed_rad_s": float(speed_rad_s)}
    signals = {k: "dynamometer.speed_rad_s" if v == "crankshaft.speed_rad_s" else v for k, v in chosen.signals.items()}
    inputs = {**{k: v for k, v in chosen.inputs.items() if v in system.inputs},
              "set_speed_rad_s": "dynamometer.set_speed_rad_s"}
    return dataclasses.replace(chosen, system=system, params=params, signals=signals, operating_point=point,
                               idle_point=None, inputs=inputs)
