"""ME-240's performance studies: the gasifier's periodic running along a range of one parameter's
values (§3.1.2 and Figure 5: timing Δx₅ and combustion exponent n_c; Figure 6: load, as fuel per
cycle, with either combustion model; Figures 7 and 8: viscous friction; Figures 9-20: each of
Table 2's parameters over a range about its standard value).

Each point is the periodic running found by Newton shooting (:mod:`.free_piston_periodic`),
continued from its neighbour outward from the settled run's own value; where the continuation
does not converge, it is shot again from the run's end, and failing that settled afresh from the
air start and shot from there. A point
with no running (a limit hit, no gas exchange, no convergence) says why, and one whose largest
Floquet multiplier is 1 or more is marked unstable: settling would never reach it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..components import free_piston as fp
from ..core.results import Result
from . import free_piston_periodic as periodic


@dataclasses.dataclass(frozen=True)
class SweepPoint:
    """The periodic running at one value of the swept parameter: its figures
    (:func:`~enginelab.components.free_piston.cycle_figures`, None where there is none), the fuel per cycle it
    took, its largest Floquet multiplier, and a note where it is missing or unstable."""

    value: float
    figures: dict | None
    fuel_per_cycle_kg: float
    largest_multiplier: float
    note: str | None

    @property
    def stable(self) -> bool:
        return self.figures is not None and self.largest_multiplier < 1.0


def _exchanges_gas(p: fp.FreePistonParams, figures: dict) -> bool:
    """A running the report would recognise: the pistons pass the exhaust ports and stay within
    the mechanical limits."""
    return bool(0.0 < figures["idp_m"] and p.exhaust_port_position_m < figures["odp_m"] < p.stroke_limit_m)


def _point(value, running: periodic.PeriodicRunning) -> SweepPoint:
    largest = float(np.max(np.abs(running.multipliers)))
    note = None if largest < 1.0 else f"unstable (largest Floquet multiplier {largest:.3f}): settling never reaches it"
    return SweepPoint(value, running.figures, running.fuel_per_cycle_kg, largest, note)


def _missing(value, why: str) -> SweepPoint:
    return SweepPoint(value, None, float("nan"), float("nan"), why)


def _shot(base: Result, params, target, near) -> periodic.PeriodicRunning | None:
    found = periodic.periodic_running(base, target, params=params, near=near)
    return found if found.converged and _exchanges_gas(params, found.figures) else None


def sweep(run: Result, name: str, values, target: periodic.DeliveryTarget | None = None,
          params: fp.FreePistonParams | None = None, cycles: int = 100, report=None) -> list[SweepPoint]:
    """The periodic running at each of ``values`` of the parameter ``name`` (SI; the others as in
    ``params``, by default the run's), in the order given, the end of ``run`` the first guess; with
    ``target``, at the fuel per cycle that meets it. A point the continuation misses is settled by
    ``cycles`` cycles from the air start. ``report(share done)`` after each point."""
    if target is not None and name == "fuel_per_cycle_kg":
        raise ValueError("the fuel per cycle cannot be swept at a delivery target: it is what the target trims")
    if run.failure is not None:
        raise ValueError(f"a sweep starts from a run that did not fail; this one failed: {run.failure}")
    values = [float(v) for v in values]
    params = fp.made_by(run)[0] if params is None else params
    standard = periodic.periodic_running(run, target, params=params)
    order = np.argsort(values, kind="stable")
    split = int(np.searchsorted(np.asarray(values)[order], getattr(params, name)))
    points: dict[int, SweepPoint] = {}
    for chain in (order[split:], order[:split][::-1]):  # outward from the run's own value
        base, near = run, standard if standard.converged else None
        for index in chain:
            point = params.replace(**{name: values[index]})
            found = None if near is None else _shot(base, point, target, near)
            if found is None:  # Newton from the base run's own end, where the neighbour's led it astray
                found = _shot(base, point, target, None)
            if found is None:
                settling = fp.simulate(point, fp.made_by(run)[1], cycles)
                if settling.failure is not None:
                    points[index] = _missing(values[index], f"settling from the air start: {settling.failure.reason}")
                else:
                    base, found = settling, _shot(settling, point, target, None)
            if found is not None:
                near = found
                points[index] = _point(values[index], found)
            elif index not in points:
                points[index] = _missing(values[index], "no periodic running found: the shooting did not converge")
            if report is not None:
                report(len(points) / len(values))
    return [points[i] for i in range(len(values))]
