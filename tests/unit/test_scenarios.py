"""Scenario schedules: built-in ones around an operating point, and files."""

import numpy as np
import pytest

from enginelab import scenarios
from enginelab.errors import ParameterError

POINT = {"throttle.angle_rad": np.radians(15.0), "crankshaft.load_torque_nm": 40.0}


def test_tip_in_steps_the_throttle_by_ten_degrees_at_one_second():
    plan = scenarios.built_in("tip-in", POINT)
    values = plan.input_arrays(np.array([0.0, 0.999, 1.0, 5.0]))
    np.testing.assert_allclose(np.degrees(values["throttle.angle_rad"]), [15, 15, 25, 25])
    np.testing.assert_allclose(values["crankshaft.load_torque_nm"], 40.0)


def test_load_step_and_steady():
    values = scenarios.built_in("load-step", POINT).input_arrays(np.array([0.5, 2.0]))
    np.testing.assert_allclose(values["crankshaft.load_torque_nm"], [40.0, 60.0])
    assert scenarios.built_in("steady", POINT).schedules["crankshaft.load_torque_nm"] == [(0.0, 40.0)]


def test_a_file_gives_schedules_with_units():
    plan = scenarios.from_mapping({"duration_s": 3.0, "inputs": {"throttle.angle_rad": [[0.0, "10 deg"],
                                                                                        [1.5, "30 deg"]]}}, POINT)
    values = plan.input_arrays(np.array([1.0, 2.0]))
    np.testing.assert_allclose(np.degrees(values["throttle.angle_rad"]), [10.0, 30.0])
    assert plan.duration_s == 3.0 and plan.step_s == 1e-3


def test_bad_scenarios_report_every_problem():
    with pytest.raises(ParameterError) as info:
        scenarios.from_mapping({"duraton_s": 3, "step_s": -1, "inputs": {"throttle.angle_rad": [[1.0, 5], [0.5, 6]],
                                                                          "throtle.angle_rad": 3}}, POINT)
    paths = [p.path for p in info.value.problems]
    assert paths == ["duraton_s", "inputs.throttle.angle_rad", "inputs", "duration_s", "step_s"]
    assert "did you mean 'throttle.angle_rad'" in str(info.value)
    with pytest.raises(ParameterError, match="did you mean 'tip-in'"):
        scenarios.built_in("tipin", POINT)


def test_tip_in_finds_a_pedal_angle_input():
    point = {"idle.pedal_angle_rad": np.radians(15.0), "crankshaft.load_torque_nm": 40.0}
    plan = scenarios.built_in("tip-in", point)
    assert plan.schedules["idle.pedal_angle_rad"][1] == (1.0, pytest.approx(np.radians(25.0)))


@pytest.mark.parametrize("schedule, complaint", [
    ([], "at least one"),
    ([[0.0, 5.0], [float("nan"), 6.0]], "each time must be finite"),
    ([[-1.0, 5.0]], "must be ≥ 0 s"),
    ([[0.0, "nan"]], "each value must be finite"),
    ([[0.0, 5.0, 1.0]], "each change a pair"),
    ([[0.0, [1, 2]]], "must be a number or a quantity"),
    ([[1.0, 5.0], [1.0, 6.0]], "increase strictly"),
])
def test_a_schedule_that_is_not_one_names_its_input(schedule, complaint):
    with pytest.raises(ParameterError, match=complaint) as info:
        scenarios.from_mapping({"duration_s": 2.0, "inputs": {"throttle.angle_rad": schedule}}, POINT)
    assert [p.path for p in info.value.problems] == ["inputs.throttle.angle_rad"]


