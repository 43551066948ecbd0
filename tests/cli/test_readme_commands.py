"""The README's commands, each run once as printed (in the folder of its console block, after the
block's earlier commands: a later one may read what an earlier one wrote), each with checks of
the figures it prints against physics, a closed form or a number the seeds or the docs state.
Figures are read from the JSON a command writes into ``out/`` where it writes one, else from the
table it prints. A README command without a check here (or in the test that runs it, for
:data:`README_COMMANDS_CHECKED_HERE`) fails."""

import json
import math
import re
import shlex
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from enginelab_cli import README_COMMANDS_CHECKED_HERE, run

from enginelab import presets, units
from enginelab.physics.fuels import fuel
from enginelab.physics.ideal_cycles import otto_efficiency
from enginelab.presets.cylinders import cylinder_preset
from enginelab.scenarios import drive_cycles

README = (Path(__file__).resolve().parents[2] / "README.md").read_text()
# the commands of each console block, those that a CLI test of their own runs as printed left to
# it (none of them writes what a later command reads)
BLOCKS = [[line for line in block.splitlines() if line.startswith("enginelab ")
           and line not in README_COMMANDS_CHECKED_HERE]
          for block in re.findall(r"```console\n(.*?)```", README, re.S)]
BLOCKS = [block for block in BLOCKS if block]
#: README command -> (its block, its place in the block)
PLACE = {command: (b, i) for b, block in enumerate(BLOCKS) for i, command in enumerate(block)}
NOT_A_NUMBER = re.compile(r"\b(nan|inf)\b", re.I)
MILE_M = 1609.344


class ReadmeRuns:
    """Each README command run once, in its block's folder, after the block's earlier commands
    (run first if a test of a later command comes first, or alone)."""

    def __init__(self, root: Path):
        self.root, self.done = root, {}

    def folder(self, command: str) -> Path:
        folder = self.root / f"block-{PLACE[command][0]}"
        folder.mkdir(exist_ok=True)
        return folder

    def __call__(self, command: str):
        block, place = PLACE[command]
        for earlier in BLOCKS[block][:place + 1]:
            if earlier not in self.done:
                self.done[earlier] = run(*shlex.split(earlier)[1:], cwd=self.folder(earlier))
        return self.done[command]


@pytest.fixture(scope="module")
def readme_runs(tmp_path_factory):
    return ReadmeRuns(tmp_path_factory.mktemp("readme"))


# ---- reading what a command printed ---------------------------------------------------------
def tables(stdout: str) -> list[list[list[str]]]:
    """The body rows of each table printed, each a list of its cells; a row the terminal wrapped
    (its further lines empty but for the first cell) joined into one."""
    found, rows = [], None
    for line in stdout.splitlines():
        if line.startswith("┡"):
            rows = []
        elif line.startswith("└") and rows is not None:
            found.append(rows)
            rows = None
        elif line.startswith("│") and rows is not None:
            cells = [cell.strip() for cell in line.strip("│").split("│")]
            if rows and not any(cells[1:]):
                rows[-1][0] += " " + cells[0]
            else:
                rows.append(cells)
    return found


def figures(stdout: str) -> dict[str, float]:
    """Label -> value of every two- or three-column table row whose value is a number."""
    out = {}
    for table in tables(stdout):
        for row in table:
            with_number = re.fullmatch(r"-?[\d.]+(e[-+]\d+)?", row[1]) if len(row) >= 2 else None
            if with_number and row[0] not in out:
                out[row[0]] = float(row[1])
    return out


def json_file(folder: Path, name: str) -> dict:
    return json.loads((folder / "out" / name / f"{name}.json").read_text())


# ---- the checks, by command ---------------------------------------------------------------------
CHECKS = {}


def check(command: str):
    def register(function):
        assert command not in CHECKS, command
        CHECKS[command] = function
        return function
    return register


