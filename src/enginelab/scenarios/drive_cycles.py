"""Drive cycles: the vehicle speed over time that a vehicle run follows.

``load("udds")`` gives a shipped regulatory cycle (:func:`names` lists them) (``data/cycles``, each with its source and
licence): the EPA's UDDS and HWFET, FTP-75 (UDDS followed by its first 505 s again, the hot-start
phase after the 10-minute soak, 40 CFR 86), the NEDC (made from the corner points of its
operations, UN ECE R83), and the WLTC of UN GTR No. 15 for vehicle classes 1, 2, 3a and 3b.
``load("us06.csv")`` (or ``from_csv(path)``) reads a user's cycle (US06 and others): a time column, a speed column and
optionally a grade column, each with its unit in the header (``time_s``, ``time [s]``,
``speed_km_h``, ``speed [mph]``, ``grade_frac``, ``grade [%]``), checked row by row.
"""

from __future__ import annotations

import dataclasses
from functools import cache
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import ParameterError, Problem, unknown_choice
from ..io import load_yaml
from ..io.columns import not_finite, not_increasing, read_text_file, row_name, unit_columns

#: the largest acceleration or deceleration a cycle may ask of a road vehicle (about 1 g; the
#: steepest regulatory cycle, US06, reaches 3.8 m/s²)
MAX_ACCELERATION_M_S2 = 10.0
#: the steepest grade a cycle may carry (50 %)
MAX_GRADE_FRAC = 0.5
#: FTP-75's third phase repeats UDDS's first 505 s (its "transient" phase)
FTP75_REPEATED_S = 505


@dataclasses.dataclass(frozen=True)
class DriveCycle:
    """A speed schedule: times (strictly increasing, from 0 or later), speeds ≥ 0 and grades
    (rise over run) at those times, with its title, source and licence."""

    name: str
    time_s: np.ndarray
    speed_m_s: np.ndarray
    grade_frac: np.ndarray
    title: str
    source: str
    licence: str

    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1] - self.time_s[0])

    @property
    def distance_m(self) -> float:
        """The distance driven, ∫v dt with the speed linear between the points."""
        return float(np.trapezoid(self.speed_m_s, self.time_s))

    @property
    def max_speed_m_s(self) -> float:
        return float(np.max(self.speed_m_s))

    @property
    def mean_speed_m_s(self) -> float:
        return self.distance_m / self.duration_s

    def acceleration_m_s2(self) -> np.ndarray:
        """dv/dt between successive points."""
        return np.diff(self.speed_m_s) / np.diff(self.time_s)


BUNDLED = ("udds", "ftp75", "hwfet", "nedc", "wltc_class1", "wltc_class2", "wltc_class3a", "wltc_class3b")
#: the cycle a vehicle drives unless told (``enginelab drive``; a vehicle preset's default scenario)
DEFAULT_CYCLE = "wltc_class3b"
#: the NEDC runs the ECE-15 this many times, then the EUDC (UN ECE R83 Annex 4a)
NEDC_URBAN_COUNT = 4


@cache
def _provenance() -> dict:
    return load_yaml(resources.files("enginelab").joinpath("data/cycles/cycles.yaml").read_text())


def names() -> list[str]:
    """The bundled cycles."""
    return list(BUNDLED)


def load(name: str | Path) -> DriveCycle:
    """A bundled cycle by name (one of :data:`BUNDLED`), or a user's cycle from a CSV file
    (:func:`from_csv`)."""
    if isinstance(name, Path) or str(name).lower().endswith(".csv"):
        return from_csv(name)
    return _bundled(name)


def _bundled(name: str) -> DriveCycle:
    if name not in BUNDLED:
        raise ParameterError(unknown_choice("cycle", name, list(BUNDLED)))
    if name == "ftp75":
        udds = _bundled("udds")
        again = slice(1, FTP75_REPEATED_S + 1)
        return DriveCycle("ftp75", np.concatenate([udds.time_s, udds.time_s[-1] + udds.time_s[again]]),
                          np.concatenate([udds.speed_m_s, udds.speed_m_s[again]]),
                          np.zeros(udds.time_s.size + FTP75_REPEATED_S), "EPA Federal Test Procedure (FTP-75)",
                          f"UDDS followed by its first {FTP75_REPEATED_S} s again (40 CFR Part 86); " + udds.source,
                          udds.licence)
    about = _provenance()[name]
    if name == "nedc":
        return _nedc(about)
    with resources.files("enginelab").joinpath(f"data/cycles/{name}.csv").open() as handle:
        cycle = _read(handle, name)
    return dataclasses.replace(cycle, title=about["title"], source=about["source"], licence=about["licence"])


