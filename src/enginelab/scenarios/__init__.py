"""Scenarios: what the outside world does to a model over time (input schedules).

A :class:`Scenario` gives each external input a piecewise-constant schedule of (time, value)
changes, a duration and an integration step. Built-in scenarios start from a preset's operating
point: ``steady``, ``tip-in`` (throttle +10°, or diesel pedal +0.3, at 1 s) and ``load-step``
(+20 N·m at 1 s); ``idle``
starts from its idle point (pedal released) and adds 15 N·m of load at 1 s. A TOML or
YAML file describes any other (see :func:`from_mapping`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..errors import ParameterError, Problem, unknown_choice
from ..params import load_mapping
from ..units import parse_quantity, unit_of


@dataclasses.dataclass(frozen=True)
class Scenario:
    name: str
    duration_s: float
    step_s: float
    schedules: dict[str, list[tuple[float, float]]]  # input -> [(from time, value), ...], sorted by time

    def input_arrays(self, time_s: np.ndarray) -> dict[str, np.ndarray]:
        """Each input's value at the given times (the latest change at or before each time)."""
        out = {}
        for name, schedule in self.schedules.items():
            times, values = np.array([t for t, _ in schedule]), np.array([v for _, v in schedule])
            index = np.clip(np.searchsorted(times, time_s, side="right") - 1, 0, None)
            out[name] = values[index]
        return out


BUILT_IN = ("steady", "tip-in", "load-step", "idle")
_CHANGE_AT_S = 1.0


def built_in(name: str, operating_point: Mapping[str, float], duration_s: float = 6.0,
             step_s: float = 1e-3) -> Scenario:
    """One of :data:`BUILT_IN` around ``operating_point`` (external input name -> value; for
    ``idle``, the model's idle point)."""
    if name not in BUILT_IN:
        raise ParameterError(unknown_choice("scenario", name, list(BUILT_IN) + ["FILE.toml", "FILE.yaml"]))
    schedules = {k: [(0.0, float(v))] for k, v in operating_point.items()}
    steps = {"tip-in": [("angle_rad", math.radians(10.0)), ("pedal_frac", 0.3)],
             "load-step": [("load_torque_nm", 20.0)], "idle": [("load_torque_nm", 15.0)]}.get(name, [])
    for suffix, change in steps:
        target = next((k for k in schedules if k.rsplit(".", 1)[-1].endswith(suffix)), None)
        if target is not None:
            if duration_s <= _CHANGE_AT_S:
                raise ParameterError(Problem("--duration-s", duration_s, f"must be longer than {_CHANGE_AT_S:g} s: "
                                             f"the {name} scenario changes {target} at {_CHANGE_AT_S:g} s"))
            start = schedules[target][0][1]
            after = min(start + change, 1.0) if suffix.endswith("_frac") else start + change
            schedules[target].append((_CHANGE_AT_S, after))
            break
    else:
        if steps:
            wanted = " or ".join(repr(s) for s, _ in steps)
            raise ParameterError(Problem("scenario", name, f"needs an external input ending in {wanted}; "
                                         f"this model has {', '.join(operating_point)}"))
    return Scenario(name, duration_s, step_s, schedules)


def resolve(scenario: str, chosen, duration_s: float | None = None) -> Scenario:
    """The scenario a user names for ``chosen`` (a preset): a built-in one around its operating point
    (``idle`` around its idle point), ``duration_s`` long (default 6 s), or a TOML/YAML file, which
    sets its own duration."""
    if scenario in BUILT_IN:
        if scenario == "idle" and chosen.idle_point is None:
            raise ParameterError(Problem("--scenario", scenario, f"preset {chosen.name!r} has no idle-speed control"))
        point = chosen.idle_point if scenario == "idle" else chosen.operating_point
        return built_in(scenario, point, 6.0 if duration_s is None else duration_s)
    if Path(scenario).suffix not in (".toml", ".yaml", ".yml"):
        raise ParameterError(unknown_choice("scenario", scenario, [*BUILT_IN, "FILE.toml", "FILE.yaml"]))
    if duration_s is not None:
        raise ParameterError(Problem("--duration-s", duration_s, "applies to a built-in scenario; a scenario "
                                     "file sets its own (duration_s in the file)"))
    return from_mapping(load_mapping(Path(scenario), "--scenario"), chosen.operating_point, Path(scenario).stem,
                        chosen.inputs)


