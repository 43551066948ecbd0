"""The NRC ME-240 free-piston gasifier: 100 cycles from the air start once compiled, against the
issue's goal of 1 s; the periodic running by the core's shooting against settling by cycles to the same
accuracy; ME-240 Table 2 by AD through the periodic running against ±1 % perturbations, and against
the issue's goal of 30 s.

Errors are those of the last cycle's figures (IDP, gas horsepower, receiver pressure; the largest
relative deviation) from the same run at rtol 1e-12, or from the periodic running shot to 1e-11.
"""

from __future__ import annotations

import time

import numpy as np

from enginelab.analysis import free_piston_periodic as periodic
from enginelab.analysis import free_piston_sensitivity as sens
from enginelab.components import free_piston as fp
from enginelab.core.results import Result

from harness import Measurement, best_seconds

CYCLES = 100
FIGURES = ("idp_m", "gas_power_w", "receiver_pressure_pa")
#: cycles of settling added to the 100 to compare with the shooting (the largest multiplier 0.956:
#: a thousandfold closer takes about 155)
SETTLING_CYCLES = 400


def _error(figures: dict, reference: dict) -> float:
    return max(abs(figures[name] / reference[name] - 1.0) for name in FIGURES)


def _hundred_cycles(p: fp.FreePistonParams) -> list[Measurement]:
    rows = []
    reference = fp.simulate(p, fp.FreePistonModel(2, 1e-12, 1e-14), CYCLES).kpis
    for rtol in (1e-8, 1e-6):
        model = fp.FreePistonModel(2, rtol, rtol * 1e-2)
        run = fp.simulate(p, model, CYCLES)  # compiles
        seconds = best_seconds(lambda model=model: fp.simulate(p, model, CYCLES), repeats=3)
        rows.append(Measurement(
            f"ME-240 gasifier, model II, {CYCLES} cycles from the air start (Tsit5 rtol {rtol:.0e}, 7-8 located "
            "events a cycle), one core", f"{seconds:.2f} s ({CYCLES / seconds:.0f} cycles/s), error "
            f"{_error(run.kpis, reference):.1e}", "the issue's goal of 1 s", 1.0 / seconds))
    return rows


def _periodic(p: fp.FreePistonParams) -> tuple[list[Measurement], Result, periodic.PeriodicRunning]:
    run = fp.simulate(p, fp.FreePistonModel(2), CYCLES)
    standard = periodic.periodic_running(run)  # compiles
    shooting_s = best_seconds(lambda: periodic.periodic_running(run), repeats=3)
    longer = fp.simulate(p, fp.FreePistonModel(2), CYCLES + SETTLING_CYCLES)  # compiles
    settling_s = best_seconds(lambda: fp.simulate(p, fp.FreePistonModel(2), CYCLES + SETTLING_CYCLES), repeats=2)
    settled_error = _error(longer.kpis, standard.figures)
    row = Measurement("ME-240 gasifier, model II: the periodic running from a 100-cycle run's end, the core's chord "
                      "shooting (14 unknowns, forward-mode Jacobian)", f"{shooting_s:.2f} s to a residual of 1e-10",
                      f"{CYCLES + SETTLING_CYCLES} cycles of settling from the air start, {settling_s:.2f} s, still "
                      f"{settled_error:.1e} from it", settling_s / shooting_s)
    return [row], run, standard


def _table_two(run: Result, standard: periodic.PeriodicRunning) -> list[Measurement]:
    by_ad = sens.by_automatic_differentiation(run, standard)  # compiles
    ad_s = best_seconds(lambda: sens.by_automatic_differentiation(run, standard), repeats=3)
    start = time.perf_counter()
    by_steps = sens.by_perturbation(run, standard)
    steps_s = time.perf_counter() - start
    difference = float(np.max(np.abs(by_ad.elasticities - by_steps.elasticities)))
    start = time.perf_counter()
    periodic.periodic_running(fp.simulate(run.provenance["params"], run.provenance["model"], CYCLES))
    whole_s = time.perf_counter() - start + ad_s + steps_s
    rows = len(sens.ROWS)
    return [Measurement(f"ME-240 Table 2 ({rows} parameters × 8 outputs), model II, by forward-mode AD through the "
                        "periodic running (implicit-function theorem)", f"{ad_s:.2f} s",
                        f"±1 % perturbations of the periodic running, {2 * len(sens.WITH_RESPECT_TO)} shootings, "
                        f"{steps_s:.1f} s; the tables agree to {difference:.1e}", steps_s / ad_s),
            Measurement("ME-240 Table 2 in full from the air start: 100 cycles, shooting, AD and the ±1 % table",
                        f"{whole_s:.1f} s", "the issue's goal of 30 s", 30.0 / whole_s)]


def run() -> list[Measurement]:
    p = fp.FreePistonParams()
    rows = _hundred_cycles(p)
    # the settling runs with x_d5 following IDP exactly, as the shooting does (the dead band would
    # leave them anywhere within it)
    shooting, settled, standard = _periodic(p.replace(timing_dead_band_m=0.0))
    return rows + shooting + _table_two(settled, standard)