def _cycle_closes(record: dict) -> None:
    """Over a closed cycle: the first law (Σ Q = Σ W), U, H and S back where they began, η the net
    work over the heat put in (the processes with Q > 0 not from a regenerator), the mean
    effective pressure the work over the swept volume; the chain's η equals the summary's."""
    processes, summary = record["processes"].values(), record["summary"]
    work = sum(p["work_j"] for p in processes)
    heat_in = sum(p["heat_j"] for p in processes if p["heat_j"] > 0 and not p["regenerated"])
    assert sum(p["heat_j"] for p in processes) == pytest.approx(work, rel=1e-9)
    for change in ("internal_energy_change_j", "enthalpy_change_j"):
        assert abs(sum(p[change] for p in processes)) < 1e-9 * heat_in
    assert abs(sum(p["entropy_change_j_k"] for p in processes)) < 1e-12 * heat_in
    assert summary["net_work_j"] == pytest.approx(work, rel=1e-12)
    assert summary["heat_input_j"] == pytest.approx(heat_in, rel=1e-12)
    assert summary["thermal_eff"] == pytest.approx(work / heat_in, rel=1e-12)
    volumes = [s["volume_m3"] for s in record["states"].values()]
    assert summary["mean_effective_pressure_pa"] == pytest.approx(work / (max(volumes) - min(volumes)), rel=1e-12)
    assert summary["closure_ratio"] < 1e-12


@check("enginelab cycle otto --compression-ratio 11")
def _(done, folder, runs, request):
    printed = figures(done.stdout)
    # η = 1 - 11^-0.4 = 0.616785 (Kiencke & Nielsen eq. 2.71; their 0.617), by both ways
    assert printed["η_th from the processes"] == printed["η_th closed form (eq. 2.71, κ = 1.4)"] == 0.616785
    record = json_file(folder, "otto")
    _cycle_closes(record)
    states = record["states"]
    assert states["1"]["volume_m3"] / states["2"]["volume_m3"] == pytest.approx(11.0, rel=1e-12)
    assert record["summary"]["thermal_eff"] == pytest.approx(record["summary"]["closed_form_eff"], abs=1e-12)
    # the heat goes in at constant volume, so η = 1 - T1/T2 of the compression alone
    assert record["summary"]["thermal_eff"] == pytest.approx(
        1 - states["1"]["temperature_k"] / states["2"]["temperature_k"], rel=1e-12)


@check("enginelab cycle diesel --compression-ratio 18 --cutoff-ratio 2.5 --properties temperature-dependent")
def _(done, folder, runs, request):
    record = json_file(folder, "diesel")
    assert record["properties"] == "temperature-dependent"
    _cycle_closes(record)
    states, summary = record["states"], record["summary"]
    assert states["1"]["volume_m3"] / states["2"]["volume_m3"] == pytest.approx(18.0, rel=1e-12)
    assert states["3"]["volume_m3"] / states["2"]["volume_m3"] == pytest.approx(2.5, rel=1e-12)  # ρ = V3/V2
    assert states["3"]["pressure_pa"] == pytest.approx(states["2"]["pressure_pa"], rel=1e-12)  # heat at constant p
    # the air standard's closed form, eq. 2.73: 1 - 18^-0.4 (2.5^1.4 - 1)/(1.4 · 1.5) = 0.609365 (κ = 1.4) ...
    assert summary["closed_form_eff"] == pytest.approx(0.609365, abs=5e-7)
    assert figures(done.stdout)["η_th closed form (eq. 2.73, κ = 1.4)"] == 0.609365
    # ... above the real air's: its κ falls as it heats, and less of the heat turns into work
    assert 0.5 < summary["thermal_eff"] < summary["closed_form_eff"] - 0.03
    assert figures(done.stdout)["η_th from the processes"] == pytest.approx(summary["thermal_eff"], abs=1e-6)


