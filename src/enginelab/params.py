"""Parameter sets: frozen dataclasses registered as JAX pytrees, validated at the edge.

A subclass of :class:`Params` is a frozen dataclass whose fields are declared with
:func:`param` (default, unit, bounds, doc). Instances are JAX pytrees, so a model can be
``jit``-compiled once and evaluated for many parameter sets, or ``vmap``-ped over arrays.

Construction validates every concrete field (numbers and numpy arrays; traced values inside
``jit``/``vmap`` are skipped) and raises one :class:`~enginelab.errors.ParameterError` that
lists **all** problems, each with key path, value and allowed range. Files (TOML or YAML) and
``--set key=value`` overrides go through :meth:`Params.from_dict`, which also rejects unknown
keys with a did-you-mean suggestion.

This module does not import JAX (the command line's help and listings stay fast): a class is
registered as a pytree when it is defined if JAX is loaded, otherwise when its first instance is
made after JAX has been loaded.
"""

from __future__ import annotations

import dataclasses
import sys
import tomllib
from pathlib import Path
from typing import Any, Self

import numpy as np
import yaml

from .errors import ParameterError, Problem, unknown_key
from .io import load_yaml
from .units import parse_quantity, unit_of


def param(default: float | tuple, *, doc: str, gt: float | None = None, ge: float | None = None,
          lt: float | None = None, le: float | None = None, tunable: bool = True) -> Any:
    """Declare a Params field: its default, a one-line doc and its bounds (gt/ge/lt/le).

    The unit is read from the field name's suffix (see :mod:`enginelab.units`). A tuple default
    (nested for two dimensions) declares a table — a map's axis or its values — whose every entry
    must keep the bounds; files give it as a list.

    A field that is not ``tunable`` (in Simulink's sense) is compiled in as a constant even when
    the parameters are arguments of a compiled run: a new value compiles anew, and it cannot be
    batched or differentiated. It suits constants such as a gas's κ that appear as exponents, where
    a value known to the compiler makes a run several times faster (see BENCHMARKS.md).
    """
    return dataclasses.field(default=default,
                             metadata={"doc": doc, "gt": gt, "ge": ge, "lt": lt, "le": le, "tunable": tunable})


def bounds_text(meta: dict) -> str:
    """What a field with these bounds allows, as error messages and help texts say it (a bound
    left out or None is none)."""
    parts = [f"{op} {meta[key]:g}" for key, op in (("gt", ">"), ("ge", "≥"), ("lt", "<"), ("le", "≤"))
             if meta.get(key) is not None]
    return "must be a finite number" + (" " + " and ".join(parts) if parts else "")


# bound -> the comparison that violates it
_VIOLATIONS = {"gt": np.less_equal, "ge": np.less, "lt": np.greater_equal, "le": np.greater}


def violates(values: np.ndarray, meta: dict) -> np.ndarray:
    """Where ``values`` are not finite or break the bounds of ``meta`` (gt/ge/lt/le; left out or
    None: no bound)."""
    bad = ~np.isfinite(values)
    with np.errstate(invalid="ignore"):
        for key, violation in _VIOLATIONS.items():
            if meta.get(key) is not None:
                bad |= violation(values, meta[key])
    return bad


def _is_concrete(value: object) -> bool:
    """True for the values a user passes (numbers, strings, arrays, tables of them), False inside
    JAX transforms."""
    if isinstance(value, (tuple, list)):
        return all(_is_concrete(v) for v in value)
    if isinstance(value, (int, float, str, np.ndarray, np.number)):
        return True
    jax = sys.modules.get("jax")
    return jax is not None and isinstance(value, jax.Array) and not isinstance(value, jax.core.Tracer)


def _kind_problems(f: dataclasses.Field, value) -> list[Problem]:
    """A Problem if ``value`` is not of the field's kind: a number (or an array of them, a batch)
    where the default is a number, a list (a table) where it is one. Units are read from files and
    overrides (:meth:`Params.from_dict`), not here."""
    table = isinstance(f.default, tuple)
    if value is None or isinstance(value, (bool, np.bool_, str)):
        what = "a list of numbers" if table else "a number"
        hint = " (a quantity with its unit, such as '2 L', goes through from_dict or a file)" \
            if isinstance(value, str) else ""
        return [Problem(f.name, value, f"must be {what}, not {type(value).__name__}{hint}")]
    if not table and isinstance(value, (list, tuple)):
        return [Problem(f.name, value, "must be a number, not a list (an array of values is a batch: run_batch)")]
    if table and isinstance(value, (int, float, np.number)):
        return [Problem(f.name, value, f"must be a list like its default {f.default}")]
    if isinstance(value, int) and not -2.0**1023 < value < 2.0**1023:
        return [Problem(f.name, value, "must be a number within the range of a float")]
    return []


