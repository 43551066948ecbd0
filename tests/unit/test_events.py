"""Located events, with fixed steps and with diffrax's adaptive solvers, against analytic event times."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from enginelab.core.component import Component
from enginelab.core.simulation import Simulation
from enginelab.core.system import System
from enginelab.errors import ParameterError, WiringError
from enginelab.params import Params, param

GRAVITY = 9.81


class BallParams(Params):
    initial_height_m: float = param(1.0, doc="height at t = 0 (at rest)", gt=0.0)
    restitution_ratio: float = param(0.8, doc="rebound speed over impact speed", ge=0.0, le=1.0)


class BouncingBall(Component):
    """ḣ = v, v̇ = -g; at h = 0 falling, v → -e v."""

    Params = BallParams
    states = ("height_m", "velocity_m_s")
    discrete_states = ("bounces_count", "last_impact_s")
    outputs = ("height_m",)
    feedthrough = False
    events = {"impact": "falling"}

    def initial_state(self, p):
        return {"height_m": p.initial_height_m, "velocity_m_s": 0.0}

    def initial_discrete_state(self, p):
        return {"bounces_count": 0.0, "last_impact_s": 0.0}

    def rhs(self, t, x, u, p):
        return {"height_m": x["velocity_m_s"], "velocity_m_s": -GRAVITY + 0.0 * x["height_m"]}

    def output(self, t, x, u, p):
        return {"height_m": x["height_m"]}

    def event_conditions(self, t, x, u, p):
        return {"impact": x["height_m"]}

    def on_event(self, name, t, x, d, u, p):
        return ({"height_m": 0.0 * x["height_m"], "velocity_m_s": -p.restitution_ratio * x["velocity_m_s"]},
                {"bounces_count": d["bounces_count"] + 1.0, "last_impact_s": t + 0.0 * d["last_impact_s"]})


def impact_times_s(h0=1.0, e=0.8, count=4):
    first = math.sqrt(2 * h0 / GRAVITY)
    speed = GRAVITY * first
    return [first + sum(2 * e ** k * speed / GRAVITY for k in range(1, n + 1)) for n in range(count)]


@pytest.mark.parametrize("method", ["rk4", "heun", "tsit5", "kvaerno5"])
def test_a_bouncing_ball_hits_the_ground_at_the_analytic_times(method):
    """Free fall is a quadratic in t, which these methods integrate exactly: the impacts are located
    to 1e-9 s, and the ball never goes below the ground."""
    times = impact_times_s()
    simulation = Simulation(System([BouncingBall("ball")]), 1e-2, 2.5, method=method)
    result = simulation.run()
    impacts = result["ball.last_impact_s"]
    count = result["ball.bounces_count"]
    assert count[-1] == 4 and times[3] < 2.5
    for n, expected in enumerate(times):
        after = np.flatnonzero(count == n + 1)[0]  # the first recorded point after impact n + 1
        assert impacts[after] == pytest.approx(expected, abs=1e-9)
    assert np.all(result["ball.height_m"] > -1e-9)
    # the Result says which events fired, how often and (to a recorded point) when
    assert result.events == {"ball.impact": 4}
    fired = result.event_times("ball.impact")
    assert len(fired) == 4 and np.all((fired > times) & (fired <= np.array(times) + 1e-2 + 1e-12))


def test_events_are_located_however_seldom_the_run_records():
    """Recording only the start and the end (250 steps between them) locates the same impacts."""
    final = Simulation(System([BouncingBall("ball")]), 1e-2, 2.5, output_step_s=2.5).run().final()
    assert final["ball.bounces_count"] == 4
    assert final["ball.last_impact_s"] == pytest.approx(impact_times_s()[3], abs=1e-9)


@pytest.mark.parametrize("method", ["rk4", "tsit5"])
def test_event_times_are_differentiated_exactly(method):
    """The second impact t₂ = (1 + 2e) t₁ with t₁ = √(2h/g): dt₂/de = 2 t₁, dt₂/dh = (1 + 2e)/(g t₁),
    through the located events (forward mode, both derivatives in one pass)."""
    simulation = Simulation(System([BouncingBall("ball")]), 1e-3, 1.5, method=method)
    result, derivatives = simulation.sensitivities(None, {}, ["ball.restitution_ratio", "ball.initial_height_m"])
    first = math.sqrt(2.0 / GRAVITY)
    assert result["ball.last_impact_s"][-1] == pytest.approx(2.6 * first, rel=1e-9)
    assert derivatives["ball.restitution_ratio"]["ball.last_impact_s"][-1] == pytest.approx(2.0 * first, rel=1e-9)
    assert derivatives["ball.initial_height_m"]["ball.last_impact_s"][-1] == pytest.approx(2.6 / (GRAVITY * first),
                                                                                          rel=1e-9)


class ShaftsParams(Params):
    inertia_a_kg_m2: float = param(0.2, doc="inertia of the driving side", gt=0.0)
    inertia_b_kg_m2: float = param(0.6, doc="inertia of the driven side", gt=0.0)
    capacity_nm: float = param(30.0, doc="friction torque of the slipping clutch", gt=0.0)
    initial_speed_a_rad_s: float = param(200.0, doc="speed of side a at t = 0", ge=0.0)


class LockingShafts(Component):
    """Two inertias joined by a slipping clutch of constant friction torque; they lock when their
    speeds meet and then turn together. The mode (slipping, locked) is a discrete state, so that the
    rates are smooth within each mode and the crossing can be located."""

    Params = ShaftsParams
    states = ("speed_a_rad_s", "speed_b_rad_s")
    discrete_states = ("locked_frac",)
    outputs = ("slip_rad_s",)
    feedthrough = False
    events = {"lock": "either"}

    def initial_state(self, p):
        return {"speed_a_rad_s": p.initial_speed_a_rad_s, "speed_b_rad_s": 0.0}

    def initial_discrete_state(self, p):
        return {"locked_frac": 0.0}

    def rhs(self, t, x, u, p):
        torque = p.capacity_nm * (1.0 - x["locked_frac"])  # a slips ahead of b until they lock
        return {"speed_a_rad_s": -torque / p.inertia_a_kg_m2, "speed_b_rad_s": torque / p.inertia_b_kg_m2}

    def output(self, t, x, u, p):
        return {"slip_rad_s": x["speed_a_rad_s"] - x["speed_b_rad_s"]}

    def event_conditions(self, t, x, u, p):
        return {"lock": jnp.where(x["locked_frac"] > 0.5, 1.0, x["speed_a_rad_s"] - x["speed_b_rad_s"])}

    def on_event(self, name, t, x, d, u, p):
        common = (p.inertia_a_kg_m2 * x["speed_a_rad_s"] + p.inertia_b_kg_m2 * x["speed_b_rad_s"]) / (
            p.inertia_a_kg_m2 + p.inertia_b_kg_m2)
        return {"speed_a_rad_s": common, "speed_b_rad_s": common}, {"locked_frac": 1.0 + 0.0 * d["locked_frac"]}


@pytest.mark.parametrize("method", ["rk4", "tsit5"])
def test_two_inertias_lock_when_their_speeds_meet(method):
    """Slip falls at T (1/J_a + 1/J_b): lock at t = ω_0 / (T (1/J_a + 1/J_b)) = 1.0 s, then both turn at
    the momentum-conserving speed J_a ω_0 / (J_a + J_b) = 50 rad/s."""
    p = ShaftsParams()
    lock_s = p.initial_speed_a_rad_s / (p.capacity_nm * (1 / p.inertia_a_kg_m2 + 1 / p.inertia_b_kg_m2))
    simulation = Simulation(System([LockingShafts("clutch")]), 3e-3, 667 * 3e-3, method=method)
    result = simulation.run()
    locked = result["clutch.locked_frac"]
    first_locked = result.time_s[np.flatnonzero(locked == 1.0)[0]]
    assert lock_s == pytest.approx(1.0) and first_locked - 3e-3 < lock_s <= first_locked
    np.testing.assert_allclose(result["clutch.speed_a_rad_s"][locked == 1.0], 50.0, rtol=1e-12)
    np.testing.assert_allclose(result["clutch.speed_b_rad_s"][locked == 1.0], 50.0, rtol=1e-12)
    slipping = result.time_s < lock_s - 1e-9
    np.testing.assert_allclose(result["clutch.slip_rad_s"][slipping], 200.0 * (1 - result.time_s[slipping] / lock_s),
                               atol=1e-9)


def test_unknown_methods_and_event_directions_are_refused():
    with pytest.raises(ParameterError, match="method = 'tsit4'.*tsit5"):
        Simulation(System([BouncingBall("ball")]), 1e-2, 1.0, method="tsit4")
    with pytest.raises(WiringError, match="events"):
        class Wrong(BouncingBall):  # noqa: F841
            events = {"impact": "down"}


def test_a_batch_with_events_gives_each_member_its_single_run():
    simulation = Simulation(System([BouncingBall("ball")]), 1e-2, 1.5, method="rk4")
    restitution = np.array([0.7, 0.8])
    batch = simulation.run_batch({"ball": BallParams(restitution_ratio=restitution)},
                                 initial_state={"ball.height_m": np.array([1.0, 0.5])})
    for i, (e, h0) in enumerate(zip(restitution, (1.0, 0.5))):
        single = simulation.run({"ball": BallParams(restitution_ratio=float(e))}, initial_state={"ball.height_m": h0})
        np.testing.assert_allclose(batch["ball.height_m"][i], single["ball.height_m"], rtol=1e-12, atol=1e-12)
        last = max(t for t in impact_times_s(h0, e, count=8) if t < 1.5)
        assert batch["ball.last_impact_s"][i][-1] == pytest.approx(last, abs=1e-9)
        assert batch.events["ball.impact"][i] == sum(t < 1.5 for t in impact_times_s(h0, e, count=8))


def test_an_overloaded_engine_stalls_at_a_located_time_and_stands_still():
    """Crossley & Cook's engine at its published point under 120 N·m: the speed falls through the
    stall speed (a located event) and stays at 0, instead of the regressions running it backwards."""
    from enginelab.assemblies import crossley_cook_engine
    from enginelab.components.crankshaft import Crankshaft

    system = crossley_cook_engine()
    system = System([*(c for c in system.components.values() if c.name != "crankshaft"),
                     Crankshaft("crankshaft", stall=True)], system.connections, system.inputs)
    simulation = Simulation(system, 1e-3, 4.0)
    result = simulation.run(inputs={"throttle.angle_rad": np.radians(8.97), "crankshaft.load_torque_nm": 120.0})
    speed, stalled = result["crankshaft.speed_rad_s"], result["crankshaft.stalled_frac"]
    assert stalled[-1] == 1.0 and np.all(speed >= 0.0)
    first = np.flatnonzero(stalled == 1.0)[0]
    assert speed[first - 1] > 30.0 and np.all(speed[first:] == 0.0)
    # the last step before the stall ends above the stall speed, and the drop over a step is small
    assert speed[first - 1] - 30.0 < abs(speed[first - 1] - speed[first - 2]) + 1e-9


class SwitchParams(Params):
    switch_time_s: float = param(0.5, doc="time from which the command is on", ge=0.0)


class SampledSwitch(Component):
    """A sampled controller (period 0.1 s) whose command steps from 0 to 1 at the sample at 0.5 s."""

    Params = SwitchParams
    discrete_states = ("command_frac",)
    outputs = ("command_frac",)
    feedthrough = False

    def initial_discrete_state(self, p):
        return {"command_frac": 0.0}

    def output(self, t, x, u, p):
        return {"command_frac": x["command_frac"]}

    def update(self, t, x, d, u, p):
        return x, {"command_frac": jnp.where(t >= p.switch_time_s - 1e-9, 1.0, 0.0) + 0.0 * d["command_frac"]}


class Latch(Component):
    """Released (an event) when the command rises past one half; a clock runs meanwhile."""

    Params = SwitchParams
    states = ("clock_s",)
    discrete_states = ("released_frac", "release_time_s")
    inputs = ("command_frac",)
    outputs = ("released_frac",)
    feedthrough = False
    events = {"release": "falling"}

    def initial_state(self, p):
        return {"clock_s": 0.0}

    def initial_discrete_state(self, p):
        return {"released_frac": 0.0, "release_time_s": -1.0}

    def rhs(self, t, x, u, p):
        return {"clock_s": 1.0 + 0.0 * x["clock_s"]}

    def output(self, t, x, u, p):
        return {"released_frac": x["released_frac"]}

    def event_conditions(self, t, x, u, p):
        return {"release": jnp.where(x["released_frac"] > 0.5, 1.0, 0.5 - u["command_frac"])}

    def on_event(self, name, t, x, d, u, p):
        return x, {"released_frac": 1.0 + 0.0 * d["released_frac"], "release_time_s": t + 0.0 * d["release_time_s"]}


def test_a_condition_switched_by_a_sampled_update_is_an_event_at_the_update():
    """The command jumps between two steps, so no step sees the condition cross inside it: the
    event is taken at the update itself, at 0.5 s."""
    system = System([SampledSwitch("controller", sample_period_s=0.1), Latch("latch")],
                    connections={"latch.command_frac": "controller.command_frac"})
    result = Simulation(system, 0.01, 1.0).run()
    assert float(result["latch.released_frac"][-1]) == 1.0
    assert float(result["latch.release_time_s"][-1]) == pytest.approx(0.5, abs=1e-12)


class MarksParams(Params):
    early_s: float = param(0.3, doc="time of the first event", gt=0.0)
    late_s: float = param(0.6, doc="time of the second event", gt=0.0)
    together_s: float = param(0.8, doc="time of the two events that happen together", gt=0.0)


class Marks(Component):
    """A clock with four events: at 0.3 s, at 0.6 s, and two at 0.8 s. Each appends its digit to a
    code (code → 10 code + digit), so that the code tells which effects applied and in what order."""

    Params = MarksParams
    states = ("clock_s",)
    discrete_states = ("code_count",)
    outputs = ("clock_s",)
    feedthrough = False
    events = {"early": "rising", "late": "rising", "together_a": "rising", "together_b": "rising"}

    def initial_state(self, p):
        return {"clock_s": 0.0}

    def initial_discrete_state(self, p):
        return {"code_count": 0.0}

    def rhs(self, t, x, u, p):
        return {"clock_s": 1.0 + 0.0 * x["clock_s"]}

    def output(self, t, x, u, p):
        return {"clock_s": x["clock_s"]}

    def event_conditions(self, t, x, u, p):
        clock = x["clock_s"]
        return {"early": clock - p.early_s, "late": clock - p.late_s, "together_a": clock - p.together_s,
                "together_b": 2.0 * (clock - p.together_s)}

    def on_event(self, name, t, x, d, u, p):
        digit = {"early": 1.0, "late": 2.0, "together_a": 3.0, "together_b": 4.0}[name]
        return x, {"code_count": 10.0 * d["code_count"] + digit}


@pytest.mark.parametrize("method", ["rk4", "tsit5"])
def test_events_crossed_in_one_step_are_all_applied_in_time_order(method):
    """Four crossings in one step of 1 s: each effect applies on the states the one before left, in
    time order, and the two at the same time in the order the component declares them (code 1234)."""
    simulation = Simulation(System([Marks("marks")]), 1.0, 2.0, method=method, max_events=3)
    assert simulation.run().final()["marks.code_count"] == 1234.0


def test_two_events_switched_by_one_update_are_both_applied():
    """One sampled command releases two latches at the same update: both are released at 0.5 s
    (the second effect does not undo the first)."""
    system = System([SampledSwitch("controller", sample_period_s=0.1), Latch("first"), Latch("second")],
                    connections={"first.command_frac": "controller.command_frac",
                                 "second.command_frac": "controller.command_frac"})
    final = Simulation(system, 0.01, 1.0).run().final()
    assert final["first.released_frac"] == final["second.released_frac"] == 1.0
    assert final["first.release_time_s"] == pytest.approx(0.5, abs=1e-12)
    assert final["second.release_time_s"] == pytest.approx(0.5, abs=1e-12)


class TurningShafts(LockingShafts):
    """The locking shafts with side a's angle: after the lock it turns at the common speed, so its
    angle at the end depends on when the lock happened."""

    states = (*LockingShafts.states, "angle_a_rad")

    def initial_state(self, p):
        return {**super().initial_state(p), "angle_a_rad": 0.0}

    def rhs(self, t, x, u, p):
        return {**super().rhs(t, x, u, p), "angle_a_rad": x["speed_a_rad_s"]}

    def on_event(self, name, t, x, d, u, p):
        speeds, mode = super().on_event(name, t, x, d, u, p)
        return {**speeds, "angle_a_rad": x["angle_a_rad"]}, mode


def test_reverse_mode_gradient_through_a_located_clutch_lock():
    """θ_a(2 s) = ω₀ t_l - T t_l²/(2 J_a) + ω_c (2 s - t_l) with the lock at t_l = ω₀ / (T (1/J_a +
    1/J_b)); side a meets ω_c at the lock, so dθ_a/dT = -t_l²/(2 J_a) = -2.5 rad per N·m at T = 30
    N·m. The gradient by reverse mode through the located lock agrees with it and with central
    differences of the run."""
    steps = 666
    simulation = Simulation(System([TurningShafts("clutch")]), 3e-3, steps * 3e-3, output_step_s=steps * 3e-3)
    base = ShaftsParams()

    def angle(capacity_nm):
        return simulation.solve({"clutch": base.replace(capacity_nm=capacity_nm)})["clutch.angle_a_rad"][-1]

    gradient = float(jax.grad(angle)(30.0))
    h = 1e-3
    central = (float(angle(30.0 + h)) - float(angle(30.0 - h))) / (2 * h)
    lock_s = base.initial_speed_a_rad_s / (30.0 * (1 / base.inertia_a_kg_m2 + 1 / base.inertia_b_kg_m2))
    assert gradient == pytest.approx(-lock_s ** 2 / (2 * base.inertia_a_kg_m2), rel=1e-6)
    assert gradient == pytest.approx(central, rel=1e-6)


class FragileBall(BouncingBall):
    failures = {"impact": "the ball broke"}


@pytest.mark.parametrize("method", ["rk4", "tsit5"])
def test_a_stop_event_ends_the_run_at_its_nth_occurrence_and_a_failure_at_its_first(method):
    """``stop_at`` with ``simulation.stops_left_count`` = 3 ends the run at the third impact; a
    failure event ends it at the first, typed, at the analytic time; the states hold from there."""
    times = impact_times_s()
    stopped = Simulation(System([BouncingBall("ball")]), 1e-2, 2.5, method=method, stop_at="ball.impact").run(
        initial_state={"simulation.stops_left_count": 3})
    assert stopped.stopped and stopped.failure is None
    assert stopped.final()["simulation.stop_time_s"] == pytest.approx(times[2], abs=1e-9)
    assert stopped.final()["ball.bounces_count"] == 3
    after = stopped.time_s > times[2] + 1e-2
    assert np.ptp(stopped["ball.height_m"][after]) == 0.0  # held
    broken = Simulation(System([FragileBall("ball")]), 1e-2, 2.5, method=method).run()
    assert not broken.stopped and broken.failure.event == "ball.impact"
    assert broken.failure.reason == "the ball broke" and broken.failure.time_s == pytest.approx(times[0], abs=1e-9)
    assert broken.final()["ball.bounces_count"] == 1


def test_stop_at_names_an_event_of_the_system():
    with pytest.raises(ParameterError, match="stop_at.*did you mean 'ball.impact'"):
        Simulation(System([BouncingBall("ball")]), 1e-2, 2.5, stop_at="ball.impakt")
