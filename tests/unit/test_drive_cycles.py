"""Drive cycles: the bundled regulatory schedules against their published figures, and users' CSV
files read with their units and refused row by row when a vehicle could not follow them."""

import numpy as np
import pytest

from enginelab.errors import DataError, ParameterError
from enginelab.scenarios import drive_cycles as dc

MILE_M = 1609.344


@pytest.mark.parametrize("name, duration_s, distance_m, max_speed_km_h, distance_tol_m", [
    ("udds", 1369.0, 7.45 * MILE_M, 91.2, 0.005 * MILE_M),    # 40 CFR 86 App. I(a): 7.45 mi, 56.7 mph
    ("ftp75", 1874.0, 17.77e3, 91.2, 5.0),                    # UDDS + its first 505 s: 11.04 mi, 17.77 km
    ("hwfet", 765.0, 10.26 * MILE_M, 96.4, 0.005 * MILE_M),   # 40 CFR 600 App. I: 10.26 mi, 59.9 mph
    ("wltc_class3b", 1800.0, 23.27e3, 131.3, 5.0),            # UN GTR No. 15 Annex 1: 23.27 km, 131.3 km/h
    ("nedc", 1180.0, 11.007e3, 120.0, 5.0),                   # UN ECE R83: 4 x 1.013 km + 6.955 km, 120 km/h
])
def test_a_bundled_cycle_has_its_published_duration_distance_and_top_speed(name, duration_s, distance_m,
                                                                          max_speed_km_h, distance_tol_m):
    cycle = dc.load(name)
    assert cycle.duration_s == duration_s
    assert cycle.distance_m == pytest.approx(distance_m, abs=distance_tol_m)
    assert cycle.max_speed_m_s * 3.6 == pytest.approx(max_speed_km_h, abs=0.06)
    assert cycle.source and cycle.licence and np.all(cycle.grade_frac == 0.0)


@pytest.mark.parametrize("name, duration_s, max_speed_km_h", [
    ("wltc_class1", 1022.0, 64.4), ("wltc_class2", 1800.0, 123.1), ("wltc_class3a", 1800.0, 131.3)])
def test_the_other_wltc_classes_have_their_duration_and_top_speed(name, duration_s, max_speed_km_h):
    """UN GTR No. 15 Annex 1: class 1 is Low-Medium-Low (1022 s); classes 2 and 3 run 1800 s."""
    cycle = dc.load(name)
    assert cycle.duration_s == duration_s and cycle.max_speed_m_s * 3.6 == pytest.approx(max_speed_km_h, abs=0.06)


def test_ftp75_repeats_the_first_505_seconds_of_udds():
    udds, ftp = dc.load("udds"), dc.load("ftp75")
    np.testing.assert_array_equal(ftp.speed_m_s[udds.time_s.size:], udds.speed_m_s[1:506])
    assert ftp.mean_speed_m_s * 3600 / MILE_M == pytest.approx(21.2, abs=0.1)  # EPA: 21.2 mph on average
    with pytest.raises(ParameterError, match="did you mean 'udds'"):
        dc.load("uds")


def test_a_users_cycle_is_read_with_the_units_of_its_header(tmp_path):
    """36 km/h is 10 m/s; 2 % grade is 0.02; from rest to 36 km/h in 10 s is 1 m/s²."""
    path = tmp_path / "ramp.csv"
    path.write_text("time [s],speed [km/h],grade [%]\n0,0,0\n10,36,2\n20,36,2\n")
    cycle = dc.from_csv(path)
    np.testing.assert_allclose(cycle.speed_m_s, [0.0, 10.0, 10.0])
    np.testing.assert_allclose(cycle.grade_frac, [0.0, 0.02, 0.02])
    assert cycle.distance_m == pytest.approx(50.0 + 100.0) and cycle.acceleration_m_s2()[0] == pytest.approx(1.0)
    path.write_text("time_s,speed_mph\n0,0\n1,10\n")
    assert dc.from_csv(path).speed_m_s[1] == pytest.approx(4.4704)