@check("enginelab cycle steam --set pressure_ratio=5 --format json")
def _(done, folder, runs, request):
    record = json.loads(done.stdout)  # what is printed is the JSON the file holds
    assert record == json_file(folder, "steam")
    params, states, summary = record["params"], record["states"], record["summary"]
    assert params["pressure_ratio"] == 5.0
    _cycle_closes(record)
    # the book's states (Figure 2.23): χ = p1'/p1 of the admission, ρ = V2/V1 = V3/V4, ε = V3/V1
    assert states["1'"]["pressure_pa"] / states["1"]["pressure_pa"] == pytest.approx(5.0, rel=1e-12)
    assert states["2"]["volume_m3"] / states["1"]["volume_m3"] == pytest.approx(params["cutoff_ratio"], rel=1e-12)
    assert states["3"]["volume_m3"] / states["4"]["volume_m3"] == pytest.approx(params["cutoff_ratio"], rel=1e-12)
    assert states["3"]["volume_m3"] / states["1"]["volume_m3"] == pytest.approx(params["compression_ratio"],
                                                                                  rel=1e-12)
    assert summary["thermal_eff"] == pytest.approx(summary["closed_form_eff"], rel=1e-12)  # eq. 2.86 (derived)
    temperatures = [s["temperature_k"] for s in states.values()]
    assert 0 < summary["thermal_eff"] < 1 - min(temperatures) / max(temperatures)  # below Carnot's


@check("enginelab cycle compare otto diesel seiliger --compression-ratio 16 --out out")
def _(done, folder, runs, request):
    records = {kind: json.loads((folder / "out" / "compare" / f"{kind}.json").read_text())
               for kind in ("otto", "diesel", "seiliger")}
    for record in records.values():
        _cycle_closes(record)
        assert record["params"]["compression_ratio"] == 16.0
        assert record["summary"]["thermal_eff"] == pytest.approx(record["summary"]["closed_form_eff"], rel=1e-12)
    efficiency = {kind: record["summary"]["thermal_eff"] for kind, record in records.items()}
    assert efficiency["otto"] == pytest.approx(otto_efficiency(16.0, 1.4), rel=1e-12)  # 1 - 16^-0.4
    # at one ε the heat put in at constant volume does the most work (K&N Figure 2.13)
    assert efficiency["otto"] > efficiency["seiliger"] and efficiency["otto"] > efficiency["diesel"]
    rows = {row[0]: row for row in tables(done.stdout)[-1]}  # the comparison table
    assert float(rows["Otto (SI)"][4]) == 0.670123 and float(rows["Seiliger (dual)"][4]) == round(
        efficiency["seiliger"], 6)


def _drive(folder: Path, name: str) -> dict:
    return json.loads((folder / "out" / name / f"{name}-kpis.json").read_text())


def _drive_balances(record: dict, fuel_name: str, closes_to: float = 1e-6) -> None:
    """The fuel's energy is its mass times the lower heating value, its volume over the distance
    the L/100 km, and the audit's terms add up to it (fuel → losses, road load, brakes, kinetic)."""
    kpis, audit, burnt = record["kpis"], record["energy_audit_j"], fuel(fuel_name)
    assert audit["fuel_energy_j"] == pytest.approx(kpis["fuel_kg"] * burnt.lower_heating_value_j_kg, rel=1e-9)
    litres = kpis["fuel_kg"] / burnt.density_kg_m3 * 1e3
    assert kpis["fuel_l_100km"] == pytest.approx(litres / (kpis["distance_m"] / 1e5), rel=1e-9)
    assert abs(audit["unaccounted_j"]) < closes_to * audit["fuel_energy_j"]
    assert audit["engine_loss_j"] > 0 and audit["road_load_j"] > 0 and audit["brakes_j"] > 0
    assert audit["vehicle_kinetic_j"] == pytest.approx(0.0, abs=1e-6 * audit["fuel_energy_j"])  # at rest at both ends


@check("enginelab drive")
def _(done, folder, runs, request):
    record = _drive(folder, "midsize-6at-wltc_class3b-forward")
    kpis = record["kpis"]
    assert kpis["distance_m"] == pytest.approx(23.27e3, rel=2e-3)  # UN GTR No. 15 Annex 1: 23.27 km
    assert sum(record["time_in_gear_s"].values()) == pytest.approx(1800.0)  # its 1800 s, all in a gear
    assert kpis["trace_rms_error_m_s"] < kpis["trace_max_error_m_s"] < 1.0  # the driver follows the trace
    _drive_balances(record, "gasoline")
    assert figures(done.stdout)["fuel [kg]"] == pytest.approx(kpis["fuel_kg"], rel=1e-5)


