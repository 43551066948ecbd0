"""The enginelab command run for real, as a user types it (the README's commands as printed:
test_readme_commands.py)."""

import json
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from enginelab_cli import ENV, README_COMMANDS_CHECKED_HERE, readme_args, run, run_fresh

from enginelab.core.results import Result


def test_cycle_prints_tables_and_writes_plots_and_data(tmp_path):
    done = run("cycle", "otto", "--compression-ratio", "11", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    assert "0.616785" in done.stdout  # η = 1 - 11^-0.4, Kiencke & Nielsen's 0.617
    for name in ("otto-pv.png", "otto-ts.png", "otto-states.csv", "otto-processes.csv", "otto.json"):
        assert (tmp_path / "otto" / name).stat().st_size > 0
    assert "wrote 2 plots and the data to" in done.stdout


def test_json_output_is_machine_readable(tmp_path):
    done = run("cycle", "diesel", "--format", "json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["summary"]["thermal_eff"] == pytest.approx(record["summary"]["closed_form_eff"], abs=1e-10)
    assert set(record["states"]) == {"1", "2", "3", "4"}


def test_csv_output_and_temperature_dependent_properties(tmp_path):
    done = run("cycle", "brayton", "--format", "csv", "--table", "states", "--properties", "temperature-dependent",
               "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()  # one table: its header and the four states
    assert lines[0] == "state,p [bar],V [cm³],T [K],s − s₀ [J/(kg·K)]" and len(lines) == 5
    summary = run("cycle", "brayton", "--format", "csv", "--out", str(tmp_path), "--overwrite")
    assert summary.stdout.splitlines()[0] == "quantity,value"


def test_config_file_and_set_overrides(tmp_path):
    config = tmp_path / "engine.toml"
    config.write_text('compression_ratio = 9\ninitial_pressure_pa = "0.8 bar"\n')
    done = run("cycle", "otto", "--config", str(config), "--set", "compression_ratio=11", "--format", "json",
               "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    params = json.loads(done.stdout)["params"]
    assert params["compression_ratio"] == 11.0 and params["initial_pressure_pa"] == pytest.approx(8e4)


def test_compare_overlays_and_plots_figure_2_13(tmp_path):
    done = run("cycle", "compare", "otto", "diesel", "seiliger", "--compression-ratio", "16", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    folder = tmp_path / "compare"
    assert (folder / "compare-pv.png").exists() and (folder / "efficiency-vs-compression.png").exists()
    assert "comparison" in done.stdout and "wrote 3 plots and the data" in done.stdout


@pytest.mark.parametrize("args, message", [
    (["cycle", "otto", "--compression-ratio", "1"], "compression_ratio = 1.0: must be a finite number > 1"),
    (["cycle", "carnot", "--t-hot-k", "250"], "t_hot_k = 250.0: must be > 300.0 K"),
    (["cycle", "diesel", "--set", "initial_pressure_pa=-1 bar"],
     "initial_pressure_pa = -100000.0: must be a finite number > 0"),
    (["cycle", "otto", "--set", "compresion_ratio=9"], "did you mean 'compression_ratio'"),
    (["cycle", "compare", "otto", "sterling"], "did you mean 'stirling'"),
    (["cycle", "otto", "--config", "missing.toml"], "file not found"),
    (["cycle", "otto", "--compression-ratio", "14", "--set", "compression_ratio=12"],
     "--compression-ratio = 14.0: and --set compression_ratio=12 give it twice"),
])
def test_bad_input_exits_2_and_names_the_problem(tmp_path, args, message):
    done = run(*args, "--out", str(tmp_path), cwd=tmp_path)
    assert done.returncode == 2, done.stdout + done.stderr
    assert message in done.stderr


def test_unknown_cycle_is_a_usage_error():
    done = run("cycle", "wankel")
    assert done.returncode == 2 and "wankel" in done.stderr


def test_help_lists_every_parameter_with_its_range():
    done = run("cycle", "seiliger", "--help")
    assert done.returncode == 0
    for field in ("initial_pressure_pa", "compression_ratio", "pressure_ratio", "cutoff_ratio"):
        assert field in done.stdout
    assert "≥ 1" in done.stdout


def test_version():
    done = run("--version")
    assert done.returncode == 0 and done.stdout.startswith("enginelab ")


def test_engine_steady_prints_key_figures_and_writes_data(tmp_path):
    done = run("engine", "--preset", "si-2l", "--scenario", "steady", "--duration-s", "4", "--out", str(tmp_path),
               "--format", "json")
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    kpis = record["kpis"]
    assert record["simulation"]["integrator"] == "rk4" and record["simulation"]["step_s"] == 1e-3
    assert record["settling"]["settled"] is True and record["settling"]["after_s"] > 4.0  # runs of 4 s until then
    assert record["duration_s"] == 4.0 and record["scenario"] == "steady" and record["method"] == "rk4"
    assert kpis["torque_nm"] == pytest.approx(40.0, rel=1e-5)  # steady: engine torque = load
    assert kpis["lambda_ratio"] == pytest.approx(1.0, rel=1e-5)  # the λ loop has taken the map error out, to the
    # resolution of the settling criterion (drift < 1e-4 per second)
    table = pd.read_csv(tmp_path / "si-2l-steady" / "si-2l-steady.csv")
    last = table[table["time_s"] >= table["time_s"].iloc[-1] - 0.5]  # the figures' window
    shaft_power = last["crankshaft.speed_rad_s"] * last["combustion.torque_nm"]
    assert kpis["power_w"] == pytest.approx(shaft_power.mean(), rel=1e-6)  # the time series' own ω T, steady
    assert 200 < kpis["bsfc_kg_j"] * 3.6e9 < 600  # g/kWh at part load
    for name in ("si-2l-steady.csv", "si-2l-steady.png", "si-2l-steady-kpis.json"):
        assert (tmp_path / "si-2l-steady" / name).stat().st_size > 0
    saved = Result.load(tmp_path / "si-2l-steady" / "si-2l-steady-result.npz")  # the whole run, what made it too
    assert saved.kpis == kpis and saved.settling.settled and saved.provenance["preset"] == "si-2l"
    assert saved.provenance["versions"] == record["versions"]
    np.testing.assert_allclose(saved["crankshaft.speed_rad_s"], table["crankshaft.speed_rad_s"], rtol=1e-15)


def test_engine_writes_its_time_series_as_parquet(tmp_path):
    import pandas as pd

    done = run("engine", "--preset", "idle-4", "--scenario", "tip-in", "--duration-s", "2", "--data", "parquet",
               "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    series = pd.read_parquet(tmp_path / "idle-4-tip-in" / "idle-4-tip-in.parquet")
    assert series["time_s"].iloc[-1] == pytest.approx(2.0) and (series["crankshaft.speed_rad_s"] > 150).all()


def test_engine_with_a_scenario_file_and_overrides(tmp_path):
    plan = tmp_path / "plan.toml"
    plan.write_text('duration_s = 0.3\n[inputs]\n"throttle.angle_rad" = [[0.0, "9 deg"], [0.1, "11 deg"]]\n')
    done = run("engine", "--preset", "crossley-cook", "--scenario", str(plan), "--set", "crankshaft.inertia_kg_m2=0.2",
               "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    assert "speed [rpm]" in done.stdout and "last 0.3 s" in done.stdout  # the window is the whole run
    record = json.loads((tmp_path / "crossley-cook-plan" / "crossley-cook-plan-kpis.json").read_text())
    assert record["scenario_file"] == str(plan.resolve()) and record["overrides"] == {"crankshaft.inertia_kg_m2": "0.2"}


@pytest.mark.parametrize("args, message", [
    (["engine", "--preset", "si2l"], "did you mean 'si-2l'"),
    (["engine", "--set", "manifold.volume_m3=-1"], "manifold.volume_m3 = -1.0: must be a finite number > 0"),
    (["engine", "--set", "manfold.volume_m3=1"], "did you mean 'manifold'"),
    (["engine", "--scenario", "tipin"], "did you mean 'tip-in'"),
    (["engine", "--duration-s", "1e9"], "would take 1e+12 steps of 0.001; a run takes at most 1e+08"),
    (["engine", "--duration-s", "nan"], "duration_s = nan: must be a finite number > 0"),
])
def test_engine_bad_input_exits_2(tmp_path, args, message):
    done = run(*args, "--out", str(tmp_path))
    assert done.returncode == 2, done.stdout + done.stderr
    assert message in done.stderr


def test_a_scenario_file_with_a_bad_schedule_or_a_duration_option_exits_2(tmp_path):
    plan = tmp_path / "plan.yaml"
    plan.write_text('duration_s: 2.0\ninputs:\n  idle.pedal_angle_rad: []\n')
    done = run("engine", "--scenario", str(plan), "--out", str(tmp_path))
    assert done.returncode == 2 and "inputs.idle.pedal_angle_rad = []: must be a constant, or a list" in done.stderr
    plan.write_text('duration_s: 2.0\n')
    done = run("engine", "--scenario", str(plan), "--duration-s", "3", "--out", str(tmp_path))
    assert done.returncode == 2 and "--duration-s = 3.0: applies to a built-in scenario" in done.stderr


def test_engine_idle_scenario_holds_the_idle_speed(tmp_path):
    done = run("engine", "--scenario", "idle", "--duration-s", "8", "--format", "json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    kpis = json.loads(done.stdout)["kpis"]
    assert kpis["speed_rad_s"] * 30 / np.pi == pytest.approx(800.0, rel=0.01)
    assert kpis["torque_nm"] == pytest.approx(20.0, rel=0.01)  # 5 N·m plus the 15 N·m step
    refused = run("engine", "--preset", "crossley-cook", "--scenario", "idle", "--out", str(tmp_path))
    assert refused.returncode == 2 and "no idle-speed control" in refused.stderr


def test_presets_lists_every_kind_with_sources_and_licences():
    done = run("presets", "--format", "json")
    assert done.returncode == 0, done.stderr
    listed = {(row["kind"], row["preset"]): row for row in json.loads(done.stdout)}
    assert {name for kind, name in listed if kind == "engine"} == {
        "crossley-cook", "si-2l", "cng-4hf1", "turbo-diesel-bf6m1015", "idle-4", "si-2l-egr"}
    assert {kind for kind, _ in listed} == {"engine", "vehicle", "cylinder", "free-piston"}
    assert listed["engine", "si-2l"]["illustrative"] is True
    assert listed["engine", "crossley-cook"]["illustrative"] is False
    assert listed["engine", "si-2l"]["builds"] == "si_engine" and "idle" in listed["engine", "si-2l"]["scenario"]
    assert listed["vehicle", "midsize-6at"]["scenario"] == "wltc_class3b"  # enginelab drive's default cycle
    assert all(row["source"] and row["licence"] and row["description"] for row in listed.values())
    table = run("presets")
    assert table.returncode == 0 and "free-piston" in table.stdout and "Licence" in table.stdout


def test_presets_of_one_kind_and_a_mistyped_kind():
    done = run("presets", "--kind", "free-piston", "--format", "json")
    assert done.returncode == 0, done.stderr
    [gasifier] = json.loads(done.stdout)
    assert (gasifier["preset"], gasifier["kind"], gasifier["builds"]) == ("me-240-gasifier", "free-piston",
                                                                          "FreePistonModel")
    assert gasifier["file"] == "data/free_pistons/me-240-gasifier.yaml" and "ME-240" in gasifier["source"]
    vehicles = run("presets", "--kind", "vehicle", "--format", "csv")
    assert vehicles.returncode == 0 and vehicles.stdout.splitlines()[0].startswith("preset,kind,builds,file,")
    assert {line.split(",")[1] for line in vehicles.stdout.splitlines()[1:]} == {"vehicle"}
    mistyped = run("presets", "--kind", "vehicles")
    assert mistyped.returncode == 2 and "--kind = 'vehicles'" in mistyped.stderr
    assert "did you mean 'vehicle'" in mistyped.stderr and "free-piston" in mistyped.stderr
    refused = run("presets", "--preset", "si-2l", "--kind", "cylinder")
    assert refused.returncode == 2 and "--kind = 'cylinder'" in refused.stderr


def test_a_presets_parameters_are_listed_with_units_bounds_and_origin():
    done = run("presets", "--preset", "si-2l", "--format", "json")
    assert done.returncode == 0, done.stderr
    listed = json.loads(done.stdout)
    rows = {row["parameter"]: row for row in listed["parameters"]}
    volume = rows["manifold.volume_m3"]  # "2.0 L" in the preset's file
    assert (volume["value"], volume["unit"], volume["origin"]) == (0.002, "m³", "the preset's file")
    assert rows["combustion.lower_heating_value_j_kg"]["origin"] == "the fuel table"
    assert rows["crankshaft.friction_nm_s"]["origin"] == "the component's default"
    assert rows["crankshaft.inertia_kg_m2"]["allowed"] == "a finite number > 0"
    assert "idle" in listed["scenarios"] and set(listed["inputs"]) >= {"idle.pedal_angle_rad"}
    crossley = json.loads(run("presets", "--preset", "crossley-cook", "--format", "json").stdout)
    assert "idle" not in crossley["scenarios"]
    table = run("presets", "--preset", "idle-4")
    assert table.returncode == 0 and "air.map_volumetric_eff" in table.stdout


def test_a_diverging_run_exits_1_naming_the_state_and_time(tmp_path):
    """A crankshaft inertia of 1e-7 kg·m² makes the 1 ms RK4 step unstable."""
    done = run("engine", "--preset", "crossley-cook", "--set", "crankshaft.inertia_kg_m2=1e-7", "--duration-s", "1",
               "--out", str(tmp_path))
    assert done.returncode == 1
    assert "diverged (not finite) at t = " in done.stderr and "state " in done.stderr


def test_engine_method_option_runs_euler_and_refuses_unknown_methods(tmp_path):
    done = run("engine", "--preset", "idle-4", "--method", "euler", "--duration-s", "8", "--out", str(tmp_path),
               "--format", "json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["kpis"]["torque_nm"] == pytest.approx(10.0, rel=1e-2)  # the idle point's load
    done = run("engine", "--preset", "idle-4", "--method", "rk45", "--out", str(tmp_path / "other"))
    assert done.returncode == 2 and "method = 'rk45'" in done.stderr and "rk4" in done.stderr


def test_help_version_and_presets_do_not_import_jax():
    """They answer without loading JAX (which takes most of a second)."""
    script = ("import sys\nfrom enginelab.cli import app\n"
              "for args in (['--help'], ['--version'], ['presets'], ['engine', '--help'], ['cycle', '--help'],"
              " ['cycle', 'otto', '--help'], ['cycle', 'compare', '--help']):\n"
              "    try:\n        app(args, prog_name='enginelab')\n    except SystemExit as exit:\n"
              "        assert exit.code == 0, (args, exit.code)\n"
              "print('jax' in sys.modules)\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=ENV)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "False"


def test_the_compilation_cache_survives_corruption_and_can_be_turned_off(tmp_path):
    cache = tmp_path / "cache"
    args = ("engine", "--preset", "idle-4", "--duration-s", "2", "--format", "json", "--out", str(tmp_path),
            "--overwrite")
    first = run_fresh(*args, env={"ENGINELAB_CACHE_DIR": str(cache)})
    assert first.returncode == 0, first.stderr
    entries = [p for p in cache.rglob("*") if p.is_file()]
    assert entries, "the run's compilation was not cached"
    for entry in entries:
        entry.write_bytes(b"not a compiled program")
    again = run_fresh(*args, env={"ENGINELAB_CACHE_DIR": str(cache)})
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout)["kpis"] == json.loads(first.stdout)["kpis"]
    off = run_fresh(*args, env={"ENGINELAB_CACHE_DIR": "off"}, cwd=tmp_path)
    assert off.returncode == 0, off.stderr


def _strict(text):
    """JSON as the standard defines it: NaN and Infinity are not numbers there."""
    def refuse(constant):
        raise ValueError(f"{constant} is not JSON")
    return json.loads(text, parse_constant=refuse)


def test_a_stalling_engine_says_when_and_reports_no_running_figures(tmp_path):
    done = run("engine", "--preset", "crossley-cook", "--scenario", "load-step", "--format", "json",
               "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    record = _strict(done.stdout)
    assert 3.0 < record["stalled_at_s"] < 4.0
    assert set(record["kpis"]) == {"manifold_pressure_pa"} and "stalled at t" in record["absent"]["speed_rad_s"]
    assert _strict((tmp_path / "crossley-cook-load-step" / "crossley-cook-load-step-kpis.json").read_text()) == record
    table = run("engine", "--preset", "crossley-cook", "--scenario", "load-step", "--out", str(tmp_path / "again"))
    speed_row = next(line for line in table.stdout.splitlines() if "speed [rpm]" in line)
    assert "stalled at t [s]" in table.stdout and speed_row.split("│")[2].strip() == "—"  # no speed, no -5013 rpm
    csv_rows = run("engine", "--preset", "crossley-cook", "--scenario", "load-step", "--format", "csv", "--out",
                   str(tmp_path / "csv")).stdout.splitlines()
    assert "speed [rpm]," in csv_rows  # an empty field: no figure


def test_no_plot_writes_the_data_without_plots(tmp_path):
    engine_out, cycle_out = tmp_path / "engine", tmp_path / "cycle"
    done = run("engine", "--preset", "idle-4", "--duration-s", "2", "--no-plot", "--out", str(engine_out))
    assert done.returncode == 0, done.stderr
    assert (engine_out / "idle-4-steady" / "idle-4-steady.csv").exists() and not list(engine_out.rglob("*.png"))
    done = run("cycle", "otto", "--no-plot", "--out", str(cycle_out))
    assert done.returncode == 0, done.stderr
    assert (cycle_out / "otto" / "otto.json").exists() and not list(cycle_out.rglob("*.png"))
    assert "wrote the data to" in done.stdout


#: a guard against a process that never ends, not a measure of "at once": a Ctrl-C that works
#: ends the process within a second whatever the machine; one that fails leaves it running its 600 s
HANG_GUARD_S = 300.0


def _wait_for_jax_import(process):
    """Read ``python -X importtime``'s lines on stderr until one reports a module of JAX imported:
    JAX's import is then under way (or, on a fast machine, just done)."""
    for line in process.stderr:
        if re.search(r"\|\s+jax(\.|$)", line.rstrip()):
            return
    raise AssertionError("the process ended before it imported JAX")


def _wait_for_run_folder(process, parent):
    """Poll until the run has opened its staging folder in ``parent`` (after its input is checked,
    before it compiles and runs): from there on a Ctrl-C meets the compilation or the run."""
    import time

    deadline = time.monotonic() + HANG_GUARD_S
    while not list(parent.glob(".*.partial")):
        assert process.poll() is None, "the process ended before it opened its run folder"
        assert time.monotonic() < deadline, "no run folder was opened"
        time.sleep(0.01)


@pytest.mark.parametrize("phase", ["importing JAX", "compiling or running"])
def test_ctrl_c_ends_a_run_at_once_with_exit_code_130(tmp_path, phase):
    """While importing JAX, compiling or running: the process ends with 130 (stopped, not finished)
    and without the unfinished run folder. The signal is sent once the process has reached a known
    point (a JAX module imported, seen on ``-X importtime``'s stderr; the run's staging folder
    made), so the test does not depend on the machine's speed; the run would take minutes."""
    import signal

    process = subprocess.Popen([sys.executable, *(["-X", "importtime"] if phase == "importing JAX" else []),
                                "-m", "enginelab", "engine", "--scenario", "tip-in", "--duration-s", "600",
                                "--out", str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env={**ENV, "ENGINELAB_CACHE_DIR": "off"})
    try:
        if phase == "importing JAX":
            _wait_for_jax_import(process)
        else:
            _wait_for_run_folder(process, tmp_path)
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=HANG_GUARD_S)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    # the handler is in place before JAX is imported (the command line loads without it): 130
    assert process.returncode == 130, stderr[-2000:]
    assert "interrupted" in stderr.splitlines(), stderr[-2000:]
    assert not list(tmp_path.rglob("*")), "the unfinished run left files"


def test_drive_quasi_static_prints_fuel_and_writes_its_files(hwfet_at_preset_mass):
    tmp_path, record = hwfet_at_preset_mass
    assert record["kpis"]["distance_m"] == pytest.approx(16.5e3, rel=0.01) and 3 < record["kpis"]["fuel_l_100km"] < 8
    folder = tmp_path / "midsize-6at-hwfet-quasi-static"
    for name in ("midsize-6at-hwfet-quasi-static.csv", "midsize-6at-hwfet-quasi-static-kpis.json",
                 "midsize-6at-hwfet-quasi-static-trace.png", "midsize-6at-hwfet-quasi-static-operating-points.png",
                 "midsize-6at-hwfet-quasi-static-histograms.png"):
        assert (folder / name).stat().st_size > 0
    gears = record["time_in_gear_s"]
    assert sum(gears.values()) == pytest.approx(765.0) and gears["5"] + gears["6"] > 0.7 * 765.0  # a highway cycle
    assert len(pd.read_csv(folder / "midsize-6at-hwfet-quasi-static.csv")) == 765
    saved = Result.load(folder / "midsize-6at-hwfet-quasi-static-result.npz")
    assert saved.kpis == record["kpis"] and saved.audit == record["energy_audit_j"]
    assert saved.provenance["mode"] == "quasi-static" and saved.provenance["cycle"] == "hwfet"


@pytest.mark.parametrize("args, names", [
    (["--cycle", "wltp"], "cycle = 'wltp'"),
    (["--vehicle", "car"], "vehicle = 'car'"),
    (["--set", "gearbox.gear_ratio=[4, 0, 1]"], "gearbox.gear_ratio"),
    (["--set", "body.mass_kg=-5"], "body.mass_kg"),
    (["--engine", "diesel"], "engine = 'diesel'"),
    (["--engine", "mean-value"], "engine_preset"),  # midsize-6at carries no mean-value engine
    (["--vehicle", "luo-tracked-vehicle"], "mode = 'quasi-static'"),  # a mean-value engine runs forward only
    (["--cycle", "wot"], "mode = 'quasi-static'"),
])
def test_drive_refuses_bad_input_naming_it(args, names, tmp_path):
    done = run("drive", "--mode", "quasi-static", "--out", str(tmp_path), *args)
    assert done.returncode == 2 and names in done.stderr, done.stderr


@pytest.mark.parametrize("options, names", [
    ("  converter_fluid: true\n", "options = 'converter_fluid'"),  # an automated manual has no converter
    ("  tyre_slip: yes please\n", "options.tyre_slip = 'yes please'"),
])
def test_drive_refuses_a_vehicle_file_with_an_option_it_has_not(options, names, tmp_path):
    path = tmp_path / "odd.yaml"
    path.write_text(f"name: odd\nextends: fastsim-2012-ford-fusion\noptions:\n{options}")
    done = run("drive", "--vehicle", str(path), "--mode", "quasi-static", "--out", str(tmp_path))
    assert done.returncode == 2 and names in done.stderr, done.stderr


def test_drive_refuses_a_cycle_file_with_a_nan(tmp_path):
    path = tmp_path / "route.csv"
    path.write_text("time [s],speed [km/h]\n0,0\n1,nan\n2,5\n")
    done = run("drive", "--cycle", str(path), "--mode", "quasi-static", "--out", str(tmp_path))
    assert done.returncode == 2 and "row" in done.stderr, done.stderr


def test_drive_takes_a_vehicle_file_that_extends_a_preset_and_writes_parquet(tmp_path):
    path = tmp_path / "heavier.toml"
    path.write_text('name = "heavier-fusion"\nextends = "fastsim-2012-ford-fusion"\n\n'
                    '[parameters.body]\nmass_kg = "1944 kg"\n')
    base = run("drive", "--vehicle", "fastsim-2012-ford-fusion", "--cycle", "udds", "--mode", "quasi-static",
               "--format", "json", "--out", str(tmp_path / "base"), "--no-plot")
    done = run("drive", "--vehicle", str(path), "--cycle", "udds", "--mode", "quasi-static", "--format", "json",
               "--out", str(tmp_path), "--data", "parquet", "--no-plot")
    assert base.returncode == 0 and done.returncode == 0, done.stderr
    heavier, standard = json.loads(done.stdout)["kpis"], json.loads(base.stdout)["kpis"]
    assert heavier["fuel_kg"] > 1.05 * standard["fuel_kg"]  # 300 kg more to speed up and roll
    frame = pd.read_parquet(tmp_path / "heavier-fusion-udds-quasi-static" / "heavier-fusion-udds-quasi-static.parquet")
    assert len(frame) == 1369 and frame["fuel_flow_kg_s"].min() > 0.0  # the engine runs for the accessories


def test_drive_refuses_a_vehicle_file_without_its_mass(tmp_path):
    path = tmp_path / "car.yaml"
    path.write_text("assembly: automatic_vehicle\nfuel: gasoline\nparameters:\n  body:\n"
                    "    drag_coefficient_ratio: 0.3\n    frontal_area_m2: 2.2\n")
    done = run("drive", "--vehicle", str(path), "--mode", "quasi-static", "--out", str(tmp_path))
    assert done.returncode == 2 and "body.mass_kg" in done.stderr and "missing" in done.stderr, done.stderr


def test_linearize_trims_prints_the_model_and_writes_its_files(tmp_path):
    done = run("linearize", "--preset", "cng-4hf1", "--at", "speed=1500rpm,load=150Nm", "--arifin", "--format",
               "json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["operating_point"]["states"]["crankshaft.speed_rad_s"] == pytest.approx(50 * np.pi, rel=1e-9)
    speed = record["state_names"].index("crankshaft.speed_rad_s")
    load = record["input_names"].index("crankshaft.load_torque_nm")
    assert record["B"][speed][load] == pytest.approx(-1 / 0.6, rel=1e-12)  # -1/J, J = 0.6 kg·m²
    assert "ecu.lambda_error_integral_s" in record["kinks"]  # λ = 1, the corner of min(fuel, air / L_st)
    paper = {row["entry"]: row for row in record["arifin"]}
    assert paper["B[N, Γ_load]"]["ratio"] == pytest.approx(-1.0) and paper["C[Γ_eng, m_c]"]["exact"] is None
    for name in ("cng-4hf1-linear.npz", "cng-4hf1-linear.mat", "cng-4hf1-linear.json", "step.png", "bode.png"):
        assert (tmp_path / "cng-4hf1-linear" / name).stat().st_size > 0
    assert record["structure"]["controllability_gramian_condition"] is None  # rank 2 of 6: infinite
    bad = run("linearize", "--at", "speed=1500rpm,load=150 furlongs", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "--at load = '150 furlongs'" in bad.stderr


def test_control_lambda_prints_the_margins_against_the_delay_and_plots_them(tmp_path):
    done = run("control", "lambda", "--max-delay", "2s", "--format", "json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    assert 1.0 < record["delay_margin_s"] < 2.0  # the longest delay studied is past it: a gain margin below 1
    assert record["margins"]["exact"]["gain_margin_ratio"][-1] < 1 < record["margins"]["pade 1"]["gain_margin_ratio"][0]
    assert (tmp_path / "cng-4hf1-lambda-loop" / "lambda_margins.png").stat().st_size > 10_000
    bad = run("control", "lambda", "--max-delay", "-1s", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "--max-delay" in bad.stderr


def test_control_speed_designs_runs_the_closed_loop_and_plots_it(tmp_path):
    done = run(*readme_args(README_COMMANDS_CHECKED_HERE[0]), "--format", "json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    design = record["designs"]["H-infinity"]
    assert design["designed_fastest_pole_per_s"] < -1e7 < -1000 < design["fastest_pole_per_s"]
    assert design["phase_margin_deg"] > 60
    test = record["speed_test"]["H-infinity"]
    assert 0 < test["load_drop_rad_s"] < 20 and test["stall_time_s"] is None  # JSON null: it did not stall
    for name in ("closed_loop.png", "loops.png"):
        assert (tmp_path / "cng-4hf1-speed-control" / name).stat().st_size > 10_000
    bad = run("control", "speed", "--at", "speed=1500rpm", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "must give the speed and the load" in bad.stderr
    bad = run("control", "speed", "--gamma-factor", "0.5", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "gamma_factor" in bad.stderr