def _field_problems(f: dataclasses.Field, value) -> list[Problem]:
    """The Problems of one field's value against its bounds (a table entry by entry; a count whole)."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        table = "must be a rectangular table; each entry " if isinstance(value, tuple) else ""
        return [Problem(f.name, value, table + bounds_text(f.metadata))]
    bad = violates(array, f.metadata)
    if f.name.endswith("_count") and not bad.any() and (array != np.round(array)).any():
        return [Problem(f.name, float(array[array != np.round(array)].flat[0]),
                        "must be a whole number (a count of things)")]
    if bad.any():
        where = f" (and {bad.sum() - 1} more)" if bad.sum() > 1 else ""
        return [Problem(f.name, float(array[bad].flat[0]), bounds_text(f.metadata) + where)]
    return []


def _normalised(value):
    """11 and 11.0 are one parameter set (and one compilation); a table is a tuple of tuples."""
    if isinstance(value, (tuple, list)):
        return tuple(_normalised(v) for v in value)
    if isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


class Params:
    """Base of every parameter set. Subclasses become frozen dataclasses and JAX pytrees.

    A field is either a number declared with :func:`param` (its name carries the unit suffix) or a
    nested parameter set, declared with an instance of another Params class as its default; nested
    values are addressed by dotted key paths (``manifold.volume_m3``) in files and overrides.
    """

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        dataclasses.dataclass(frozen=True)(cls)
        for f in dataclasses.fields(cls):
            if not _is_nested(f):
                unit_of(f.name)  # a name without a unit suffix fails when the class is defined
        _UNREGISTERED.append(cls)
        _register_pending()

    def __post_init__(self):
        if _UNREGISTERED:
            _register_pending()
        fields = [f for f in dataclasses.fields(self) if not _is_nested(f)]
        if problems := [problem for f in fields for problem in _kind_problems(f, getattr(self, f.name))]:
            raise ParameterError(problems)
        values = {f.name: getattr(self, f.name) for f in fields}
        if not all(_is_concrete(v) for v in values.values()):
            return  # built inside a JAX transform (tracers): validated where its values came from
        for name, value in values.items():
            object.__setattr__(self, name, _normalised(value))
        problems = self._bound_problems()
        if not problems:
            problems = self.check()
        if problems:
            raise ParameterError(problems)

    def _bound_problems(self) -> list[Problem]:
        return [problem for f in dataclasses.fields(self) if not _is_nested(f)
                for problem in _field_problems(f, getattr(self, f.name))]

    def check(self) -> list[Problem]:
        """Problems that involve several fields; override in subclasses. Runs on valid bounds."""
        return []

    # ---- construction from files and overrides -------------------------------------------
    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Self:
        """Build from a mapping of field name to value (a number, or a string such as ``"1 bar"``);
        nested sets take a mapping or dotted keys (``{"manifold.volume_m3": 2e-3}``).

        Unknown keys, unparsable values and out-of-range values are all reported at once, each with
        its full key path.
        """
        fields = {f.name: f for f in dataclasses.fields(cls)}
        known = list(fields)
        problems, values, nested = [], {}, {}
        for key, raw in data.items():
            head, _, rest = key.partition(".")
            if head not in fields or (rest and not _is_nested(fields[head])):
                problems.append(unknown_key(key, raw, known))
            elif _is_nested(fields[head]):
                if not rest and not isinstance(raw, dict):
                    problems.append(Problem(key, raw, "must be a table of parameters"))
                else:
                    nested.setdefault(head, {}).update({rest: raw} if rest else raw)
            else:
                if isinstance(fields[key].default, tuple) and isinstance(raw, str) and raw.lstrip().startswith("["):
                    raw = load_yaml(raw)  # a table on the command line: --set "map_speed_rad_s=[100, 300, 600]"
                try:
                    values[key] = _to_float(raw, unit_of(key))
                except ValueError as exc:
                    problems.append(Problem(key, raw, str(exc)))
        for head, mapping in nested.items():
            try:
                values[head] = type(fields[head].default).from_dict(mapping)
            except ParameterError as exc:
                problems += [Problem(f"{head}.{p.path}", p.value, p.allowed) for p in exc.problems]
        if problems:  # and those of the other values, each against its own bounds (checks between fields would
            # compare them with defaults standing in for the values that failed)
            problems += [problem for key, value in values.items() if not _is_nested(fields[key])
                         for problem in _kind_problems(fields[key], value) or _field_problems(fields[key], value)]
            raise ParameterError(problems)
        return cls(**values)

    @classmethod
    def from_file(cls, path: str | Path, overrides: list[str] = ()) -> Self:
        """Load a TOML or YAML file whose keys are the field names, then apply ``key=value`` overrides."""
        return cls.from_dict({**load_mapping(path), **parse_overrides(overrides)})

    def replace(self, **changes: Any) -> Self:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Field values by name; nested sets as nested dicts."""
        return {name: value.to_dict() if isinstance(value, Params) else value
                for name, value in ((n, getattr(self, n)) for n in self.field_names())}


