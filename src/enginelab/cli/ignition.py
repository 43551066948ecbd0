"""``enginelab ignition-control``: a crank-angle cylinder's ignition angle moved cycle by cycle to
hold CA50, with and without cycle-to-cycle variation."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from ..errors import ParameterError, Problem
from .common import (
    FormatOption,
    OutOption,
    OutputFormat,
    OverwriteOption,
    PlotOption,
    app,
    console,
    print_csv,
    print_json,
    quantity_option,
    results_folder,
    rich_table,
    run_guarded,
)


@app.command("ignition-control")
def ignition_control(preset_name: Annotated[str, typer.Option("--preset", help="A premixed (SI) cylinder; "
                                                                              "`enginelab presets --kind cylinder`.")]
                     = "si-2l",
                     target: Annotated[str, typer.Option(help="CA50 to hold, after firing TDC.")] = "8deg",
                     gain: Annotated[float, typer.Option(help="Degrees of ignition per degree of CA50 error and "
                                                             "cycle.")] = 0.1,
                     cycles: Annotated[int, typer.Option(help="Cycles run.")] = 100,
                     start_sigma: Annotated[str, typer.Option(help="Standard deviation of each cycle's burn start "
                                                                   "(cycle-to-cycle variation).")] = "2deg",
                     duration_sigma: Annotated[float, typer.Option(help="Standard deviation of the log of each "
                                                                         "cycle's burn duration.")] = 0.1,
                     seed: Annotated[int, typer.Option(help="Seed of the variation.")] = 0,
                     out: OutOption = Path("out"), overwrite: OverwriteOption = False, plot: PlotOption = True,
                     format: FormatOption = OutputFormat.table):
    """Hold CA50 by moving the ignition angle cycle by cycle (Kiencke & Nielsen Figure 3.13): the loop
    without variation and with seeded cycle-to-cycle variation of the burn, figures and a plot."""
    def act():
        from .. import plotting
        from ..control import ignition_control as ic
        from ..presets.cylinders import cylinder_preset

        chosen = cylinder_preset(preset_name)
        if not chosen.model.premixed:
            raise ParameterError(Problem("--preset", preset_name, "must be a spark-ignited (premixed) cylinder"))
        base = dict(target_ca50_rad=quantity_option(target, "rad", "--target", "8deg"), gain_ratio=gain,
                    cycles=cycles, seed=seed)
        varied = ic.IgnitionControl(**base, start_sigma_rad=quantity_option(start_sigma, "rad", "--start-sigma",
                                                                            "2deg"),
                                    duration_sigma_ratio=duration_sigma)
        runs = {"without variation": ic.run(chosen.model, chosen.params, chosen.conditions, ic.IgnitionControl(**base)),
                "with variation": ic.run(chosen.model, chosen.params, chosen.conditions, varied)}
        stem = f"{chosen.name}-ignition-control"
        with results_folder(out, stem, overwrite) as folder:
            files = [plotting.ignition_control(runs, varied.target_ca50_rad, folder / "ignition_control.png")] \
                if folder is not None and plot else []
            _report(runs, varied, format, [out / stem / f.name for f in files])
    run_guarded(act)


def _report(runs: dict, loop, fmt_: OutputFormat, files: list[Path]):
    """The second half of each run: CA50's mean and spread, the ignition's, and the IMEP's
    coefficient of variation."""
    summary = {}
    for label, result in runs.items():
        run = result.cycles
        late = slice(len(run["ca50_rad"]) // 2, None)
        imep = run["net_imep_pa"][late]
        summary[label] = {"ca50_mean_rad": float(np.mean(run["ca50_rad"][late])),
                          "ca50_std_rad": float(np.std(run["ca50_rad"][late])),
                          "ignition_mean_rad": float(np.mean(run["ignition_rad"][late])),
                          "ignition_std_rad": float(np.std(run["ignition_rad"][late])),
                          "imep_cov_ratio": float(np.std(imep) / np.mean(imep))}
    if fmt_ is OutputFormat.json:
        print_json({"target_ca50_rad": loop.target_ca50_rad, "gain_ratio": loop.gain_ratio, "summary": summary,
                    "runs": {k: {n: v.tolist() for n, v in run.cycles.items()} for k, run in runs.items()},
                    "files": [str(f) for f in files]})
        return
    header = ["run (second half)", "CA50 mean [°]", "CA50 std [°]", "ignition mean [°]", "ignition std [°]",
              "IMEP COV [%]"]
    rows = [[label, math.degrees(s["ca50_mean_rad"]), math.degrees(s["ca50_std_rad"]),
             math.degrees(s["ignition_mean_rad"]), math.degrees(s["ignition_std_rad"]), 100 * s["imep_cov_ratio"]]
            for label, s in summary.items()]
    if fmt_ is OutputFormat.csv:
        print_csv(header, rows)
        return
    console.print(rich_table(f"ignition control: CA50 held at {math.degrees(loop.target_ca50_rad):g}° with gain "
                             f"{loop.gain_ratio:g}", header, rows))
    if files:
        console.print(f"wrote {', '.join(str(f) for f in files)}")