@pytest.mark.parametrize("text, complaint", [
    ("time_s,speed_m_s\n0,0\n2,1\n1,2\n", "row 4.*time must increase strictly"),
    ("time_s,speed_m_s\n0,0\n1,-1\n", "row 3.*speed must be ≥ 0"),
    ("time_s,speed_m_s\n0,0\n1,\n", "row 3.*speed.*missing or not a finite number"),
    ("time_s,speed_m_s\n0,0\n1,30\n", "row 3.*changes speed by 30 m/s²"),
    ("time_s,speed_m_s,grade_frac\n0,0,0\n1,1,0.8\n", "row 3.*grade must be within ±0.5"),
    ("time_s,speed_m_s\n-1,0\n1,1\n", "row 2.*time must be ≥ 0"),
])
def test_a_cycle_a_vehicle_cannot_follow_is_refused_naming_the_row(tmp_path, text, complaint):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ParameterError, match=complaint):
        dc.from_csv(path)


def test_a_csv_without_units_or_columns_is_refused(tmp_path):
    path = tmp_path / "plain.csv"
    path.write_text("time,speed\n0,0\n1,1\n")
    with pytest.raises(DataError, match="column 'time' has no unit"):
        dc.from_csv(path)
    path.write_text("t,v\n0,0\n")
    with pytest.raises(DataError, match="needs a time and a speed column"):
        dc.from_csv(path)
    path.write_text("time_s,speed_furlong\n0,0\n1,1\n")
    with pytest.raises(DataError, match="'1 furlong' is not a quantity of m/s"):
        dc.from_csv(path)
    path.write_text("time_s,speed_zorks\n0,0\n1,1\n")
    with pytest.raises(DataError, match="unit 'zorks' of '1 zorks' is unknown"):
        dc.from_csv(path)
    with pytest.raises(ParameterError, match="file not found"):
        dc.from_csv(tmp_path / "missing.csv")


def test_the_nedc_is_four_urban_cycles_of_1013_m_and_the_extra_urban_cycle():
    """UN ECE R83: each ECE-15 runs 195 s over 1.013 km; the EUDC 400 s over 6.955 km at 62.6 km/h."""
    cycle = dc.load("nedc")
    urban = [np.trapezoid(cycle.speed_m_s[i * 195:(i + 1) * 195 + 1], cycle.time_s[i * 195:(i + 1) * 195 + 1])
             for i in range(4)]
    extra = cycle.speed_m_s[780:]
    assert urban == pytest.approx([1013.0] * 4, abs=0.5)
    assert np.trapezoid(extra, cycle.time_s[780:]) == pytest.approx(6955.0, abs=1.0)
    assert np.trapezoid(extra, cycle.time_s[780:]) / 400.0 * 3.6 == pytest.approx(62.6, abs=0.05)


def test_acceleration_times_of_a_constant_acceleration_are_the_speeds_over_it():
    """v = a (t - 2 s) after 2 s at rest, a = 2.5 m/s²: 0-32 km/h in 32/3.6/a s, 0-100 in 100/3.6/a,
    80-120 in 40/3.6/a; a speed never reached gives None."""
    from enginelab.analysis.drives import acceleration_times_s

    time_s = np.arange(0.0, 40.0, 0.1)
    speed = np.maximum(2.5 * (time_s - 2.0), 0.0)
    times = acceleration_times_s(time_s, speed)
    assert times["time_0_32_km_h_s"] == pytest.approx(32 / 3.6 / 2.5, abs=1e-9)
    assert times["time_0_100_km_h_s"] == pytest.approx(100 / 3.6 / 2.5, abs=1e-9)
    assert times["time_80_120_km_h_s"] == pytest.approx(40 / 3.6 / 2.5, abs=1e-9)
    assert acceleration_times_s(time_s, np.minimum(speed, 25.0))["time_0_100_km_h_s"] is None


def test_a_grade_profile_is_read_with_its_units_and_refused_naming_the_row(tmp_path):
    path = tmp_path / "hill.csv"
    path.write_text("distance [km],grade [%]\n0,0\n1.5,4\n3,-2\n")
    distance, grade = dc.grade_profile_from_csv(path)
    np.testing.assert_allclose(distance, [0.0, 1500.0, 3000.0])
    np.testing.assert_allclose(grade, [0.0, 0.04, -0.02])
    path.write_text("distance [m],grade [%]\n0,0\n100,2\n100,3\n")
    with pytest.raises(ParameterError, match="row 4.*increase strictly"):
        dc.grade_profile_from_csv(path)
    path.write_text("distance [m],grade [%]\n0,0\n100,80\n")
    with pytest.raises(ParameterError, match="row 3.*within"):
        dc.grade_profile_from_csv(path)