def test_a_change_the_run_does_not_reach_and_a_file_without_a_duration_are_refused():
    with pytest.raises(ParameterError, match=r"inputs.throttle.angle_rad = 5.0: changes at 5 s, not before the end "
                                             r"of the run \(duration_s = 2 s\)"):
        scenarios.from_mapping({"duration_s": 2.0, "inputs": {"throttle.angle_rad": [[0.0, 0.3], [5.0, 0.4]]}}, POINT)
    with pytest.raises(ParameterError, match="duration_s = 'missing': a scenario file sets its duration"):
        scenarios.from_mapping({"inputs": {}}, POINT)
    with pytest.raises(ParameterError, match=r"--duration-s = 0.5: must be longer than 1 s: the tip-in scenario "
                                             r"changes throttle.angle_rad at 1 s"):
        scenarios.built_in("tip-in", POINT, 0.5)


def test_an_input_keeps_its_operating_value_until_its_first_change_and_times_take_units():
    plan = scenarios.from_mapping({"duration_s": "2 s", "step_s": "0.5 ms",
                                   "inputs": {"throttle.angle_rad": [["500 ms", "25 deg"]]}}, POINT)
    values = plan.input_arrays(np.array([0.0, 0.49, 0.5]))["throttle.angle_rad"]
    np.testing.assert_allclose(values, [POINT["throttle.angle_rad"]] * 2 + [np.radians(25.0)])
    assert (plan.duration_s, plan.step_s) == (2.0, 5e-4)
    with pytest.raises(ParameterError, match="duration_s = True: must be a finite number > 0"):
        scenarios.from_mapping({"duration_s": True}, POINT)


def test_the_documented_scenario_files_run_as_written():
    import re
    import tomllib
    from pathlib import Path

    from enginelab import presets
    from enginelab.io import load_yaml

    text = (Path(__file__).resolve().parents[2] / "docs" / "scenarios.md").read_text()
    (toml,), (yml,) = re.findall(r"```toml\n(.*?)```", text, re.S), re.findall(r"```yaml\n(.*?)```", text, re.S)
    chosen = presets.load("si-2l")
    point = chosen.operating_point
    from_toml = scenarios.from_mapping(tomllib.loads(toml), point, names=chosen.inputs)
    from_yaml = scenarios.from_mapping(load_yaml(yml), point, names=chosen.inputs)
    assert (from_toml.duration_s, from_toml.step_s) == (4.0, 5e-4)
    assert from_toml.schedules["idle.pedal_angle_rad"] == from_yaml.schedules["idle.pedal_angle_rad"]
    assert from_toml.schedules["idle.pedal_angle_rad"][1] == (1.0, pytest.approx(np.radians(30.0), rel=1e-15))
    assert from_toml.schedules["ecu.coolant_temperature_k"] == [(0.0, pytest.approx(363.15))]


def test_every_preset_names_its_user_inputs_alike():
    """Each external input has the name every preset shares, of the same unit everywhere; one
    scenario file with those names runs on a gasoline engine with or without idle control."""
    from enginelab import presets
    from enginelab.units import unit_of

    units = {}
    for name in presets.names():
        chosen = presets.load(name)
        assert set(chosen.inputs.values()) == set(chosen.system.inputs), name
        for short, dotted in chosen.inputs.items():
            assert units.setdefault(short, unit_of(short)) == unit_of(dotted), (name, short)
    plan = {"duration_s": 2.0, "inputs": {"pedal_angle_rad": [[0.0, "9 deg"], [1.0, "12 deg"]]}}
    for name, dotted in (("crossley-cook", "throttle.angle_rad"), ("si-2l", "idle.pedal_angle_rad")):
        chosen = presets.load(name)
        schedule = scenarios.from_mapping(plan, chosen.operating_point, names=chosen.inputs).schedules[dotted]
        assert schedule[1] == (1.0, pytest.approx(np.radians(12.0)))
    with pytest.raises(ParameterError, match="is the same input as 'pedal_angle_rad', given twice"):
        scenarios.from_mapping({"duration_s": 2.0, "inputs": {"pedal_angle_rad": 0.1, "throttle.angle_rad": 0.2}},
                               POINT, names={"pedal_angle_rad": "throttle.angle_rad"})
    bench = presets.on_dynamometer(presets.load("si-2l"), 200.0)
    assert bench.inputs["set_speed_rad_s"] == "dynamometer.set_speed_rad_s" and "load_torque_nm" not in bench.inputs