@check("enginelab drive --cycle udds --mode quasi-static")
def _(done, folder, runs, request):
    record = _drive(folder, "midsize-6at-udds-quasi-static")
    kpis = record["kpis"]
    assert kpis["distance_m"] == pytest.approx(7.45 * MILE_M, abs=0.005 * MILE_M)  # 40 CFR 86 App. I: 7.45 mi
    assert kpis["trace_max_error_m_s"] == 0.0  # quasi-static: the speed is the trace's
    assert sum(record["time_in_gear_s"].values()) == pytest.approx(1369.0)
    _drive_balances(record, "gasoline")


@check("enginelab drive --cycle hwfet --mode quasi-static --set body.mass_kg=1800")
def _(done, folder, runs, request):
    record = _drive(folder, "midsize-6at-hwfet-quasi-static")
    _, standard = request.getfixturevalue("hwfet_at_preset_mass")  # the midsize-6at's 1500 kg
    assert record["overrides"] == {"body.mass_kg": "1800"} and standard["overrides"] == {}
    kpis, audit = record["kpis"], record["energy_audit_j"]
    assert kpis["distance_m"] == pytest.approx(10.26 * MILE_M, abs=0.005 * MILE_M)  # 40 CFR 600 App. I
    assert kpis["distance_m"] == pytest.approx(standard["kpis"]["distance_m"], rel=1e-12)
    _drive_balances(record, "gasoline")
    # 300 kg more to roll and to speed up (and to brake): more fuel on the same trace
    assert audit["road_load_j"] > standard["energy_audit_j"]["road_load_j"]
    assert audit["brakes_j"] > standard["energy_audit_j"]["brakes_j"]
    assert kpis["fuel_kg"] > 1.03 * standard["kpis"]["fuel_kg"]


@check("enginelab drive --vehicle luo-tracked-vehicle --engine map --cycle wltc_class1 --mode quasi-static")
def _(done, folder, runs, request):
    record = _drive(folder, "luo-tracked-vehicle-wltc_class1-quasi-static")
    kpis = record["kpis"]
    assert kpis["distance_m"] == pytest.approx(drive_cycles.load("wltc_class1").distance_m, rel=1e-9)
    assert sum(record["time_in_gear_s"].values()) == pytest.approx(1022.0)  # UN GTR No. 15: class 1, 1022 s
    # a 20 t vehicle on a 240 kW engine falls short of the trace's power now and then: said, and
    # the audit is then out by the power it could not give (here under 0.1 % of the fuel)
    assert len(record["warnings"]) == 1 and "could not give the trace's power" in record["warnings"][0]
    assert "could not give the trace's power" in " ".join(done.stdout.split())
    _drive_balances(record, "diesel", closes_to=1e-3)


def _engine_series(folder: Path, name: str) -> pd.DataFrame:
    return pd.read_csv(folder / "out" / name / f"{name}.csv")


def _momentum_balance(series: pd.DataFrame, torque: str, inertia_kg_m2: float, friction_nm_s: float) -> None:
    """J Δω = ∫ (T - T_load - b ω) dt over the run (trapezoids on its 1 ms samples)."""
    time_s, speed = series["time_s"].to_numpy(), series["crankshaft.speed_rad_s"].to_numpy()
    net = series[torque] - series["crankshaft.load_torque_nm"] - friction_nm_s * speed
    assert inertia_kg_m2 * (speed[-1] - speed[0]) == pytest.approx(np.trapezoid(net, time_s), rel=1e-3, abs=1e-3)


