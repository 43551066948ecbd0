"""``enginelab free-piston``: the gasifier's figures in the report's units, its plots, its refusals."""

import json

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
