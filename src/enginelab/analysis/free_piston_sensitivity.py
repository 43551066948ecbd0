"""ME-240 Table 2, the effects of small changes: for each of its parameters at its standard value,
the percentage change of each output per 1 % change of the parameter, under the running condition
the table states.

Two ways, which must agree: forward-mode AD through the settled simulation (the last cycle of a
run from the air start, as the report read its hybrid computer), and central ±1 % perturbations of
the periodic running found by Newton shooting (:mod:`.free_piston_periodic`). Both give the
derivatives at constant fuel per cycle, and of the fuel per cycle itself; the table's other
conditions follow to first order by trimming the fuel so that the receiver's pressure stays (its
"constant delivery pressure") or keeps its ratio to ambient ("constant delivery pressure ratio").
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..components import free_piston as fp
from ..core.results import Result
from ..units import INCH_M, POUND_FORCE_N, PSI_PA
from . import free_piston_periodic as periodic

CONSTANT_FUEL = "constant fuel per cycle"
CONSTANT_PRESSURE = "constant delivery pressure"
CONSTANT_RATIO = "constant delivery pressure ratio"

#: Table 2's rows: (parameter, label, factor to the report's unit, that unit, condition, figure)
ROWS = (("ambient_pressure_pa", "ambient pressure", 1 / PSI_PA, "psia", CONSTANT_RATIO, 9),
        ("ambient_temperature_k", "ambient temperature", 1.0, "K", CONSTANT_PRESSURE, 10),
        ("diesel_eff", "diesel efficiency", 1.0, "-", CONSTANT_PRESSURE, 11),
        ("leakage_frac", "leakage factor", 1.0, "-", CONSTANT_PRESSURE, 12),
        ("compressor_compression_exponent_ratio", "compressor polytropic exponent, compression", 1.0, "-",
         CONSTANT_PRESSURE, 13),
        ("compressor_expansion_exponent_ratio", "compressor polytropic exponent, expansion", 1.0, "-",
         CONSTANT_PRESSURE, 13),
        ("combustion_exponent_ratio", "diesel combustion exponent", 1.0, "-", CONSTANT_FUEL, 14),
        ("heat_release_advance_m", "beginning of heat release", 1 / INCH_M, "in from IDP", CONSTANT_FUEL, 15),
        ("bounce_reference_pressure_pa", "bounce reference pressure", 1 / PSI_PA, "psia", CONSTANT_PRESSURE, 16),
        ("delivery_valve_loss_frac", "compressor delivery valve loss", 100.0, "%", CONSTANT_FUEL, 17),
        ("inlet_valve_loss_frac", "compressor inlet valve loss", 100.0, "%", CONSTANT_FUEL, 18),
        ("coulomb_friction_n", "Coulomb friction", 1 / POUND_FORCE_N, "lbf", CONSTANT_FUEL, 19),
        ("viscous_friction_n_s_m", "viscous friction coefficient", INCH_M / POUND_FORCE_N, "lbf·s/in", CONSTANT_FUEL,
         20))
#: the table's columns (ME-240 Table 2's outputs), and the receiver pressure the trims hold
OUTPUTS = fp.TABLE_FIGURES
_HELD = "receiver_pressure_pa"
#: the derivatives taken: Table 2's parameters and the fuel per cycle the trims move
WITH_RESPECT_TO = tuple(row[0] for row in ROWS) + ("fuel_per_cycle_kg",)
#: the perturbation of the central differences
STEP_FRAC = 0.01


@dataclasses.dataclass(frozen=True)
class SmallChanges:
    """Elasticities [row, output] (% per %) under each row's condition, and the figures of the
    standard point they are taken at."""

    elasticities: np.ndarray
    standard: dict
    method: str


def _conditioned(elasticity: np.ndarray) -> np.ndarray:
    """Table 2's rows from elasticities at constant fuel per cycle [figure, parameter] (figures:
    OUTPUTS, then the receiver pressure; parameters: WITH_RESPECT_TO, the fuel last): the fuel per
    cycle trimmed to first order where the row's condition holds the receiver pressure."""
    held, fuel = elasticity[-1], elasticity[:, -1]
    rows = []
    for j, (_, _, _, _, condition, _) in enumerate(ROWS):
        column = elasticity[:, j]
        if condition == CONSTANT_PRESSURE:
            column = column - fuel * held[j] / held[-1]
        elif condition == CONSTANT_RATIO:  # the receiver pressure follows ambient: d ln p_r = d ln p_amb
            column = column + fuel * (1.0 - held[j]) / held[-1]
        rows.append(column[:-1])
    return np.array(rows)


def _table_order(figures: dict) -> np.ndarray:
    return np.array([figures[name] for name in (*OUTPUTS, _HELD)])


def standard_running(run: Result) -> periodic.PeriodicRunning:
    """The periodic running near the end of a settled ``run``, which the table's derivatives are taken at."""
    found = periodic.periodic_running(run)
    if not found.converged:
        raise ArithmeticError("the shooting for the periodic running did not converge")
    return found


def by_automatic_differentiation(run: Result, standard: periodic.PeriodicRunning) -> SmallChanges:
    """Table 2 by forward-mode AD through the periodic running's cycle (the implicit-function theorem)."""
    derivatives = periodic.figure_derivatives(run, standard, WITH_RESPECT_TO)
    values = _table_order(standard.figures)
    elasticity = np.array([derivatives[name] for name in (*OUTPUTS, _HELD)]) / values[:, None]
    return SmallChanges(_conditioned(elasticity), dict(zip((*OUTPUTS, _HELD), values.tolist())),
                        "forward-mode AD through the periodic running (implicit-function theorem)")


def by_perturbation(run: Result, standard: periodic.PeriodicRunning, report=None,
                    rows: tuple[str, ...] | None = None) -> SmallChanges:
    """Table 2 by central ±1 % perturbations of the periodic running, each found by Newton shooting
    from the standard one (or, failing that, from the run's end); ``report(share done)`` after each
    parameter. With ``rows``, only those of Table 2's parameters are perturbed (the others' rows
    are NaN)."""
    def figures(changes):
        params = periodic.with_changes(fp.made_by(run)[0], WITH_RESPECT_TO, changes)
        found = periodic.periodic_running(run, params=params, near=standard)
        if not found.converged:  # Newton from the run's own end, where the standard one led it astray
            found = periodic.periodic_running(run, params=params)
        if not found.converged:
            raise ArithmeticError(f"the shooting did not converge with the changes {changes}")
        return _table_order(found.figures)

    values = _table_order(standard.figures)
    columns = []
    for j, name in enumerate(WITH_RESPECT_TO):
        step = np.zeros(len(WITH_RESPECT_TO))
        step[j] = STEP_FRAC
        if rows is None or name in rows or name == "fuel_per_cycle_kg":
            columns.append((figures(step) - figures(-step)) / (2 * STEP_FRAC) / values)
        else:
            columns.append(np.full(len(values), np.nan))
        if report is not None:
            report((j + 1) / len(WITH_RESPECT_TO))
    return SmallChanges(_conditioned(np.array(columns).T), dict(zip((*OUTPUTS, _HELD), values.tolist())),
                        "central ±1 % perturbations of the periodic running (Newton shooting)")