@check("enginelab engine --preset si-2l --scenario tip-in")
def _(done, folder, runs, request):
    record = json.loads((folder / "out" / "si-2l-tip-in" / "si-2l-tip-in-kpis.json").read_text())
    series = _engine_series(folder, "si-2l-tip-in")
    before, after = series[series["time_s"] < 1.0], series[series["time_s"] > 1.0]  # the pedal +10° at 1 s
    pedal = series["idle.pedal_angle_rad"]
    assert pedal.iloc[-1] - pedal.iloc[0] == pytest.approx(math.radians(10.0), rel=1e-12)
    kpis, load = record["kpis"], float(series["crankshaft.load_torque_nm"].iloc[0])
    assert record["settling"]["settled"] and (series["crankshaft.load_torque_nm"] == load).all()
    # settled first: steady before the tip-in, the engine's torque the load's
    assert before["combustion.torque_nm"].to_numpy() == pytest.approx(load, rel=1e-5)
    assert np.ptp(before["crankshaft.speed_rad_s"]) < 1e-3
    # more air: more torque than the load at first, so the speed rises until the friction and
    # the load take it all again; the torque it reports is then the load's again
    assert after["combustion.torque_nm"].max() > 2 * load
    assert kpis["speed_rad_s"] > 2 * before["crankshaft.speed_rad_s"].mean()
    assert kpis["manifold_pressure_pa"] > before["manifold.pressure_pa"].mean()
    assert kpis["torque_nm"] == pytest.approx(load, rel=2e-3)
    assert kpis["lambda_ratio"] == pytest.approx(1.0, abs=1e-3)  # the λ loop's target
    assert kpis["power_w"] == pytest.approx(kpis["speed_rad_s"] * kpis["torque_nm"], rel=1e-12)
    printed = figures(done.stdout)
    assert printed["speed [rpm]"] == pytest.approx(units.rad_s_to_rpm(kpis["speed_rad_s"]), abs=0.5)
    assert printed["torque [N·m]"] == pytest.approx(kpis["torque_nm"], rel=1e-5)


@check("enginelab engine --preset crossley-cook --scenario tip-in --set crankshaft.inertia_kg_m2=0.2 --format json")
def _(done, folder, runs, request):
    record = json.loads(done.stdout)
    assert record["overrides"] == {"crankshaft.inertia_kg_m2": "0.2"} and record["settling"]["settled"]
    series = _engine_series(folder, "crossley-cook-tip-in")
    before = series[series["time_s"] < 1.0]
    throttle = series["throttle.angle_rad"]
    assert throttle.iloc[-1] - throttle.iloc[0] == pytest.approx(math.radians(10.0), rel=1e-12)
    # the shaft with the 0.2 kg·m² asked for (not the preset's 0.14): the torque's surplus over
    # the load and the friction is what speeds it up
    friction = presets.load("crossley-cook").params["crankshaft"].friction_nm_s
    _momentum_balance(series, "torque.torque_nm", 0.2, friction)
    kpis = record["kpis"]
    assert kpis["speed_rad_s"] > 2 * before["crankshaft.speed_rad_s"].mean()
    assert kpis["torque_nm"] > before["torque.torque_nm"].mean()  # still speeding up a little
    assert kpis["power_w"] == pytest.approx(kpis["speed_rad_s"] * kpis["torque_nm"], rel=1e-12)


@check("enginelab engine --preset idle-4 --scenario load-step --method euler")
def _(done, folder, runs, request):
    record = json.loads((folder / "out" / "idle-4-load-step" / "idle-4-load-step-kpis.json").read_text())
    assert record["simulation"]["integrator"] == "euler" and record["settling"]["settled"]
    series = _engine_series(folder, "idle-4-load-step")
    load = series["crankshaft.load_torque_nm"]
    assert load.iloc[-1] - load.iloc[0] == pytest.approx(20.0)  # the load step: +20 N·m at 1 s
    before = series[series["time_s"] < 1.0]
    idle_speed = before["crankshaft.speed_rad_s"].mean()
    kpis = record["kpis"]
    # the load takes speed until the idle controller opens the air; its integral brings the
    # speed back to the idle speed, with the engine's torque the new load's
    assert series["crankshaft.speed_rad_s"].min() < 0.95 * idle_speed
    assert kpis["speed_rad_s"] == pytest.approx(idle_speed, rel=1e-3)
    assert kpis["torque_nm"] == pytest.approx(load.iloc[-1], rel=1e-3)
    assert kpis["manifold_pressure_pa"] > before["manifold.pressure_pa"].mean()
    assert figures(done.stdout)["torque [N·m]"] == pytest.approx(kpis["torque_nm"], rel=1e-5)


