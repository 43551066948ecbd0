"""The crank-angle cylinder as a component on the core: four cylinders phased by their firing order
drive a crankshaft against a load in one System run in crank angle; net IMEP differentiated by
the Wiebe parameters through the core's traced run."""

import math

import jax
import numpy as np
import pytest

import enginelab as el
from enginelab.components import cylinder_cycle as cc
from enginelab.components.crankshaft import Crankshaft, CrankshaftParams

CYCLES = 2
STEPS_PER_CYCLE = 720
FIRING_ORDER = (1, 3, 4, 2)
LOAD_NM = 60.0


@pytest.fixture(scope="module")
def engine():
    """si-2l's four cylinders on a crankshaft of 0.15 kg·m² under 60 N·m, from 2000 rpm, two cycles."""
    chosen = el.presets.load("si-2l", kind="cylinder")
    system = el.System([Crankshaft("crankshaft", angle=True),
                        cc.Cylinder("cylinders", chosen.model, firing_order=FIRING_ORDER)],
                       connections={"cylinders.crank_angle_rad": "crankshaft.crank_angle_rad",
                                    "cylinders.speed_rad_s": "crankshaft.speed_rad_s",
                                    "crankshaft.engine_torque_nm": "cylinders.engine_torque_nm"},
                       inputs=["crankshaft.load_torque_nm", *(f"cylinders.{n}" for n in cc.CONDITIONS[1:])])
    step = cc.CYCLE_ANGLE_RAD / STEPS_PER_CYCLE
    simulation = el.Simulation.in_crank_angle(system, step, CYCLES * cc.CYCLE_ANGLE_RAD,
                                              speed="crankshaft.speed_rad_s", prepare=False)
    c = chosen.conditions
    shaft = CrankshaftParams(inertia_kg_m2=0.15, initial_speed_rad_s=c.speed_rad_s)
    inputs = {"crankshaft.load_torque_nm": LOAD_NM, **{f"cylinders.{n}": getattr(c, n) for n in cc.CONDITIONS[1:]}}
    result = simulation.run({"crankshaft": shaft, "cylinders": chosen.params}, inputs,
                            {"crankshaft.crank_angle_rad": cc.CYCLE_START_RAD})
    return chosen, shaft, result


def test_four_cylinders_drive_the_crankshaft_and_the_energy_balances(engine):
    """½ J (ω_end² - ω_0²) = Σ_j ∮ p_j dV_j - T_load Δα over whole cycles (the crankcase pressure's
    work ∮ p_0 dV is nil over a cycle): the shaft's kinetic energy against the cylinders' own work
    integrals, to 1e-6 of the work."""
    _, shaft, result = engine
    speed = result["crankshaft.speed_rad_s"]
    work = result["cylinders.work_j"]  # [points, cylinders]
    indicated = float(np.sum(work[-1] - work[0]))
    kinetic = 0.5 * shaft.inertia_kg_m2 * (speed[-1] ** 2 - speed[0] ** 2)
    load = LOAD_NM * CYCLES * cc.CYCLE_ANGLE_RAD
    assert work.shape[1] == 4 and indicated > load  # the engine makes more than its load takes: it speeds up
    assert kinetic == pytest.approx(indicated - load, rel=1e-6 * indicated / (indicated - load))


def test_the_cylinders_fire_in_their_order_180_degrees_apart(engine):
    """Firing order 1-3-4-2: in the last cycle each cylinder's peak pressure comes 180° after the
    one before it in the order."""
    _, _, result = engine
    angle = np.asarray(result["crank_angle_rad"]) + cc.CYCLE_START_RAD
    last = angle >= angle[-1] - cc.CYCLE_ANGLE_RAD
    peaks = {cylinder: angle[last][np.argmax(result["cylinders.pressure_pa"][last, cylinder - 1])]
             for cylinder in FIRING_ORDER}
    gaps = [math.degrees(peaks[b] - peaks[a]) % 720.0 for a, b in zip(FIRING_ORDER, FIRING_ORDER[1:])]
    np.testing.assert_allclose(gaps, 180.0, atol=1.0)


@pytest.mark.slow  # its own compilation: the longest in the suite
def test_net_imep_is_differentiated_by_the_wiebe_parameters_through_the_core():
    """dIMEP/dΔα and dIMEP/dm, the gradient by forward mode through the core's run of si-2l's
    cylinder (one cycle at 1 °CA from its start), agree with central differences to 1e-6."""
    chosen = el.presets.load("si-2l", kind="cylinder")
    model, p, c = chosen.model, chosen.params, chosen.conditions

    @jax.jit
    def net_imep(duration_rad, shape):
        q = p.replace(wiebe_duration_rad=(duration_rad,), wiebe_shape_ratio=(shape,))
        angles, history, latches, starts = cc.run_cycles(model, q, c, 1, STEPS_PER_CYCLE)
        return cc.cycle_kpis(model, q, c, angles, history, latches, starts)["net_imep_pa"]

    duration, shape = p.wiebe_duration_rad[0], p.wiebe_shape_ratio[0]
    gradient = jax.jit(jax.jacfwd(net_imep, argnums=(0, 1)))(duration, shape)
    h = 1e-5
    for index in range(2):
        def moved(step, index=index):
            args = [duration, shape]
            args[index] += step
            return float(net_imep(*args))
        central = (moved(h) - moved(-h)) / (2 * h)
        assert float(gradient[index]) == pytest.approx(central, rel=1e-6)
        assert abs(central) > 1e3  # a burn's duration and shape move the IMEP
