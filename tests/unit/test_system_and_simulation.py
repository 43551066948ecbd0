"""System wiring checks and the fixed-step simulation (RK4 in lax.scan)."""

import numpy as np
import pytest

from enginelab.components.crankshaft import Crankshaft
from enginelab.core.component import Component
from enginelab.core.simulation import Simulation
from enginelab.core.system import System
from enginelab.errors import ParameterError, SimulationError, WiringError
from enginelab.params import Params, param


class DecayParams(Params):
    rate_ratio: float = param(2.0, doc="decay rate a in dx/dt = -a x + u (per second)")
    initial_pressure_pa: float = param(1.0, doc="x(0)")


class Decay(Component):
    """dx/dt = -a x + u: exact solution known."""

    Params = DecayParams
    states = ("pressure_pa",)
    inputs = ("source_pa",)
    outputs = ("pressure_pa",)
    feedthrough = False

    def initial_state(self, p):
        return {"pressure_pa": p.initial_pressure_pa}

    def rhs(self, t, x, u, p):
        return {"pressure_pa": -p.rate_ratio * x["pressure_pa"] + u["source_pa"]}

    def output(self, t, x, u, p):
        return {"pressure_pa": x["pressure_pa"]}


class Gain(Component):
    Params = DecayParams
    inputs = ("signal_pa",)
    outputs = ("signal_pa",)

    def output(self, t, x, u, p):
        return {"signal_pa": 2.0 * u["signal_pa"]}


class TorqueSource(Component):
    Params = DecayParams
    inputs = ("speed_rad_s",)
    outputs = ("torque_nm",)

    def output(self, t, x, u, p):
        return {"torque_nm": 10.0 - 0.1 * u["speed_rad_s"]}


@pytest.mark.parametrize("method, order", [("rk4", 4), ("heun", 2), ("euler", 1)])
def test_each_method_converges_at_its_order_to_the_exact_solution(method, order):
    system = System([Decay("tank")], inputs=["tank.source_pa"])
    errors = []
    for step in (0.02, 0.01):
        result = Simulation(system, step, 2.0, method=method).run(inputs={"tank.source_pa": 0.0})
        errors.append(abs(result["tank.pressure_pa"][-1] - np.exp(-4.0)))
        assert result.metadata["integrator"] == method
    assert errors[0] / errors[1] == pytest.approx(2.0 ** order, rel=0.05)


def test_an_unknown_method_is_refused_with_the_choices():
    with pytest.raises(ParameterError, match="method = 'rk45'.*rk4"):
        Simulation(System([Decay("tank")], inputs=["tank.source_pa"]), 0.01, 1.0, method="rk45")


def test_time_varying_input_as_an_array():
    """dx/dt = -2x + sin t, x(0) = 1: x = 1.2 e^(-2t) + (2 sin t - cos t)/5; inputs are interpolated
    linearly within a step, so the error is second order in the step."""
    system = System([Decay("tank")], inputs=["tank.source_pa"])
    sim = Simulation(system, 1e-3, 5.0)
    result = sim.run(inputs={"tank.source_pa": np.sin(sim.time_s)})
    exact = 1.2 * np.exp(-2 * result.time_s) + (2 * np.sin(result.time_s) - np.cos(result.time_s)) / 5
    np.testing.assert_allclose(result["tank.pressure_pa"], exact, atol=1e-7)


def test_divergence_names_the_state_and_the_time():
    system = System([Decay("tank")], inputs=["tank.source_pa"])
    params = {"tank": DecayParams(rate_ratio=-2000.0)}
    with pytest.raises(SimulationError, match=r"state tank.pressure_pa diverged \(not finite\) at t = 0.3"):
        Simulation(system, 1e-3, 1.0).run(params, inputs={"tank.source_pa": 0.0})


def test_missing_and_unknown_inputs_are_named():
    system = System([Decay("tank")], inputs=["tank.source_pa"])
    with pytest.raises(ParameterError) as info:
        Simulation(system, 0.1, 1.0).run(inputs={"tank.sourc_pa": 1.0})
    assert [p.path for p in info.value.problems] == ["tank.source_pa", "tank.sourc_pa"]


def test_wiring_errors_are_reported_together():
    with pytest.raises(WiringError) as info:
        System([Decay("tank"), Crankshaft("shaft")],
               connections={"shaft.engine_torque_nm": "tank.pressure_pa", "shaft.missing_nm": "tank.pressure_pa"})
    text = str(info.value)
    assert "tank.pressure_pa [Pa] cannot feed shaft.engine_torque_nm [N·m]" in text
    assert "'shaft.missing_nm' is not a component input" in text
    assert "unconnected inputs: shaft.load_torque_nm, tank.source_pa" in text


def test_algebraic_loop_is_named():
    with pytest.raises(WiringError, match=r"algebraic loop: a.signal_pa -> b.signal_pa -> a.signal_pa"):
        System([Gain("a"), Gain("b")], connections={"a.signal_pa": "b.signal_pa", "b.signal_pa": "a.signal_pa"})