@check('enginelab linearize --preset cng-4hf1 --at "speed=1500rpm,load=150Nm"')
def _(done, folder, runs, request):
    model = json.loads((folder / "out" / "cng-4hf1-linear" / "cng-4hf1-linear.json").read_text())
    assert model["operating_states"]["crankshaft.speed_rad_s"] == pytest.approx(units.rpm_to_rad_s(1500), rel=1e-9)
    assert model["operating_inputs"]["crankshaft.load_torque_nm"] == 150.0
    poles = np.sort(np.linalg.eigvals(np.array(model["A"])).real)
    modes = next(table for table in tables(done.stdout) if len(table[0]) == 4)  # Re, Im, damping, τ
    printed = np.sort([float(row[0]) for row in modes])
    np.testing.assert_allclose(printed, poles, rtol=1e-5, atol=1e-9)  # the printed modes are A's eigenvalues
    # the idle controller's integral puts a pole at zero (docs/models/linearisation.md, its row
    # of A empty off idle); every other mode is stable, among them the speed's at -2.06 and the
    # manifold's filling at -13.4 1/s (docs, speed control)
    idle = model["state_names"].index("idle.speed_error_integral_rad")
    assert not np.any(model["A"][idle]) and abs(poles[-1]) < 1e-12 and np.all(poles[:-1] < 0)
    assert np.min(np.abs(poles - -2.06)) < 0.01 and np.min(np.abs(poles - -13.4)) < 0.05
    for row in modes:
        if float(row[0]) < 0:
            assert float(row[3]) == pytest.approx(-1 / float(row[0]), rel=1e-5)  # τ = -1/Re λ
    assert "kink in ecu.lambda_error_integral_s" in " ".join(done.stdout.split())  # λ = 1, the corner


@check("enginelab control lambda --preset cng-4hf1")
def _(done, folder, runs, request):
    text = " ".join(done.stdout.split())
    crossover = float(re.search(r"crossover ([\d.]+) rad/s", text).group(1))
    unstable_s = float(re.search(r"unstable from a delay of (\d+) ms", text).group(1)) / 1e3
    gain, phase = tables(done.stdout)[:2]
    delay_s = np.array([float(row[0]) for row in gain]) / 1e3
    exact_gain = np.array([float(row[1]) for row in gain])
    exact_phase = np.array([float(row[1]) for row in phase])
    assert delay_s[0] == 0.05  # the sensor's transport delay first
    # a delay leaves |L| and so the crossover alone and takes ω_c T off the phase margin: the
    # margin falls on a straight line of slope ω_c, through zero at the delay it says is unstable
    slope, intercept = np.polyfit(delay_s, exact_phase, 1)
    np.testing.assert_allclose(exact_phase, slope * delay_s + intercept, atol=2e-4)
    assert math.radians(-slope) == pytest.approx(crossover, abs=5e-4)
    assert -intercept / slope == pytest.approx(unstable_s, abs=1e-3)
    assert np.all((exact_gain > 1) == (delay_s < unstable_s))  # the gain margin goes below 1 there too
    # Padé's approximants: each order closer to the exact delay's margin than the one before,
    # the first order's above it (docs/models/linearisation.md)
    pade = np.array([[float(v) for v in row[2:]] for row in gain])
    errors = np.abs(pade - exact_gain[:, None])
    assert np.all(np.diff(errors, axis=1) <= 1e-6) and np.all(pade[:, 0] > exact_gain)


