"""``enginelab free-piston``: the gasifier's figures in the report's units, its plots, its refusals."""

import json

import pytest
from enginelab_cli import README_COMMANDS_CHECKED_HERE, readme_args, run

from enginelab.units import INCH_M, PSI_PA

COMMAND = README_COMMANDS_CHECKED_HERE[2]


def test_free_piston_run_prints_table_two_s_figures_and_writes_its_plots(tmp_path):
    done = run(*readme_args(COMMAND), "--format", "json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    figures = report["figures"]
    assert report["combustion_model"] == 2 and report["settled_from_cycle"] is not None
    assert 0.0 < figures["idp_m"] < figures["odp_m"] < 5.2 * INCH_M
    assert 40 * PSI_PA < figures["receiver_pressure_pa"] < 52 * PSI_PA
    folder = tmp_path / "free-piston-model-2"
    assert {p.name for p in folder.iterdir()} == {"motion.png", "pv.png", "settling.png", "cycles.csv"}
    rows = (folder / "cycles.csv").read_text().splitlines()
    assert len(rows) == 151 and rows[0].startswith("cycle,idp_m,odp_m")


def test_free_piston_run_refuses_bad_input_at_once_and_reports_a_limit_hit(tmp_path):
    refused = run("free-piston", "run", "--combustion-model", "3", "--cycles", "5", "--set", "piston_mass_kg=0",
                  "--set", "piston_mas_kg=3", "--out", str(tmp_path))
    assert refused.returncode == 2
    for part in ("--combustion-model = 3", "--cycles = 5", "did you mean 'piston_mass_kg'", "piston_mass_kg = 0.0"):
        assert part in refused.stderr, part
    failed = run("free-piston", "run", "--set", "fuel_per_cycle_kg=0.1g", "--out", str(tmp_path))
    assert failed.returncode == 1
    assert "position_m = 0.1321 m (5.200 in): the pistons hit the outer mechanical limit at t = " in failed.stderr
    assert not (tmp_path / "free-piston-model-2").exists()


def test_free_piston_run_takes_a_free_piston_preset_by_name(tmp_path):
    refused = run("free-piston", "run", "--preset", "me-240-gasifer", "--out", str(tmp_path))
    assert refused.returncode == 2 and "preset = 'me-240-gasifer'" in refused.stderr
    assert "did you mean 'me-240-gasifier'" in refused.stderr
    engine = run("free-piston", "run", "--preset", "si-2l", "--out", str(tmp_path))
    assert engine.returncode == 2 and "kind 'engine' and 'cylinder'" in engine.stderr


def test_free_piston_sweep_tabulates_and_plots_the_running_along_a_parameter(tmp_path):
    """ME-240 Figure 8: the running against the viscous friction coefficient; more friction, less
    gas horsepower. A load the pistons cannot carry is a row with no figures and the reason."""
    done = run("free-piston", "sweep", "--parameter", "viscous_friction_n_s_m", "--values",
               "0lbf*s/in,0.1lbf*s/in,0.2lbf*s/in", "--cycles", "150", "--format", "json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["unit"] == "lbf·s/in"
    rows = report["rows"]
    assert [row["viscous_friction_n_s_m [lbf·s/in]"] for row in rows] == pytest.approx([0.0, 0.1, 0.2])
    power = [row["gas horsepower [hp]"] for row in rows]
    assert power[0] > power[1] > power[2] and all(row["note"] == "" for row in rows)
    assert all(row["largest multiplier"] < 1.0 for row in rows)
    folder = tmp_path / "free-piston-sweep-viscous_friction_n_s_m"
    assert {p.name for p in folder.iterdir()} == {"sweep.png", "sweep.csv"}
    table = run("free-piston", "sweep", "--parameter", "fuel_per_cycle_kg", "--values", "0.05g,0.1g", "--cycles",
                "150", "--no-plot", "--out", str(tmp_path))
    assert table.returncode == 0, table.stderr
    assert ("at 0.1 g: settling from the air start: the pistons hit the outer mechanical limit"
            in " ".join(table.stdout.split()))  # as the terminal wraps it


def test_free_piston_sweep_refuses_bad_options_at_once(tmp_path):
    refused = run("free-piston", "sweep", "--parameter", "fuel_per_cyle_kg", "--values", "1g", "--curve",
                  "coulomb_friction_n=100lbf,-5lbf", "--delivery-pressure", "46", "--out", str(tmp_path))
    assert refused.returncode == 2
    for part in ("--parameter = 'fuel_per_cyle_kg'", "did you mean 'fuel_per_cycle_kg'",
                 "--curve (coulomb_friction_n) = -", "--delivery-pressure = '46': needs its unit"):
        assert part in refused.stderr, part
    held = run("free-piston", "sweep", "--parameter", "fuel_per_cycle_kg", "--values", "0.04g",
               "--delivery-pressure", "46psi", "--curve", "timing_dead_band_m=0in", "--out", str(tmp_path))
    assert held.returncode == 2
    assert "the fuel is what it trims" in held.stderr and "without the settling runs' dead band" in held.stderr