def test_a_state_breaks_the_loop():
    engine = System([TorqueSource("engine"), Crankshaft("shaft")],
                    connections={"engine.speed_rad_s": "shaft.speed_rad_s",
                                 "shaft.engine_torque_nm": "engine.torque_nm"},
                    inputs=["shaft.load_torque_nm"])
    assert [name for name, _ in engine.order] == ["shaft", "engine"]
    result = Simulation(engine, 1e-2, 30.0).run(
        {"engine": DecayParams(), "shaft": engine.default_params()["shaft"].replace(initial_speed_rad_s=10.0)},
        inputs={"shaft.load_torque_nm": 4.0})
    assert result["shaft.speed_rad_s"][-1] == pytest.approx(60.0, rel=1e-6)  # 10 - 0.1 ω = 4


def test_component_names_need_unit_suffixes():
    with pytest.raises(WiringError, match="no unit suffix"):
        class Bad(Component):  # noqa: F841
            states = ("pressure",)


def test_system_parameters_report_full_key_paths():
    system = System([Decay("tank")], inputs=["tank.source_pa"])
    with pytest.raises(ParameterError) as info:
        system.params_from_dict({"tank.rate_ratio": "fast", "tnk.initial_pressure_pa": 1.0})
    text = str(info.value)
    assert "did you mean 'tank'" in text and "tank.rate_ratio = 'fast'" in text


def test_fixed_params_give_the_same_run_and_refuse_others():
    system = System([Decay("tank")], inputs=["tank.source_pa"])
    params = {"tank": DecayParams(rate_ratio=3.0)}
    free = Simulation(system, 1e-2, 1.0).run(params, inputs={"tank.source_pa": 1.0})
    fixed = Simulation(system, 1e-2, 1.0, fixed_params=params)
    np.testing.assert_allclose(fixed.run(inputs={"tank.source_pa": 1.0})["tank.pressure_pa"], free["tank.pressure_pa"],
                               rtol=1e-13)
    with pytest.raises(ParameterError, match="compiled for fixed_params"):
        fixed.run({"tank": DecayParams(rate_ratio=4.0)}, inputs={"tank.source_pa": 1.0})


def test_record_narrows_the_outputs_and_refuses_unknown_names():
    system = System([Decay("tank"), Gain("gain")], connections={"gain.signal_pa": "tank.pressure_pa"},
                    inputs=["tank.source_pa"])
    full = Simulation(system, 0.01, 1.0).run(inputs={"tank.source_pa": 1.0})
    narrow = Simulation(system, 0.01, 1.0, record=[]).run(inputs={"tank.source_pa": 1.0})
    assert "gain.signal_pa" in full.signals and "gain.signal_pa" not in narrow.signals
    np.testing.assert_array_equal(narrow["tank.pressure_pa"], full["tank.pressure_pa"])  # states always
    with pytest.raises(ParameterError, match="record = 'gain.signal'.*gain.signal_pa"):
        Simulation(system, 0.01, 1.0, record=["gain.signal"])


class Tank(Component):
    """A state with two outputs: the level (state only) and the level plus a feed (reads the feed)."""

    Params = DecayParams
    states = ("pressure_pa",)
    inputs = ("feed_pa",)
    outputs = ("pressure_pa", "total_pa")
    feedthrough = {"total_pa": ("feed_pa",)}

    def initial_state(self, p):
        return {"pressure_pa": p.initial_pressure_pa}

    def rhs(self, t, x, u, p):
        return {"pressure_pa": -p.rate_ratio * x["pressure_pa"]}

    def output(self, t, x, u, p):
        return {"pressure_pa": x["pressure_pa"], "total_pa": x["pressure_pa"] + u["feed_pa"]}


def test_a_state_only_output_of_a_feedthrough_component_closes_a_loop():
    """tank.pressure_pa -> gain -> tank.feed_pa -> tank.total_pa: no loop, since the level reads no input;
    total = x + 2x = 3 e^(-a t)."""
    system = System([Tank("tank"), Gain("gain")],
                    connections={"gain.signal_pa": "tank.pressure_pa", "tank.feed_pa": "gain.signal_pa"})
    assert system.order == [("tank", ("pressure_pa",)), ("gain", ("signal_pa",)), ("tank", ("total_pa",))]
    result = Simulation(system, 1e-3, 1.0).run()
    np.testing.assert_allclose(result["tank.total_pa"], 3 * np.exp(-2.0 * result.time_s), rtol=1e-10)


def test_a_loop_through_a_declared_dependency_is_named_by_its_signals():
    with pytest.raises(WiringError, match=r"loop: tank.total_pa -> gain.signal_pa -> tank.total_pa"):
        System([Tank("tank"), Gain("gain")],
               connections={"gain.signal_pa": "tank.total_pa", "tank.feed_pa": "gain.signal_pa"})


def test_a_feedthrough_mapping_must_name_outputs_and_inputs():
    with pytest.raises(WiringError, match="feedthrough: total, fed_pa not among its outputs and inputs"):
        class Wrong(Tank):  # noqa: F841
            feedthrough = {"total": ("feed_pa",), "total_pa": ("fed_pa",)}