def from_mapping(data: Mapping, operating_point: Mapping[str, float], name: str = "file",
                 names: Mapping[str, str] | None = None) -> Scenario:
    """A scenario from a file's contents::

        duration_s = 5.0
        step_s = 1e-3
        [inputs]
        pedal_angle_rad = [[0.0, "10 deg"], [1.0, "25 deg"]]   # (time_s, value) changes
        "crankshaft.load_torque_nm" = 40.0                     # constant

    An input is named by its dotted name or by the name every preset gives it (``names``: that
    name -> the dotted one, :attr:`Preset.inputs`). Inputs not named keep the operating-point value,
    and so does an input until its first change. Every problem is reported at once.
    """
    problems = []
    known = {"duration_s", "step_s", "inputs"}
    problems += [Problem(k, data[k], f"unknown key; allowed: {', '.join(sorted(known))}")
                 for k in data if k not in known]
    schedules = {k: [(0.0, float(v))] for k, v in operating_point.items()}
    inputs = data.get("inputs", {})
    if not isinstance(inputs, Mapping):
        problems.append(Problem("inputs", inputs, "must be a table of input name = value or [[time_s, value], …]"))
        inputs = {}
    names = dict(names or {})
    given = {}
    for key, value in inputs.items():
        dotted = names.get(key, key)
        if dotted not in schedules:
            problems.append(unknown_choice("inputs", key, [*names, *schedules]))
            continue
        if dotted in given:
            problems.append(Problem(f"inputs.{key}", value, f"is the same input as {given[dotted]!r}, given twice"))
            continue
        given[dotted] = key
        try:
            schedule = _schedule(dotted, value)
        except ValueError as exc:
            problems.append(Problem(f"inputs.{key}", value, str(exc)))  # blamed as the file writes it
            continue
        schedules[dotted] = schedule if schedule[0][0] == 0.0 else [schedules[dotted][0], *schedule]
    if "duration_s" not in data:
        problems.append(Problem("duration_s", "missing", "a scenario file sets its duration (seconds, or a time "
                                "with its unit)"))
    times = {}
    for key, default in (("duration_s", 6.0), ("step_s", 1e-3)):
        value = data.get(key, default)
        try:
            times[key] = parse_quantity(value, "s") if isinstance(value, str) else value
        except ValueError as exc:
            problems.append(Problem(key, value, str(exc)))
            continue
        if not _is_number(times[key]) or not (math.isfinite(times[key]) and times[key] > 0):
            problems.append(Problem(key, value, "must be a finite number > 0 (seconds, or a time with its unit)"))
    if not problems:
        problems = [Problem(f"inputs.{key}", schedule[-1][0], f"changes at {schedule[-1][0]:g} s, not before the end "
                            f"of the run (duration_s = {times['duration_s']:g} s)")
                    for key, schedule in schedules.items() if schedule[-1][0] >= times["duration_s"]]
    if problems:
        raise ParameterError(problems)
    return Scenario(name, float(times["duration_s"]), float(times["step_s"]), schedules)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _schedule(name: str, value) -> list[tuple[float, float]]:
    """A constant, or a list of (time_s, value) changes at finite times ≥ 0 that increase strictly;
    values are finite and may carry units ("25 deg")."""
    unit = unit_of(name)

    def number(v, what, in_unit=unit):
        if isinstance(v, str):
            v = parse_quantity(v, in_unit)
        elif not _is_number(v):
            raise ValueError(f"{what} must be a number or a quantity with its unit, not {v!r}")
        if not math.isfinite(v):
            raise ValueError(f"{what} must be finite")
        return float(v)
    if isinstance(value, (int, float, str)):
        return [(0.0, number(value, "the value"))]
    pairs = "a constant, or a list of at least one [time_s, value] change"
    if not isinstance(value, (list, tuple)) or not value:
        raise ValueError(f"must be {pairs}")
    if not all(isinstance(point, (list, tuple)) and len(point) == 2 for point in value):
        raise ValueError(f"must be {pairs}: each change a pair [time_s, value]")
    points = [(number(t, "each time", "s"), number(v, "each value")) for t, v in value]
    times = [t for t, _ in points]
    if times[0] < 0.0:
        raise ValueError("the times of the changes must be ≥ 0 s")
    if any(b <= a for a, b in zip(times, times[1:])):
        raise ValueError("the times of the changes must increase strictly")
    return points