def _nedc(about: dict) -> DriveCycle:
    """The NEDC at 1 Hz from the corner points of the ECE-15 and EUDC operations (``cycles.yaml``)."""
    urban, extra = (np.asarray(about[key], dtype=float) for key in ("ece15_points", "eudc_points"))
    urban_s = urban[-1, 0]
    time_s = np.arange(0.0, NEDC_URBAN_COUNT * urban_s + extra[-1, 0] + 1.0)
    within = time_s - NEDC_URBAN_COUNT * urban_s
    speed_km_h = np.where(within < 0.0, np.interp(time_s % urban_s, urban[:, 0], urban[:, 1]),
                          np.interp(within, extra[:, 0], extra[:, 1]))
    return DriveCycle("nedc", time_s, speed_km_h / 3.6, np.zeros_like(time_s), about["title"], about["source"],
                      about["licence"])


def from_csv(path: str | Path) -> DriveCycle:
    """A user's cycle from a CSV file (see the module docstring); every problem names its row."""
    path = Path(path)
    cycle = read_text_file(path, "cycle", lambda handle: _read(handle, path.stem))
    return dataclasses.replace(cycle, title=path.stem, source=str(path), licence="the user's")


_UNIT_WORDS = {"s": "s", "ms": "ms", "min": "min", "m_s": "m/s", "km_h": "km/h", "kmh": "km/h", "kph": "km/h",
               "mph": "mph", "frac": "1", "ratio": "1", "pct": "%", "percent": "%"}
_SI = {"time": "s", "speed": "m/s", "grade": "1", "distance": "m"}
#: of two columns of one quantity, one in these units is read
_PREFERRED = ("m_s", "m/s", "s", "frac")


def _columns(handle, where: str, required: tuple[str, ...], example: str) -> dict[str, np.ndarray]:
    return unit_columns(handle, where, _SI, required, example, _UNIT_WORDS, _PREFERRED)


def _read(handle, name: str) -> DriveCycle:
    values = _columns(handle, f"cycle {name}", ("time", "speed"), "time_s, speed_km_h")
    time_s, speed = values["time"], values["speed"]
    grade = values.get("grade", np.zeros_like(time_s))
    _check(name, time_s, speed, grade)
    return DriveCycle(name, time_s, speed, grade, name, "", "")


def grade_profile_from_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """A route's grade over distance from a CSV file (``distance [m]``, ``grade [%]``, units in the
    header): (distances, grades), checked row by row (finite, distances from 0 up and strictly
    increasing, grades within ±MAX_GRADE_FRAC)."""
    path = Path(path)
    where = f"grade profile {path.stem}"
    values = read_text_file(path, "grade", lambda handle: _columns(handle, where, ("distance", "grade"),
                                                               "distance_m, grade_pct"))
    distance, grade = values["distance"], values["grade"]
    problems = not_finite(where, {"distance": distance, "grade": grade})
    if not problems:
        if distance.size < 2 or distance[0] < 0.0:
            problems.append(Problem(f"{where} row 2", float(distance[0]), "needs 2 rows or more, from a distance ≥ 0"))
        problems += not_increasing(where, "distance", distance, "m") + _too_steep(where, grade)
    if problems:
        raise ParameterError(problems)
    return distance, grade


def _too_steep(where: str, grade_frac: np.ndarray) -> list[Problem]:
    """The first row whose grade is beyond MAX_GRADE_FRAC."""
    steep = np.flatnonzero(np.abs(grade_frac) > MAX_GRADE_FRAC)
    return [Problem(row_name(where, steep[0]), float(grade_frac[steep[0]]),
                    f"grade must be within ±{MAX_GRADE_FRAC:g} (rise over run)")] if steep.size else []


def _check(name: str, time_s, speed_m_s, grade_frac) -> None:
    """Refuse a schedule a vehicle cannot follow, naming the first bad row (the file's line)."""
    where = f"cycle {name}"
    problems = []
    if time_s.size < 2:
        problems.append(Problem(where, f"{time_s.size} rows", "needs at least 2 rows"))
    problems += not_finite(where, {"time": time_s, "speed": speed_m_s, "grade": grade_frac})
    if not problems:
        if time_s[0] < 0.0:
            problems.append(Problem(row_name(where, 0), float(time_s[0]), "time must be ≥ 0 s"))
        problems += not_increasing(where, "time", time_s, "s")
        negative = np.flatnonzero(speed_m_s < 0.0)
        if negative.size:
            problems.append(Problem(row_name(where, negative[0]), float(speed_m_s[negative[0]]),
                                    "speed must be ≥ 0 m/s"))
        problems += _too_steep(where, grade_frac)
    if not problems:
        hard = np.flatnonzero(np.abs(np.diff(speed_m_s) / np.diff(time_s)) > MAX_ACCELERATION_M_S2)
        if hard.size:
            i = hard[0]
            rate = (speed_m_s[i + 1] - speed_m_s[i]) / (time_s[i + 1] - time_s[i])
            problems.append(Problem(row_name(where, i + 1), float(speed_m_s[i + 1]),
                                    f"changes speed by {rate:.3g} m/s² from the row before; a vehicle manages at "
                                    f"most ±{MAX_ACCELERATION_M_S2:g}"))
    if problems:
        raise ParameterError(problems)
