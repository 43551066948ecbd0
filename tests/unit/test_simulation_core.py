"""The simulation core under JAX transformations, multi-rate discrete updates and decimated recording."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from enginelab import assemblies, presets
from enginelab.core import simulation as simulation_module
from enginelab.core.component import Component
from enginelab.core.simulation import Simulation
from enginelab.core.system import System
from enginelab.errors import ParameterError, SimulationError, WiringError
from enginelab.params import Params, param

DURATION_S = 1.0


@pytest.fixture(scope="module")
def si_engine():
    """si-2l for 1 s after a 5° tip-in at 0.2 s: a smooth run (no cut-off, no limit reached)."""
    engine = presets.load("si-2l")
    simulation = Simulation(engine.system, 1e-3, DURATION_S, record=["combustion.torque_nm"])
    inputs = {**engine.operating_point,
              "idle.pedal_angle_rad": np.where(simulation.time_s < 0.2, np.radians(15.0), np.radians(20.0))}
    return simulation, engine.params, inputs


def _with(params, component, **changes):
    return {**params, component: params[component].replace(**changes)}


def _final_speed(simulation, params, inputs, inertia, discharge):
    params = _with(_with(params, "crankshaft", inertia_kg_m2=inertia), "throttle",
                   discharge_coefficient_ratio=discharge)
    return simulation.solve(params, inputs)["crankshaft.speed_rad_s"][-1]


def test_solve_under_jit_gives_the_concrete_run(si_engine):
    simulation, params, inputs = si_engine
    traced = jax.jit(lambda p: simulation.solve(p, inputs))(params)
    concrete = simulation.run(params, inputs)
    assert isinstance(traced["crankshaft.speed_rad_s"], jax.Array)
    # to rounding: run reads the prepared parameters from one bundle, solve keeps them apart
    np.testing.assert_allclose(np.asarray(traced["manifold.pressure_pa"]), concrete["manifold.pressure_pa"],
                               rtol=1e-14)


def test_gradient_of_final_speed_matches_central_differences(si_engine):
    """d ω(1 s) / d(inertia, C_D) by reverse mode, against central differences (forward mode: the
    sensitivities' test below)."""
    simulation, params, inputs = si_engine
    inertia, discharge = params["crankshaft"].inertia_kg_m2, params["throttle"].discharge_coefficient_ratio

    @jax.jit
    def speed(x):
        return _final_speed(simulation, params, inputs, x[0], x[1])
    x = jnp.array([inertia, discharge])
    reverse = jax.jit(jax.grad(speed))(x)
    central = []
    for i, h in enumerate((1e-5 * inertia, 1e-5 * discharge)):
        step = np.eye(2)[i] * h
        central.append((float(speed(x + step)) - float(speed(x - step))) / (2 * h))
    assert abs(central[0]) > 1.0 and central[1] > 1.0  # a heavier shaft lags, a larger C_D speeds up
    np.testing.assert_allclose(reverse, central, rtol=1e-6)


def test_sensitivities_give_forward_mode_derivatives_of_every_signal(si_engine):
    """All derivatives in one pass (the batch-last layout) agree with jax.jacfwd of solve along the
    whole run; the run itself is the ordinary one."""
    simulation, params, inputs = si_engine
    wrt = ["crankshaft.inertia_kg_m2", "throttle.discharge_coefficient_ratio"]
    result, derivatives = simulation.sensitivities(params, inputs, wrt)
    run = simulation.run(params, inputs)
    np.testing.assert_allclose(result["crankshaft.speed_rad_s"], run["crankshaft.speed_rad_s"], rtol=1e-13)
    x = jnp.array([params["crankshaft"].inertia_kg_m2, params["throttle"].discharge_coefficient_ratio])

    def signals(x):
        run = simulation.solve(_with(_with(params, "crankshaft", inertia_kg_m2=x[0]), "throttle",
                                     discharge_coefficient_ratio=x[1]), inputs)
        return jnp.stack([run["crankshaft.speed_rad_s"], run["combustion.torque_nm"]])
    expected = jax.jacfwd(signals)(x)
    for i, name in enumerate(wrt):
        for j, signal in enumerate(("crankshaft.speed_rad_s", "combustion.torque_nm")):
            np.testing.assert_allclose(derivatives[name][signal], expected[j, :, i], rtol=1e-9,
                                       atol=1e-12 * np.abs(expected[j, :, i]).max(), err_msg=f"{signal} by {name}")


def test_sensitivities_name_what_they_cannot_differentiate(si_engine):
    simulation, params, inputs = si_engine
    with pytest.raises(ParameterError, match="crankshaft.inertia_kg_m2"):
        simulation.sensitivities(params, inputs, ["crankshaft.inertia"])
    with pytest.raises(ParameterError, match="one or more distinct"):
        simulation.sensitivities(params, inputs, [])
    compiled_in = Simulation(simulation.system, 1e-3, 0.01, fixed_params=params)
    with pytest.raises(ParameterError, match="fixed_params"):
        compiled_in.sensitivities(params, inputs, ["crankshaft.inertia_kg_m2"])


def test_vmap_over_parameter_sets_gives_the_single_runs(si_engine):
    """A Result mapped by jax.vmap is a batch: its tables have a member per parameter set."""
    simulation, params, inputs = si_engine
    inertias = jnp.array([0.1, 0.15, 0.2])
    batched = jax.vmap(lambda i: simulation.solve(_with(params, "crankshaft", inertia_kg_m2=i), inputs))(inertias)
    single = [simulation.run(_with(params, "crankshaft", inertia_kg_m2=float(i)), inputs)
              ["crankshaft.speed_rad_s"] for i in inertias]
    np.testing.assert_allclose(batched["crankshaft.speed_rad_s"], single, rtol=1e-12)
    frame = batched.to_pandas()
    assert frame.index.names == ["member", "time_s"] and len(frame) == 3 * len(simulation.output_time_s)
    np.testing.assert_allclose(frame.loc[2, "crankshaft.speed_rad_s"], single[2], rtol=1e-12)
    assert batched.to_xarray()["crankshaft.speed_rad_s"].dims == ("member", "time_s")


class _DecayParams(Params):
    rate_ratio: float = param(2.0, doc="decay rate a in dx/dt = -a x (per second)")


class _Decay(Component):
    Params = _DecayParams
    states = ("pressure_pa",)
    outputs = ("pressure_pa",)
    feedthrough = False

    def initial_state(self, p):
        return {"pressure_pa": 1.0}

    def rhs(self, t, x, u, p):
        return {"pressure_pa": -p.rate_ratio * x["pressure_pa"]}

    def output(self, t, x, u, p):
        return {"pressure_pa": x["pressure_pa"]}


def test_a_diverging_traced_run_fails_naming_the_state():
    simulation = Simulation(System([_Decay("tank")]), 1e-3, 1.0)
    with pytest.raises(eqx.EquinoxRuntimeError, match="state tank.pressure_pa diverged"):
        eqx.filter_jit(lambda p: simulation.solve(p))({"tank": _DecayParams(rate_ratio=-2000.0)})


def test_an_unchecked_solve_turns_nan_and_its_program_has_no_host_callback():
    """``checked=False``: the diverging run's states turn NaN instead of failing, and its compiled
    program calls nothing on the host (XLA's persistent cache keeps no program that does)."""
    checked, unchecked = (Simulation(System([_Decay("tank")]), 1e-3, 1.0, checked=flag) for flag in (True, False))
    diverging = {"tank": _DecayParams(rate_ratio=-2000.0)}
    result = jax.jit(unchecked.solve)(diverging)
    assert not np.isfinite(np.asarray(result["tank.pressure_pa"])[-1])
    assert "callback" in jax.jit(checked.solve).lower(diverging).as_text()
    assert "callback" not in jax.jit(unchecked.solve).lower(diverging).as_text()


class _SampleParams(Params):
    pass


class _SampleAndHold(Component):
    """Samples its input in ``update`` (a controller task reading a sensor)."""

    Params = _SampleParams
    discrete_states = ("held_pa",)
    inputs = ("signal_pa",)
    outputs = ("held_pa",)

    def initial_discrete_state(self, p):
        return {"held_pa": 0.0}

    def output(self, t, x, u, p):
        return {"held_pa": x["held_pa"]}

    def update(self, t, x, d, u, p):
        return x, {"held_pa": u["signal_pa"]}


def _sampler(period_s):
    return System([_SampleAndHold("task", sample_period_s=period_s)], inputs=["task.signal_pa"])


def test_an_update_with_a_sample_period_runs_only_at_its_period_ends():
    simulation = Simulation(_sampler(0.01), 1e-3, 0.1)
    result = simulation.run(inputs={"task.signal_pa": simulation.time_s})  # the input is the time
    held, time_s = result["task.held_pa"], result.time_s
    expected = np.floor(time_s / 0.01 + 1e-9) * 0.01  # the time of the last period end
    np.testing.assert_allclose(held[:-1], expected[:-1], atol=1e-12)
    assert held[-1] == pytest.approx(0.099)  # at the end, the input holds its last value (t = 0.099 s)


def test_a_sample_period_equal_to_the_step_changes_nothing():
    engine = presets.load("si-2l")
    runs = []
    for period in (None, 1e-3):
        system = assemblies.si_engine()
        system.components["ecu"].sample_period_s = period
        runs.append(Simulation(system, 1e-3, 0.5).run(engine.params, engine.operating_point))
    for name in runs[0].names:
        np.testing.assert_array_equal(runs[0][name], runs[1][name])


def test_sample_periods_and_output_steps_must_be_whole_multiples_of_the_step():
    with pytest.raises(ParameterError, match=r"task.sample_period_s = 0.0025: must be a whole multiple"):
        Simulation(_sampler(0.0025), 1e-3, 0.1)
    with pytest.raises(ParameterError, match=r"output_step_s = 0.03: must divide duration_s"):
        Simulation(_sampler(0.01), 1e-3, 0.1, output_step_s=0.03)


def test_decimated_and_final_only_recording_keep_the_same_points():
    system = System([_Decay("tank")])
    full = Simulation(system, 1e-3, 1.0).run()
    every_10 = Simulation(system, 1e-3, 1.0, output_step_s=0.01).run()
    final_only = Simulation(system, 1e-3, 1.0, output_step_s=1.0).run()
    np.testing.assert_allclose(every_10.time_s, full.time_s[::10], atol=1e-12)
    np.testing.assert_array_equal(every_10["tank.pressure_pa"], full["tank.pressure_pa"][::10])
    np.testing.assert_allclose(final_only.time_s, [0.0, 1.0])
    assert final_only["tank.pressure_pa"][-1] == full["tank.pressure_pa"][-1]
    assert final_only["tank.pressure_pa"][-1] == pytest.approx(np.exp(-2.0), rel=1e-10)


def test_a_batch_gives_each_member_its_single_run():
    engine = presets.load("idle-4")
    simulation = Simulation(engine.system, 1e-3, 2.0, record=["combustion.torque_nm"])
    inertias, loads = np.array([0.15, 0.2, 0.25]), np.array([[8.0], [10.0], [14.0]])
    params = _with(engine.params, "crankshaft", inertia_kg_m2=inertias)
    batch = simulation.run_batch(params, {**engine.operating_point, "crankshaft.load_torque_nm": loads},
                                 initial_state={"manifold.pressure_pa": np.array([0.3e5, 0.35e5, 0.4e5])})
    assert batch["crankshaft.speed_rad_s"].shape == (3, simulation.steps + 1)
    for i in range(3):
        single = simulation.run(_with(engine.params, "crankshaft", inertia_kg_m2=float(inertias[i])),
                                {**engine.operating_point, "crankshaft.load_torque_nm": float(loads[i, 0])},
                                initial_state={"manifold.pressure_pa": 0.3e5 + 0.05e5 * i})
        for name in single.names:
            np.testing.assert_allclose(batch[name][i], single[name], rtol=1e-12, atol=1e-9)


def test_each_members_inputs_are_checked_against_the_inputs_bounds():
    """A dynamometer's set speed must be > 0: a batch of speeds is taken, one with a zero refused by member."""
    bench = presets.on_dynamometer(presets.load("idle-4"), 100.0)
    simulation = Simulation(bench.system, 1e-3, 0.01, output_step_s=0.01)
    point = {**bench.operating_point, "dynamometer.set_speed_rad_s": np.array([[80.0], [120.0]])}
    assert simulation.run_batch(bench.params, point)["dynamometer.speed_rad_s"][:, -1] == pytest.approx([80.0, 120.0])
    with pytest.raises(ParameterError, match=r"dynamometer.set_speed_rad_s\[1\] = 0.0: must be a finite number > 0"):
        simulation.run_batch(bench.params, {**point, "dynamometer.set_speed_rad_s": np.array([[80.0], [0.0]])})


def test_batch_sizes_must_agree_and_a_diverging_member_is_named():
    simulation = Simulation(System([_Decay("tank")]), 1e-3, 1.0)
    with pytest.raises(ParameterError, match=r"initial_state.tank.pressure_pa = 'an array of shape \(2,\)'"):
        simulation.run_batch({"tank": _DecayParams(rate_ratio=np.array([1.0, 2.0, 3.0]))},
                             initial_state={"tank.pressure_pa": np.array([1.0, 2.0])})
    with pytest.raises(ParameterError, match="a batch needs at least one"):
        simulation.run_batch()
    with pytest.raises(SimulationError, match=r"state tank.pressure_pa \(batch member 1\) diverged"):
        simulation.run_batch({"tank": _DecayParams(rate_ratio=np.array([1.0, -2000.0, 3.0]))})


def test_results_as_pandas_xarray_and_parquet(tmp_path):
    import pandas as pd

    simulation = Simulation(System([_Decay("tank")]), 1e-3, 1.0, output_step_s=0.1)
    single = simulation.run()
    frame = single.to_pandas()
    assert frame.index.name == "time_s" and list(frame.columns) == ["tank.pressure_pa"]
    np.testing.assert_array_equal(frame["tank.pressure_pa"], single["tank.pressure_pa"])
    dataset = single.to_xarray()
    assert dataset["tank.pressure_pa"].attrs["units"] == "Pa" and dataset.attrs["integrator"] == "rk4"
    single.to_parquet(tmp_path / "run.parquet")
    back = pd.read_parquet(tmp_path / "run.parquet")
    np.testing.assert_array_equal(back["tank.pressure_pa"], single["tank.pressure_pa"])
    batch = simulation.run_batch({"tank": _DecayParams(rate_ratio=np.array([1.0, 2.0]))})
    assert batch.to_xarray()["tank.pressure_pa"].dims == ("member", "time_s")
    assert batch.to_pandas().loc[1]["tank.pressure_pa"].iloc[-1] == pytest.approx(np.exp(-2.0), rel=1e-10)


class _CylindersParams(Params):
    rate_ratio: tuple = param((1.0, 2.0, 3.0, 4.0), doc="decay rate of each cylinder's pressure (per second)")
    scale_ratio: float = param(1.0, doc="factor on every rate")


class _Cylinders(Component):
    """Four pressures, each decaying at its own rate: an array-valued state, and its sum."""

    Params = _CylindersParams
    states = ("pressure_pa",)
    outputs = ("pressure_pa", "total_pa")
    feedthrough = False
    shapes = {"pressure_pa": (4,)}

    def initial_state(self, p):
        return {"pressure_pa": jnp.ones(4)}

    def rhs(self, t, x, u, p):
        pressure = x["pressure_pa"]  # shape (4,), or (4, B) in a batch
        rates = jnp.stack([jnp.asarray(r, dtype=float) for r in p.rate_ratio]).reshape(4, *[1] * (pressure.ndim - 1))
        return {"pressure_pa": -p.scale_ratio * rates * pressure}

    def output(self, t, x, u, p):
        return {"pressure_pa": x["pressure_pa"], "total_pa": x["pressure_pa"].sum(axis=0)}


def exact_rates(time_s):
    return np.outer(time_s, [1.0, 2.0, 3.0, 4.0])


def test_array_valued_states_integrate_entry_by_entry(tmp_path):
    simulation = Simulation(System([_Cylinders("cylinders")]), 1e-3, 1.0, output_step_s=0.1)
    result = simulation.run()
    pressures = result["cylinders.pressure_pa"]
    assert pressures.shape == (11, 4)
    exact = np.exp(-exact_rates(result.time_s))
    np.testing.assert_allclose(pressures, exact, rtol=1e-8)  # RK4's error at 1 ms
    np.testing.assert_allclose(result["cylinders.total_pa"], pressures.sum(axis=1), rtol=1e-14)
    traced = jax.jit(lambda p: simulation.solve(p))(System([_Cylinders("cylinders")]).default_params())
    np.testing.assert_allclose(traced["cylinders.pressure_pa"], pressures, rtol=1e-13)
    assert list(result.to_pandas().columns)[:2] == ["cylinders.pressure_pa[0]", "cylinders.pressure_pa[1]"]
    assert result.to_xarray()["cylinders.pressure_pa"].dims == ("time_s", "cylinders.pressure_pa.axis0")
    result.to_csv(tmp_path / "run.csv")
    assert (tmp_path / "run.csv").read_text().splitlines()[0].startswith("time_s,cylinders.pressure_pa[0],")
    batch = simulation.run_batch({"cylinders": _CylindersParams(scale_ratio=np.array([1.0, 5.0]))})
    assert batch["cylinders.pressure_pa"].shape == (2, 11, 4)
    faster = simulation.run({"cylinders": _CylindersParams(scale_ratio=5.0)})
    np.testing.assert_allclose(batch["cylinders.pressure_pa"][1], faster["cylinders.pressure_pa"], rtol=1e-12)
    np.testing.assert_allclose(batch["cylinders.pressure_pa"][0], pressures, rtol=1e-12)


def test_a_wire_between_signals_of_different_shapes_is_refused():
    with pytest.raises(WiringError, match=r"cylinders.pressure_pa of shape \(4,\) cannot feed gain.signal_pa of "
                                          r"shape \(\)"):
        System([_Cylinders("cylinders"), _Gain("gain")], connections={"gain.signal_pa": "cylinders.pressure_pa"})


class _Gain(Component):
    Params = _SampleParams
    inputs = ("signal_pa",)
    outputs = ("signal_pa",)

    def output(self, t, x, u, p):
        return {"signal_pa": 2.0 * u["signal_pa"]}


class _CoastParams(Params):
    initial_speed_rad_s: float = param(200.0, doc="speed at t = 0", gt=0.0)
    deceleration_rad_s2: float = param(50.0, doc="constant deceleration c", ge=0.0)
    rate_ratio: float = param(3.0, doc="decay rate a of the pressure (per second)")


class _Coast(Component):
    """A coasting shaft, dω/dt = -c, and a pressure decaying in time, dp/dt = -a p."""

    Params = _CoastParams
    states = ("speed_rad_s", "pressure_pa")
    outputs = ("speed_rad_s",)
    feedthrough = False

    def initial_state(self, p):
        return {"speed_rad_s": p.initial_speed_rad_s, "pressure_pa": 1.0}

    def rhs(self, t, x, u, p):
        return {"speed_rad_s": -p.deceleration_rad_s2 + 0.0 * x["speed_rad_s"],
                "pressure_pa": -p.rate_ratio * x["pressure_pa"]}

    def output(self, t, x, u, p):
        return {"speed_rad_s": x["speed_rad_s"]}


def test_a_run_in_crank_angle_gives_the_time_of_each_angle():
    """α = ω_0 t - c t²/2, so t(α) = (ω_0 - √(ω_0² - 2cα))/c; p = e^(-a t(α)); ω(α) = √(ω_0² - 2cα)."""
    simulation = Simulation.in_crank_angle(System([_Coast("shaft")]), np.radians(1.0), 8 * np.pi,
                                           speed="shaft.speed_rad_s", output_step_s=np.radians(10.0))
    result = simulation.run()
    angle = result["crank_angle_rad"]
    assert angle[-1] == pytest.approx(8 * np.pi) and result.metadata["independent"] == "crank_angle_rad"
    time = (200.0 - np.sqrt(200.0 ** 2 - 2 * 50.0 * angle)) / 50.0
    np.testing.assert_allclose(result.time_s, time, rtol=1e-10)
    np.testing.assert_allclose(result["shaft.speed_rad_s"], np.sqrt(200.0 ** 2 - 2 * 50.0 * angle), rtol=1e-10)
    np.testing.assert_allclose(result["shaft.pressure_pa"], np.exp(-3.0 * time), rtol=1e-10)
    with pytest.raises(ParameterError, match="speed = 'shaft.sped_rad_s'"):
        Simulation.in_crank_angle(System([_Coast("shaft")]), 0.01, 1.0, speed="shaft.sped_rad_s")


def test_a_run_in_crank_angle_past_the_shaft_stopping_says_so():
    """The coasting shaft stops after α = ω_0²/(2c) = 400 rad; a run to 500 rad cannot be in crank angle."""
    simulation = Simulation.in_crank_angle(System([_Coast("shaft")]), 0.5, 500.0, speed="shaft.speed_rad_s")
    with pytest.raises(SimulationError, match="speed shaft.speed_rad_s fell to zero"):
        simulation.run()


def test_bad_run_arguments_are_named_with_what_is_allowed():
    system = System([_Decay("tank")])
    cases = [(lambda: Simulation(system, 1e-3, 0.0105), r"duration_s = 0.0105: must be a whole multiple of step_s"),
             (lambda: Simulation(system, "1 ms", 1.0), r"step_s = '1 ms': must be a finite number > 0"),
             (lambda: Simulation(system, 1e-3, None), r"duration_s = None: must be a finite number > 0"),
             (lambda: Simulation(system, 1e-3, np.inf), r"duration_s = inf: must be a finite number > 0"),
             (lambda: Simulation(system, 1e-3, 1.0, rtol=True), r"rtol = True: must be a finite number > 0"),
             (lambda: Simulation(system, 1e-3, 1e9), r"would take 1e\+12 steps of 0.001; a run takes at most"),
             (lambda: Simulation(system, 1e-3, 1.0, max_events=0.5), r"max_events = 0.5: must be a whole number"),
             (lambda: Simulation(system, 1e-3, 1.0, record="tank.pressure_pa"), r"record = 'tank.pressure_pa': must "
              "be a list"),
             (lambda: Simulation(system, 1e-3, 1.0).run({"tnak": _DecayParams()}), r"did you mean 'tank'"),
             (lambda: Simulation(system, 1e-3, 1.0).run({"tank": _DecayParams(rate_ratio=np.array([1.0, 2.0]))}),
              r"params.tank.rate_ratio = 'an array of shape \(2,\)': must be a number in a single run"),
             (lambda: Simulation(system, 1e-3, 1.0).run(initial_state={"tank.pressure_pa": np.nan}),
              r"initial_state.tank.pressure_pa = nan: must be finite"),
             (lambda: Simulation(System([_Decay("tank")]), 1e-3, 1.0).run(
                 initial_state={"tank.pressure_pa": np.ones(3)}), r"must have the state's shape \(\)")]
    for make, message in cases:
        with pytest.raises(ParameterError, match=message):
            make()
    sampler = Simulation(_sampler(0.01), 1e-3, 0.1)
    with pytest.raises(ParameterError, match="task.signal_pa = nan: must be finite"):
        sampler.run(inputs={"task.signal_pa": np.full(100, np.nan)})


def test_a_long_run_goes_in_segments_that_report_progress_and_join_seamlessly(monkeypatch):
    # 10 000 steps: segments of 4100 (whole recorded points of 5 steps), the last one past the end;
    # a 7-step sample period that straddles their joins, the input the time
    monkeypatch.setattr(simulation_module, "SEGMENT_STEPS", 4096)
    shares = []
    simulation = Simulation(_sampler(0.007), 1e-3, 10.0, output_step_s=5e-3)
    result = simulation.run(inputs={"task.signal_pa": simulation.time_s}, progress=shares.append)
    assert shares == [0.41, 0.82, 1.0]
    held, time_s = result["task.held_pa"], result.time_s
    np.testing.assert_allclose(held[:-1], np.floor(time_s[:-1] / 0.007 + 1e-9) * 0.007, atol=1e-9)
    assert held[-1] == pytest.approx(9.996)  # the last period end, t = 9.996 s (the input then held at 9.999)


def test_a_run_whose_record_would_not_fit_is_refused_before_it_allocates(monkeypatch):
    monkeypatch.setattr(simulation_module, "MAX_RECORDED_BYTES", 8 * 1000)
    system = System([_Decay("tank")])
    signals = len(Simulation(system, 1e-3, 1e-3).signal_names)
    Simulation(system, 1e-3, 1000 // signals * 1e-3 - 1e-3)  # fits: (steps + 1) points of every signal
    with pytest.raises(ParameterError, match=f"would record 1,001 points of {signals} signals"):
        Simulation(system, 1e-3, 1.0)
    Simulation(system, 1e-3, 1.0, output_step_s=0.1)  # fewer points fit


def test_batch_results_give_final_values_and_csv_per_member(tmp_path):
    simulation = Simulation(System([_Decay("tank")]), 1e-3, 1.0, output_step_s=0.5)
    batch = simulation.run_batch({"tank": _DecayParams(rate_ratio=np.array([1.0, 2.0]))})
    np.testing.assert_allclose(batch.final()["tank.pressure_pa"], np.exp([-1.0, -2.0]), rtol=1e-10)
    batch.to_csv(tmp_path / "batch.csv")
    lines = (tmp_path / "batch.csv").read_text().splitlines()
    assert lines[0] == "member,time_s,tank.pressure_pa" and len(lines) == 1 + 2 * 3


def test_api_arguments_of_the_wrong_type_are_parameter_errors():
    engine = presets.load("crossley-cook")
    simulation = Simulation(engine.system, 1e-3, 0.01)
    point = engine.operating_point
    cases = [({**point, "throttle.angle_rad": "10 deg"}, engine.params, r"throttle.angle_rad = '10 deg': must be a "
              r"number \(SI units\)"),
             ({**point, "throttle.angle_rad": None}, engine.params, "throttle.angle_rad = None: must be a number"),
             ({**point, "throttle.angle_rad": {"a": 1}}, engine.params, "throttle.angle_rad = 'a dict': must be"),
             (point, "si-2l", "params = 'a str': must be a dict of component name"),
             (point, {**engine.params, "manifold": presets.load("si-2l").params["manifold"]},
              "params.manifold = 'enginelab.components.manifold.ManifoldParams': must be "
              "enginelab.components.crossley_cook.ManifoldParams")]
    for inputs, params, message in cases:
        with pytest.raises(ParameterError, match=message):
            simulation.run(params, inputs)


def test_an_input_outside_its_range_is_refused_with_the_time_it_leaves_it():
    engine = presets.load("turbo-diesel-bf6m1015")
    simulation = Simulation(engine.system, 1e-3, 2.0)
    pedal = np.where(simulation.time_s >= 1.5, 1.2, 0.6)
    with pytest.raises(ParameterError, match=r"fueling.pedal_frac = 1.2: must be a finite number ≥ 0 and ≤ 1 "
                                             r"\(at t = 1.5 s\)"):
        simulation.run(engine.params, {**engine.operating_point, "fueling.pedal_frac": pedal})
    assert engine.system.input_bounds["fueling.pedal_frac"] == {"ge": 0.0, "le": 1.0}
