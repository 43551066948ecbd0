"""``enginelab cylinder`` run as a user runs it: the figures, the plots and the refusals."""

import json
import math

import pandas as pd
import pytest
from enginelab_cli import README_COMMANDS_CHECKED_HERE, readme_args, run


def test_cylinder_prints_its_figures_and_writes_plots_and_the_trace(tmp_path):
    done = run("cylinder", "--speed", "3000rpm", "--load", "0.8bar", "--format", "json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    kpis, engine = record["kpis"], record["engine"]
    assert record["preset"] == "si-2l" and record["settled"] and abs(kpis["first_law_residual_frac"]) < 1e-5
    assert record["conditions"]["intake_pressure_pa"] == 0.8e5
    # four cylinders' mean gas torque is the net IMEP's, T = imep V_d / 4π (eq. 3.10); the brake
    # torque the BMEP's
    assert engine["displacement_m3"] == pytest.approx(4 * math.pi / 4 * 0.086 ** 3, rel=1e-12)
    per_mep = engine["displacement_m3"] / (4 * math.pi)
    assert engine["mean_gas_torque_nm"] == pytest.approx(kpis["net_imep_pa"] * per_mep, rel=1e-4)
    assert engine["brake_torque_nm"] == pytest.approx((kpis["net_imep_pa"] - kpis["fmep_pa"]) * per_mep, rel=1e-12)
    folder = tmp_path / "si-2l-cylinder"
    for name in ("pressure.png", "burn.png", "torque.png"):
        assert (folder / name).stat().st_size > 10_000
    trace = pd.read_csv(folder / "cycle.csv")
    assert trace["crank_angle_deg"].iloc[0] == -360 and trace["crank_angle_deg"].iloc[-1] == 360
    assert trace["pressure_pa"].max() == pytest.approx(kpis["peak_pressure_pa"], rel=1e-6)  # 6 digits


def test_a_diesel_cylinders_load_is_its_fuel_and_a_motored_one_has_no_bsfc(tmp_path):
    done = run("cylinder", "--preset", "turbo-diesel-bf6m1015", "--load", "0mg", "--format", "json", "--no-plot",
               "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["conditions"]["fuel_per_cycle_kg"] == 0.0 and record["engine"]["cylinders"] == 6
    assert record["kpis"]["bsfc_kg_j"] is None and record["kpis"]["bmep_pa"] < 0  # JSON null, not NaN
    # a motored cycle places no burn, and its start state repeats itself (no burned gas to divide by)
    assert {"ca50_rad", "start_of_combustion_rad"} <= set(record["absent"]) and record["kpis"]["ca50_rad"] is None
    assert record["settled"] is True and record["warnings"] == []
    table = run("cylinder", "--preset", "turbo-diesel-bf6m1015", "--load", "0mg", "--no-plot", "--out",
                str(tmp_path), "--overwrite")
    assert next(line for line in table.stdout.splitlines() if "BSFC" in line).split("│")[2].strip() == "—"


def test_cylinder_refuses_bad_options_and_parameters_naming_them(tmp_path):
    bad = run("cylinder", "--ignition", "-150deg", "--out", str(tmp_path))
    assert bad.returncode == 2 and "ignition_rad" in bad.stderr and "inlet valve closing" in bad.stderr
    bad = run("cylinder", "--set", "bore_mm=86", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "bore_mm" in bad.stderr and "bore_m" in bad.stderr
    bad = run("cylinder", "--load", "0.6 furlongs", "--firing-order", "1-2-3", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "--load" in bad.stderr
    bad = run("cylinder", "--firing-order", "1-2-2-4", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "each cylinder 1..4 once" in bad.stderr
    bad = run("cylinder", "--preset", "turbo-diesel-bf6m1015", "--lambda", "1.2", "--out", str(tmp_path),
              "--overwrite")
    assert bad.returncode == 2 and "--lambda" in bad.stderr and "premixed" in bad.stderr
    bad = run("cylinder", "--preset", "si-2", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "si-2l" in bad.stderr
    for option, value in (("--speed", "2000"), ("--load", "0.6"), ("--ignition", "-25")):  # not read as SI
        bad = run("cylinder", option, value, "--out", str(tmp_path), "--overwrite")
        assert bad.returncode == 2 and f"{option} = '{value}': needs its unit" in bad.stderr
    failed = run("cylinder", "--set", "bore_m=0.1mm", "--no-plot", "--out", str(tmp_path), "--overwrite")
    assert failed.returncode == 1 and "diverged" in failed.stderr and "°" in failed.stderr


def test_a_diesel_given_more_fuel_than_its_air_burns_burns_what_the_air_can(tmp_path):
    done = run("cylinder", "--preset", "turbo-diesel-bf6m1015", "--load", "400mg", "--no-plot", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    assert "the charge is rich" in done.stdout
    burnt = next(line for line in done.stdout.splitlines() if "fuel burnt" in line).split("│")[2]
    lam = next(line for line in done.stdout.splitlines() if "λ of the trapped" in line).split("│")[2]
    assert float(lam) < 1.0 and float(burnt) == pytest.approx(100 * float(lam), rel=1e-3)  # the air burns λ of it


def test_heat_release_analyses_the_cylinders_own_trace_and_refuses_bad_traces(tmp_path):
    made = run("cylinder", "--no-plot", "--format", "json", "--out", str(tmp_path))
    assert made.returncode == 0, made.stderr
    trace = tmp_path / "si-2l-cylinder" / "cycle.csv"
    done = run("heat-release", str(trace), "--format", "json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    figures = json.loads(done.stdout)["figures"]
    assert 1.3 < figures["compression_exponent"] < 1.4  # below air's 1.4: the walls take heat
    assert abs(figures["pegging_offset_pa"]) < 0.01e5 and abs(math.degrees(figures["tdc_offset_rad"])) < 0.5
    assert math.degrees(figures["ca10_rad"]) < math.degrees(figures["ca50_rad"]) < math.degrees(figures["ca90_rad"])
    burn = json.loads(made.stdout)["kpis"]  # the trace's own burn: its default κ finds CA50 and CA90 within 1°
    for name in ("ca50_rad", "ca90_rad"):
        assert figures[name] == pytest.approx(burn[name], abs=math.radians(1.0))
    for name in ("heat_release.png", "log_p_log_v.png", "heat_release.csv"):
        assert (tmp_path / "cycle-heat-release" / name).stat().st_size > 1000
    table = pd.read_csv(trace)
    table.iloc[[10, 11]] = table.iloc[[11, 10]].to_numpy()  # two rows swapped
    table.to_csv(tmp_path / "swapped.csv", index=False)
    bad = run("heat-release", str(tmp_path / "swapped.csv"), "--out", str(tmp_path))
    assert bad.returncode == 2 and "row 13" in bad.stderr and "increase strictly (after -349 °)" in bad.stderr
    table[["crank_angle_deg"]].to_csv(tmp_path / "angles.csv", index=False)
    bad = run("heat-release", str(tmp_path / "angles.csv"), "--out", str(tmp_path))
    assert bad.returncode == 2 and "pressure column" in bad.stderr
    bad = run("heat-release", str(trace), "--kappa", "0.9", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "--kappa" in bad.stderr
    bad = run("heat-release", str(trace), "--window", "120deg,-60deg", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "--window" in bad.stderr


@pytest.mark.slow  # its own compilation: the longest in the suite
def test_map_writes_tables_a_bsfc_plot_and_a_vehicle_that_drives_on_it(tmp_path):
    # the README's map (and tests/integration/test_cylinder_maps.py's: their compiled runs shared)
    done = run(*readme_args(README_COMMANDS_CHECKED_HERE[1]), "--format", "json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["unsettled"] == [] and record["intake_pressure_pa"] == [0.4e5, 0.7e5, 1e5]
    missed = [abs(math.degrees(v) - 8.0) > 0.1 for row in record["ca50_rad"] for v in row]
    assert len(record["ca50_missed"]) == sum(missed) < 9  # light load at high speed: its earliest burn
    torque = record["brake_torque_nm"]
    assert all(row[2] > row[1] > row[0] > 0 for row in torque)
    folder = tmp_path / "si-2l-map"
    table = pd.read_csv(folder / "map.csv")
    assert len(table) == 9 and {"speed_rad_s", "intake_pressure_pa", "bsfc_kg_j"} <= set(table.columns)
    assert (folder / "map.nc").stat().st_size > 1000 and (folder / "bsfc.png").stat().st_size > 10_000
    vehicle = folder / "midsize-6at-si-2l-map.yaml"
    drive = run("drive", "--vehicle", str(vehicle), "--cycle", "udds", "--mode", "quasi-static", "--format", "json",
                "--no-plot", "--out", str(tmp_path / "drive"))
    assert drive.returncode == 0, drive.stderr
    assert 4.0 < json.loads(drive.stdout)["kpis"]["fuel_l_100km"] < 15.0
    bad = run("map", "--speeds", "3000rpm:1500rpm:2", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "speeds" in bad.stderr
    bad = run("map", "--loads", "0.5bar", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "loads" in bad.stderr
    bad = run("map", "--mbt", "--ca50", "8deg", "--out", str(tmp_path), "--overwrite")
    assert bad.returncode == 2 and "--ca50" in bad.stderr and "--mbt" in bad.stderr


def test_the_cylinder_presets_are_listed_with_their_geometry_and_source():
    done = run("presets", "--kind", "cylinder", "--format", "json")
    assert done.returncode == 0, done.stderr
    listed = {row["preset"]: row for row in json.loads(done.stdout)}
    diesel = listed["turbo-diesel-bf6m1015"]  # Luo et al. Table 1: six cylinders, 132 × 145 mm, ε 17.5
    assert (diesel["cylinders"], diesel["bore [mm]"], diesel["stroke [mm]"], diesel["ε"]) == (6, 132, 145, 17.5)
    assert diesel["charge"] == "CI diesel" and "Luo" in diesel["source"] and diesel["illustrative"] is True
    assert listed["si-2l"]["displacement [L]"] == pytest.approx(1.998, abs=1e-3)
    table = run("presets", "--kind", "cylinder")
    assert table.returncode == 0 and "Licence" in table.stdout and "cng-4hf1" in table.stdout
