"""``enginelab control speed``: speed controllers designed on an engine preset's exact
linearisation and run in closed loop on the nonlinear engine; ``enginelab control lambda``: the λ
loop's margins against its transport delay."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer

from .. import units
from ..errors import ParameterError, Problem
from .common import (
    ConfigOption,
    FormatOption,
    OutOption,
    OutputFormat,
    OverwriteOption,
    PlotOption,
    SetOption,
    app,
    console,
    engine_preset,
    fmt,
    print_json,
    progress_bar,
    results_folder,
    rich_table,
    run_guarded,
)
from .linearize import LOAD_INPUT, _operating_conditions

control_app = typer.Typer(help="Controller design on the exact linearisation, run on the nonlinear model.",
                          no_args_is_help=True)
app.add_typer(control_app, name="control")


class ControllerChoice(str, Enum):
    pi = "pi"
    hinf = "hinf"
    both = "both"


#: the speed test's figures as the tables show them: key -> (label, factor from SI)
SHOWN = {"step_overshoot_frac": ("step: overshoot [%]", 100.0), "step_settling_s": ("step: settling [s]", 1.0),
         "load_drop_rad_s": ("load step: speed drop [rpm]", 30.0 / np.pi),
         "load_settling_s": ("load step: recovery [s]", 1.0),
         "large_step_overshoot_frac": ("large step: overshoot [%]", 100.0),
         "large_step_settling_s": ("large step: settling [s]", 1.0),
         "large_step_limited_frac": ("large step: throttle at a limit [%]", 100.0)}


def _shown(value: float, factor: float, missing: str) -> str:
    return missing if not np.isfinite(value) else fmt(float(value) * factor)


@control_app.command("speed")
def speed(preset_name: Annotated[str, typer.Option("--preset", help="An engine with a pedal and a load; "
                                                                    "`enginelab presets` lists them.")] = "cng-4hf1",
          at: Annotated[str, typer.Option(help="The operating point the design is for: 'speed=1500rpm,"
                                               "load=150Nm'.")] = "speed=1500rpm,load=150Nm",
          controller: Annotated[ControllerChoice, typer.Option(help="Which controllers to design.")] =
          ControllerChoice.both,
          bandwidth: Annotated[float, typer.Option(help="Crossover (PI) and sensitivity bandwidth (H-infinity), "
                                                        "rad/s.")] = 4.0,
          gamma_factor: Annotated[Optional[float], typer.Option(help="Design the H-infinity controller for this "
                                                                     "factor above the optimal γ (default: the "
                                                                     "optimal one, its fast pole residualised).")]
          = None,
          sample_period: Annotated[Optional[str], typer.Option(help="Design and run the controllers sampled "
                                                                    "(an ECU's period, e.g. '10 ms'; default: "
                                                                    "continuous).")] = None,
          robustness: Annotated[bool, typer.Option(help="Also run 27 engines with volumetric efficiency, inertia "
                                                        "and manifold volume at ±20 % (one batch).")] = True,
          config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
          overwrite: OverwriteOption = False, plot: PlotOption = True, format: FormatOption = OutputFormat.table):
    """Design speed controllers for an engine preset and run them in closed loop on the nonlinear engine."""
    from .. import plotting
    from ..control import speed_control

    def act():
        chosen, params = engine_preset(preset_name, config, set_)
        targets, fixed = _operating_conditions(at, chosen)
        if set(targets) != {chosen.signals["speed"]} or set(fixed) != {LOAD_INPUT}:
            raise ParameterError(Problem("--at", at, "must give the speed and the load, e.g. "
                                         "'speed=1500rpm,load=150Nm'"))
        period = None if sample_period is None else units.parse_quantity(sample_period, "s")
        if period is not None and not period > 0:
            raise ParameterError(Problem("--sample-period", sample_period, "must be a positive time"))
        problems = speed_control.hinf_problems(bandwidth, gamma_factor) if controller.value != "pi" else []
        if problems:
            raise ParameterError(problems)
        with progress_bar("trimming and linearising", format is not OutputFormat.json) as report:
            plant = speed_control.speed_plant(chosen, params, *targets.values(), *fixed.values())
            designs = [design(plant) for name, design in (
                ("pi", lambda p: speed_control.pi_design(p, bandwidth, sample_period_s=period)),
                ("hinf", lambda p: speed_control.hinf_design(p, bandwidth, gamma_factor, sample_period_s=period)))
                if controller.value in (name, "both")]
            runs, metrics, worst = {}, {}, {}
            for index, design in enumerate(designs):
                if report:
                    report(index / len(designs), f"closed loop: {design.name}")
                if robustness:  # the nominal engine is one of the batch's members
                    variations = speed_control.robustness_variations()
                    batch_runs, batch = speed_control.speed_test(chosen, params, design, plant,
                                                                 sample_period_s=period, variations=variations)
                    nominal = int(np.flatnonzero(np.all([f == 1.0 for f in variations.values()], axis=0))[0])
                    runs[design.name] = batch_runs.member(nominal)
                    metrics[design.name] = {k: float(v[nominal]) for k, v in batch.items()}
                    worst[design.name] = batch
                else:
                    runs[design.name], metrics[design.name] = speed_control.speed_test(
                        chosen, params, design, plant, sample_period_s=period)
        stem = f"{chosen.name}-speed-control"
        with results_folder(out, stem, overwrite) as folder:
            files = []
            if folder is not None and plot:
                actuator = plant.actuator
                files = [plotting.speed_control_runs(runs, plant.speed, (float(actuator.min_angle_rad),
                                                                         float(actuator.max_angle_rad)),
                                                     folder / "closed_loop.png"),
                         plotting.loop_bode({d.name: d.loop(plant, period) for d in designs}, folder / "loops.png")]
            _report(plant, designs, metrics, worst, format, [out / stem / path.name for path in files])
    run_guarded(act)


def _worst(batch: dict) -> dict[str, tuple[float, int]]:
    """Each figure's worst value over the engines of a batch that did not stall (not settled, NaN,
    counts as worst) and its member; NaN and -1 where every engine stalled."""
    running = np.isnan(np.asarray(batch["stall_time_s"], float))
    worst = {}
    for key in SHOWN:
        values = np.asarray(batch[key], float)
        if not running.any():
            worst[key] = (float("nan"), -1)
            continue
        member = int(np.argmax(np.where(running, np.where(np.isnan(values), np.inf, values), -np.inf)))
        worst[key] = (float(values[member]), member)
    return worst


def _json(value: float):
    return float(value) if value is not None and np.isfinite(value) else None


def _report(plant, designs, metrics, batches, fmt_: OutputFormat, files: list[Path]):
    from ..control.speed_control import ROBUSTNESS_PARAMETERS, robustness_variations

    variations = robustness_variations()
    worst = {name: _worst(batch) for name, batch in batches.items()}
    stalls = {name: int(np.sum(np.isfinite(batch["stall_time_s"]))) for name, batch in batches.items()}
    if fmt_ is OutputFormat.json:
        print_json({"operating_point": {"states": plant.operating_point.states,
                                        "inputs": plant.operating_point.inputs},
                    "designs": {d.name: {k: _json(v) for k, v in d.notes.items()} for d in designs},
                    "speed_test": {name: {k: _json(v) for k, v in m.items()} for name, m in metrics.items()},
                    "robustness": {name: {"stalled_engines": stalls[name],
                                          "worst": {k: {"value": _json(v), "factors": {
                                              p: float(variations[p][i]) for p in ROBUSTNESS_PARAMETERS}}
                                                    for k, (v, i) in worst[name].items()}}
                                   for name in worst},
                    "files": [str(f) for f in files]})
        return
    point = plant.operating_point
    console.print(f"operating point: {point.states[plant.speed] * 30 / np.pi:.0f} rpm at "
                  f"{point.inputs[plant.load_input]:g} N·m, pedal {np.degrees(point.inputs[plant.pedal]):.2f}°")
    period = designs[0].notes["sample_period_s"]
    if period is not None:
        console.print(f"sampled every {period * 1e3:g} ms: the PI designed for its sampled loop, the margins those "
                      "of the sampled loops")
    rows = [["order", *(d.notes["order"] for d in designs)],
            ["gain margin", *(fmt(d.notes["gain_margin_ratio"]) for d in designs)],
            ["phase margin [°]", *(fmt(d.notes["phase_margin_deg"]) for d in designs)],
            ["crossover [rad/s]", *(fmt(d.notes["crossover_rad_s"]) for d in designs)],
            ["fastest pole [1/s]", *(fmt(float(min(d.controller.poles().real))) for d in designs)]]
    hinf = [d for d in designs if "gamma_ratio" in d.notes]
    for design in hinf:
        notes = design.notes
        console.print(f"H-infinity: optimal γ {notes['optimal_gamma_ratio']:.4g}, used γ {notes['gamma_ratio']:.4g}; "
                      f"designed order {notes['designed_order']} with its fastest pole at "
                      f"{notes['designed_fastest_pole_per_s']:.3g} 1/s, used order {notes['order']} (modes above "
                      f"1000 rad/s residualised; closed loops differ by {notes['reduction_error_ratio']:.2g})")
    console.print(rich_table("designs", ["", *(d.name for d in designs)], [[str(v) for v in row] for row in rows]))
    console.print(rich_table("speed test on the nonlinear engine", ["", *metrics],
                             [[label, *(_shown(m[key], factor, "not settled") for m in metrics.values())]
                              for key, (label, factor) in SHOWN.items()]
                             + [["stalled at [s]", *(_shown(m["stall_time_s"], 1.0, "no") for m in metrics.values())]]))
    if worst:
        def member(index):  # the factors of a batch member
            return "/".join(f"{variations[p][index]:g}" for p in ROBUSTNESS_PARAMETERS) if index >= 0 else "-"
        console.print(rich_table("robustness: the worst of the 27 engines (factors on η_v/inertia/manifold volume) "
                                 "that did not stall",
                                 ["", *worst],
                                 [[label, *(f"{_shown(w[key][0], factor, 'not settled')} ({member(w[key][1])})"
                                            for w in worst.values())] for key, (label, factor) in SHOWN.items()]
                                 + [["engines that stalled", *(str(stalls[name]) for name in worst)]]))
    if files:
        console.print(f"wrote the plots to {files[0].parent}/")


@control_app.command("lambda")
def lambda_loop(preset_name: Annotated[str, typer.Option("--preset", help="An engine with a closed λ loop; "
                                                                         "`enginelab presets` lists them.")]
                = "cng-4hf1",
                at: Annotated[str, typer.Option(help="The operating point: 'speed=1500rpm,load=150Nm'.")]
                = "speed=1500rpm,load=150Nm",
                max_delay: Annotated[str, typer.Option(help="The longest transport delay studied, e.g. '1 s'.")]
                = "2 s",
                pade_order: Annotated[Optional[list[int]], typer.Option(min=1, max=10, help="Padé orders set "
                                                                             "beside the exact delay, 1 to 10 "
                                                                             "(default 1, 2, 3, 5).")] = None,
                config: ConfigOption = None, set_: SetOption = None, out: OutOption = Path("out"),
                overwrite: OverwriteOption = False, plot: PlotOption = True,
                format: FormatOption = OutputFormat.table):
    """The λ loop of an engine preset: its gain and phase margins against the transport delay."""
    from .. import plotting
    from ..analysis.operating_point import trim
    from ..control.lambda_control import LambdaLoop, margins_against_delay

    def act():
        chosen, params = engine_preset(preset_name, config, set_)
        targets, fixed = _operating_conditions(at, chosen)
        longest = units.parse_quantity(max_delay, "s")
        problems = LambdaLoop.engine_problems(chosen, params)
        if not longest > 0:
            problems.append(Problem("--max-delay", max_delay, "must be a positive time"))
        if problems:
            raise ParameterError(problems)
        pedal = chosen.inputs["pedal_angle_rad"]
        point = trim(chosen.system, params, targets, [pedal],
                     {**{k: v for k, v in chosen.operating_point.items() if k != pedal}, **fixed},
                     guess={pedal: chosen.operating_point[pedal]})
        loop = LambdaLoop.of_engine(chosen, params, point)
        table_delays = np.unique(np.append(np.linspace(longest / 10, longest, 10), loop.sensor.transport_delay_s))
        orders = tuple(pade_order or (1, 2, 3, 5))
        margins = margins_against_delay(loop, table_delays, orders)
        stem = f"{chosen.name}-lambda-loop"
        with results_folder(out, stem, overwrite) as folder:
            files = []
            if folder is not None and plot:
                delays = np.linspace(longest / 100, longest, 100)
                files = [plotting.lambda_margins(delays, margins_against_delay(loop, delays, orders),
                                                 loop.sensor.transport_delay_s, loop.delay_margin_s(),
                                                 folder / "lambda_margins.png")]
            _lambda_report(loop, table_delays, margins, format, [out / stem / path.name for path in files])
    run_guarded(act)


def _lambda_report(loop, delays, margins, fmt_: OutputFormat, files: list[Path]):
    summary = {"plant_gain_ratio": loop.plant_gain_ratio, "crossover_rad_s": loop.crossover_rad_s(),
               "delay_margin_s": loop.delay_margin_s(), "sensor_delay_s": loop.sensor.transport_delay_s,
               "sensor_time_s": loop.sensor.sensor_time_s}
    if fmt_ is OutputFormat.json:
        print_json({**summary, "delays_s": delays.tolist(),
                    "margins": {name: {k: [_json(v) for v in values] for k, values in figures.items()}
                                for name, figures in margins.items()},
                    "files": [str(f) for f in files]})
        return
    console.print(f"λ loop: PI K_p {loop.controller.proportional_gain_ratio:g}, T_i "
                  f"{loop.controller.integral_time_s:g} s; plant gain -dλ/dc {loop.plant_gain_ratio:.4g}; sensor "
                  f"lag {loop.sensor.sensor_time_s:g} s; crossover {summary['crossover_rad_s']:.4g} rad/s; unstable "
                  f"from a delay of {summary['delay_margin_s'] * 1e3:.0f} ms")
    for key, label in (("gain_margin_ratio", "gain margin"), ("phase_margin_deg", "phase margin [°]")):
        console.print(rich_table(f"{label} against the transport delay (the sensor's: "
                                 f"{loop.sensor.transport_delay_s * 1e3:g} ms)", ["delay [ms]", *margins],
                                 [[f"{delay * 1e3:g}", *(_shown(figures[key][i], 1.0, "∞")
                                                         for figures in margins.values())]
                                  for i, delay in enumerate(delays)]))
    if files:
        console.print(f"wrote the plot to {files[0].parent}/")