def _cylinder(done, folder, preset_name: str, speed_rpm: float, fuel_per_cycle_kg: float | None) -> dict:
    """A cylinder's printed figures against its own trace and their definitions: the work ∮ p dV
    over the swept volume is the net IMEP (over the closed part, the gross), η the work over the
    fuel's heat, below Otto's at the preset's ε; the MEPs add up; BSFC, torque and power follow
    from them; the trapped mass balances the fuel and air of the λ printed."""
    printed = figures(done.stdout)
    preset = cylinder_preset(preset_name)
    burnt = fuel(preset.model.fuel)
    trace = pd.read_csv(folder / "out" / f"{preset_name}-cylinder" / "cycle.csv")
    angle, pressure, volume = (trace[c].to_numpy() for c in ("crank_angle_deg", "pressure_pa", "volume_m3"))
    swept = volume.max() - volume.min()
    assert volume.max() / volume.min() == pytest.approx(preset.params.compression_ratio, rel=1e-5)

    def work(within):
        p, v = pressure[within], volume[within]
        return np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(v))
    net, gross = work(angle == angle), work(np.abs(angle) <= 180)
    bar = 1e5
    assert printed["net IMEP"] * bar * swept == pytest.approx(net, rel=3e-4)  # 1° trapezoids
    assert printed["gross IMEP"] * bar * swept == pytest.approx(gross, rel=3e-4)
    assert printed["gross IMEP"] - printed["PMEP"] == pytest.approx(printed["net IMEP"], rel=1e-5)  # 6 digits
    assert printed["net IMEP"] - printed["FMEP"] == pytest.approx(printed["BMEP"], rel=1e-5)
    fuel_kg = printed["fuel per cycle"] * 1e-6
    if fuel_per_cycle_kg is not None:
        assert fuel_kg == pytest.approx(fuel_per_cycle_kg, rel=1e-9)
    fuel_heat = fuel_kg * burnt.lower_heating_value_j_kg
    assert printed["indicated efficiency (net)"] / 100 == pytest.approx(printed["net IMEP"] * bar * swept / fuel_heat,
                                                                        rel=2e-5)
    assert printed["indicated efficiency (gross)"] / printed["indicated efficiency (net)"] == pytest.approx(
        printed["gross IMEP"] / printed["net IMEP"], rel=2e-5)
    assert printed["brake efficiency"] / printed["indicated efficiency (net)"] == pytest.approx(
        printed["BMEP"] / printed["net IMEP"], rel=2e-5)
    assert printed["indicated efficiency (gross)"] / 100 < otto_efficiency(preset.params.compression_ratio, 1.4)
    assert printed["BSFC"] * 1e-3 / 3.6e6 == pytest.approx(
        1 / (printed["brake efficiency"] / 100 * burnt.lower_heating_value_j_kg), rel=2e-5)
    count = preset.cylinder_count
    torque = next(v for k, v in printed.items() if k.startswith("brake torque"))
    power = next(v for k, v in printed.items() if k.startswith("brake power"))
    assert torque == pytest.approx(printed["BMEP"] * bar * count * swept / (4 * math.pi), rel=2e-5)  # T = p_me V_d/4π
    assert power * 1e3 == pytest.approx(torque * units.rpm_to_rad_s(speed_rpm), rel=2e-5)
    # the trapped charge: its residual gas, and fresh air λ L_st per kg of fuel (and the fuel, premixed)
    fresh = printed["trapped mass"] * (1 - printed["residual gas"] / 100)
    air = fresh - printed["fuel per cycle"] if preset.model.premixed else fresh
    assert air / (burnt.stoichiometric_afr_ratio * printed["fuel per cycle"]) == pytest.approx(
        printed["λ of the trapped charge"], rel=2e-5)
    assert printed["peak pressure"] * bar == pytest.approx(pressure.max(), rel=1e-5)
    assert abs(printed["first-law residual (of the fuel heat)"]) < 1e-3  # %
    assert printed["start of combustion"] < printed["CA10"] < printed["CA50"] < printed["CA90"]
    assert 0 < printed["angle of peak pressure"] < printed["CA90"]
    return printed


@check("enginelab cylinder --speed 3000rpm --load 0.8bar --ignition -28deg")
def _(done, folder, runs, request):
    printed = _cylinder(done, folder, "si-2l", 3000.0, None)
    assert printed["start of combustion"] > -28.0  # the ignition delay after the spark
    assert printed["fuel burnt"] == 100 and printed["λ of the trapped charge"] == 1


@check("enginelab cylinder --preset turbo-diesel-bf6m1015 --speed 2100rpm --load 165mg")
def _(done, folder, runs, request):
    printed = _cylinder(done, folder, "turbo-diesel-bf6m1015", 2100.0, 165e-6)
    # the README's (Luo et al.'s DEUTZ rated point): 311 kW at 2100 rpm with 165 mg, 201 g/kWh
    assert printed["brake power, 6 cylinders"] == pytest.approx(311.0, abs=0.5)
    assert printed["BSFC"] == pytest.approx(201.0, abs=0.5)
    assert printed["λ of the trapped charge"] > 1 and printed["fuel burnt"] > 99.9  # lean: it all burns