_UNREGISTERED: list[type[Params]] = []  # classes defined before JAX was loaded


def _register_pending() -> None:
    if "jax" in sys.modules:
        while _UNREGISTERED:
            _register_pytree(_UNREGISTERED.pop())


def _register_pytree(cls: type[Params]) -> None:
    """Tunable fields are the pytree's leaves, the others its static data. JAX rebuilds a parameter
    set without validating it: a cotangent, a tangent or a batch of values is not a user's input
    (a gradient may well be negative where the value must be positive)."""
    from jax import tree_util

    fields = dataclasses.fields(cls)
    data = [f.name for f in fields if f.metadata.get("tunable", True)]
    meta = [f.name for f in fields if not f.metadata.get("tunable", True)]

    def flatten(obj):
        return [getattr(obj, n) for n in data], tuple(getattr(obj, n) for n in meta)

    def flatten_with_keys(obj):
        leaves, static = flatten(obj)
        return [(tree_util.GetAttrKey(n), leaf) for n, leaf in zip(data, leaves)], static

    def unflatten(static, leaves):
        obj = object.__new__(cls)
        for name, value in (*zip(meta, static), *zip(data, leaves)):
            object.__setattr__(obj, name, value)
        return obj
    tree_util.register_pytree_with_keys(cls, flatten_with_keys, unflatten, flatten_func=flatten)


def _is_nested(f: dataclasses.Field) -> bool:
    return isinstance(f.default, Params)


def _to_float(raw: Any, si_unit: str) -> float | tuple:
    if isinstance(raw, (list, tuple)):
        return tuple(_to_float(item, si_unit) for item in raw)
    if isinstance(raw, bool):
        raise ValueError("must be a number, not a boolean")
    if isinstance(raw, (int, float)):
        return float(raw)
    if isinstance(raw, str):
        return parse_quantity(raw, si_unit)
    raise ValueError(f"must be a number, got {type(raw).__name__}")


def load_mapping(path: str | Path, field: str = "--config") -> dict[str, Any]:
    """Read a TOML (``.toml``) or YAML (``.yaml``/``.yml``) file into a dict (nested tables stay nested).
    Problems name ``field``, the option or key that gave the path."""
    path = Path(path)
    if path.is_dir():
        raise ParameterError(Problem(field, str(path), "is a folder; a file is needed here"))
    if not path.is_file():
        raise ParameterError(Problem(field, str(path), "file not found"))
    if path.suffix not in (".toml", ".yaml", ".yml"):
        raise ParameterError(Problem(field, str(path), "must end in .toml, .yaml or .yml"))
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(Problem(field, str(path), f"is not UTF-8 text (byte {exc.object[exc.start]:#04x} at "
                                     f"position {exc.start})")) from None
    except OSError as exc:
        raise ParameterError(Problem(field, str(path), f"cannot be read: {exc.strerror}")) from None
    try:
        data = tomllib.loads(text) if path.suffix == ".toml" else load_yaml(text) or {}
    except (tomllib.TOMLDecodeError, yaml.YAMLError) as exc:
        raise ParameterError(Problem(field, str(path), f"cannot be parsed: {exc}")) from None
    if not isinstance(data, dict):
        raise ParameterError(Problem(field, str(path), "must hold a mapping of keys to values"))
    return data


def parse_overrides(items: list[str]) -> dict[str, str]:
    """Turn ``["compression_ratio=12", "intake_pressure_pa=0.9 bar"]`` into a dict of strings."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParameterError(Problem("--set", item, "must look like key=value"))
        out[key.strip()] = value.strip()
    return out



def problems_where(path: str, values, bad, allowed: str, limit=np.nan) -> list[Problem]:
    """Cross-field check helper for scalars and batches: no Problem if no element of ``bad`` holds,
    otherwise one for the first offender. ``allowed`` may contain ``{limit}`` (formatted there)."""
    values, bad, limit = np.broadcast_arrays(np.asarray(values, float), np.asarray(bad), np.asarray(limit, float))
    if not bad.any():
        return []
    i = int(np.flatnonzero(bad)[0])
    more = f" (and {int(bad.sum()) - 1} more)" if bad.sum() > 1 else ""
    return [Problem(path, float(values.flat[i]), allowed.format(limit=float(limit.flat[i])) + more)]
