"""Engine maps from the crank-angle cylinder: a batch of points at a CA50 target, each what a single
run gives, points at MBT, and the map turned into the fuel map of a map-based engine."""

import io
import math

import numpy as np
import pytest
import xarray as xr

from enginelab.analysis import cylinder_maps
from enginelab.components import cylinder_cycle as cc
from enginelab.errors import ParameterError
from enginelab.physics import engine_map
from enginelab.presets.cylinders import cylinder_preset

SPEEDS = np.array([1500.0, 3000.0, 4500.0]) * math.pi / 30
LOADS = np.array([0.4e5, 0.7e5, 1.0e5])
TARGET = math.radians(8.0)


@pytest.fixture(scope="module")
def preset():
    return cylinder_preset("si-2l")


@pytest.fixture(scope="module")
def table(preset):
    return cylinder_maps.cylinder_map(preset, SPEEDS, LOADS, TARGET)


def test_every_point_settles_on_its_ca50_target_or_on_the_earliest_burn_its_spark_can_give(table, preset):
    """At light load and high speed the spark cannot bring CA50 to 8°: advanced into thinner, colder
    gas its delay (eq. 3.20) grows faster than the advance. Those points are reported, at the spark
    of the earliest burn."""
    assert cylinder_maps.unsettled_points(table) == []
    ca50 = np.degrees(np.asarray(table["ca50_rad"]))
    missed = np.abs(ca50 - 8.0) > 0.1
    assert len(cylinder_maps.missed_points(table)) == missed.sum() and not missed[:, -1].any()  # full load reaches
    np.testing.assert_allclose(ca50[~missed], 8.0, atol=1e-4)
    assert np.all(ca50[missed] > 8.0)
    ignition = np.degrees(np.asarray(table["ignition_rad"]))
    assert np.all(np.diff(ignition[:, -1]) < 0)  # a longer delay in crank angle: the spark advances with speed
    speed, load = np.argwhere(missed)[0]
    c = preset.conditions.replace(speed_rad_s=float(SPEEDS[speed]), intake_pressure_pa=float(LOADS[load]))
    for step in (-2.0, 2.0):  # a spark 2° either way burns no earlier
        moved = cc.simulate(preset.model, preset.params, c.replace(ignition_rad=math.radians(ignition[speed, load]
                                                                                            + step)))
        assert math.degrees(moved.kpis["ca50_rad"]) > ca50[speed, load] - 0.05
    assert np.all(np.abs(np.asarray(table["first_law_residual_frac"])) < 1e-5)


def test_the_map_has_the_figures_of_a_2_litre_si_engine(table):
    torque = np.asarray(table["brake_torque_nm"])
    assert np.all(np.diff(torque, axis=1) > 0)  # more air, more torque
    assert 150.0 < torque[:, -1].max() < 230.0  # at full load, as the mean-value si-2l's 182 N·m
    bsfc = np.asarray(table["bsfc_kg_j"]) * 3.6e9
    assert np.all((230.0 < bsfc) & (bsfc < 600.0))  # g/kWh: 235-250 at full load, 580 at 0.4 bar and 4500 rpm
    assert np.all(np.argmin(bsfc, axis=1) == len(LOADS) - 1)
    assert np.all((0.7 < table["volumetric_eff"]) & (table["volumetric_eff"] < 1.05))


def test_a_map_point_is_the_single_run_at_its_conditions(preset, table):
    speed, load = 1, 2
    conditions = preset.conditions.replace(speed_rad_s=float(SPEEDS[speed]), intake_pressure_pa=float(LOADS[load]),
                                           ignition_rad=float(table["ignition_rad"][speed, load]))
    single = cc.simulate(preset.model, preset.params, conditions)
    assert single.kpis["bmep_pa"] == pytest.approx(float(table["bmep_pa"][speed, load]), rel=2e-4)


def test_the_map_becomes_the_fuel_map_of_a_mapped_engine_and_survives_netcdf(preset, table):
    motoring = cylinder_maps.motoring_torque_nm(preset, SPEEDS)
    assert np.all(motoring < 0) and np.all(np.diff(motoring) < 0)  # friction grows with speed
    torques = np.linspace(motoring.min(), float(table["brake_torque_nm"].max()), 9)
    engine = cylinder_maps.mapped_engine_parameters(table, motoring, torques)
    point = (1, 1)
    fuel = engine_map.mapped_fuel_flow_kg_s(SPEEDS[point[0]], float(table["brake_torque_nm"][point]),
                                            np.asarray(engine["map_speed_rad_s"]), np.asarray(engine["map_torque_nm"]),
                                            np.asarray(engine["map_fuel_flow_kg_s"]))
    assert float(fuel) == pytest.approx(float(table["fuel_flow_kg_s"][point]), rel=0.03)  # interpolated on 9 torques
    again = xr.open_dataset(io.BytesIO(table.to_netcdf()))
    xr.testing.assert_allclose(again, table)


@pytest.mark.slow  # its own compilation: the longest in the suite
def test_mbt_is_the_ignition_of_the_largest_brake_torque(preset):
    """Against single runs a degree either side; MBT's CA50 where Heywood puts it (about 8°, later
    with a slow burn)."""
    table = cylinder_maps.cylinder_map(preset, SPEEDS[:2], LOADS[1:], mbt=True)
    assert table.attrs["ignition"] == "MBT"
    assert np.all((np.degrees(table["ca50_rad"]) > 4.0) & (np.degrees(table["ca50_rad"]) < 16.0))
    for (speed, load), mbt in np.ndenumerate(np.asarray(table["ignition_rad"])):
        c = preset.conditions.replace(speed_rad_s=float(SPEEDS[speed]), intake_pressure_pa=float(LOADS[1 + load]))
        bmep = [cc.simulate(preset.model, preset.params, c.replace(ignition_rad=mbt + math.radians(step))).kpis[
            "bmep_pa"] for step in (-1.0, 0.0, 1.0)]
        assert bmep[1] == pytest.approx(float(table["bmep_pa"][speed, load]), rel=2e-4)
        assert bmep[1] > max(bmep[0], bmep[2])


def test_a_map_needs_increasing_axes(preset):
    with pytest.raises(ParameterError, match="speeds.*strictly increasing"):
        cylinder_maps.cylinder_map(preset, SPEEDS[::-1], LOADS)
    with pytest.raises(ParameterError, match="ca50_target_rad.*MBT"):
        cylinder_maps.cylinder_map(preset, SPEEDS, LOADS, TARGET, mbt=True)