@check("enginelab heat-release out/si-2l-cylinder/cycle.csv")
def _(done, folder, runs, request):
    cylinder = figures(runs("enginelab cylinder --speed 3000rpm --load 0.8bar --ignition -28deg").stdout)
    printed = figures(done.stdout)
    rows = {row[0]: row[1] for table in tables(done.stdout) for row in table}
    assert printed["peak pressure"] == cylinder["peak pressure"]  # the cylinder's own trace
    fuel_heat = cylinder["fuel per cycle"] * 1e-6 * fuel("gasoline").lower_heating_value_j_kg
    assert 0 < printed["heat released"] < fuel_heat  # the apparent heat: the fuel's less the walls'
    # the compression below air's κ = 1.4 (the walls take heat), the burnt gas's expansion below it
    assert 1.0 < printed["late expansion's polytropic exponent"] < printed["compression's polytropic exponent"] < 1.4
    assert abs(printed["pegging offset (added: --peg)"]) < 0.01 and abs(printed["TDC offset of the angle scale"]) < 0.5
    burn = {key: [float(v) for v in value.split(" / ")] for key, value in rows.items() if key.startswith("CA")}
    order = ["CA0.1", "CA1", "CA10", "CA50", "CA90"]
    for method in (0, 1):  # the first law, Rassweiler-Withers
        angles = [burn[f"{name}: first law / Rassweiler-Withers"][method] for name in order]
        assert angles == sorted(angles) and angles[0] > -28.0  # after the spark
    for name in ("CA10", "CA50", "CA90"):  # the first law finds the trace's own burn within 1°
        assert burn[f"{name}: first law / Rassweiler-Withers"][0] == pytest.approx(cylinder[name], abs=1.0)


@check("enginelab ignition-control --target 8deg --cycles 100")
def _(done, folder, runs, request):
    rows = {row[0]: [float(v) for v in row[1:]] for row in tables(done.stdout)[0]}
    steady, varied = rows["without variation"], rows["with variation"]  # CA50 mean, std, ignition mean, std, COV
    # the integral loop holds CA50 at the target; with the seeded variation the second half's 50
    # cycles' mean within three standard errors of it
    assert steady[0] == pytest.approx(8.0, abs=0.05) and steady[1] < 0.05
    assert varied[0] == pytest.approx(8.0, abs=3 * varied[1] / math.sqrt(50))
    assert varied[1] > 10 * steady[1] and varied[4] > 10 * steady[4]  # the burn's spread, the IMEP's
    assert varied[3] < 0.5 * varied[1]  # the small gain keeps the spark's spread below CA50's (docs)
    assert steady[2] < 0 and varied[2] < 0  # sparks before TDC


# ---- the tests ----------------------------------------------------------------------------------
@pytest.mark.parametrize("command", list(PLACE), ids=list(PLACE))
def test_readme_command_prints_what_its_physics_says(command, readme_runs, request):
    assert command in CHECKS, f"the README's {command!r} has no check: add one to CHECKS"
    done = readme_runs(command)
    assert done.returncode == 0, (command, done.stderr)
    assert done.stdout.strip() and not NOT_A_NUMBER.search(done.stdout), (command, done.stdout)
    CHECKS[command](done, readme_runs.folder(command), readme_runs, request)


def test_every_check_is_of_a_readme_command():
    assert set(CHECKS) <= set(PLACE)
    assert set(README_COMMANDS_CHECKED_HERE) <= set(README.splitlines())  # run by their own tests


def test_the_table_reader_joins_wrapped_rows():
    printed = ("title\n┏━━┳━━┓\n┃ a ┃ b ┃\n┡━━╇━━┩\n│ without │ 1.5 │\n│ variation │     │\n│ x │ -2e-05 │\n"
               "└──┴──┘\n")
    assert tables(printed) == [[["without variation", "1.5"], ["x", "-2e-05"]]]
    assert figures(printed) == {"without variation": 1.5, "x": -2e-05}
