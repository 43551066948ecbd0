"""Closed-loop ignition control across cycles (Kiencke & Nielsen section 3.1.6, Figure 3.13).

Cycle after cycle, the crank-angle cylinder (:mod:`enginelab.components.cylinder_cycle`) runs with the
ignition angle the controller set; the angle of 50 % burnt (CA50), found from the cycle's own
pressure trace by the heat-release analysis (:mod:`enginelab.analysis.heat_release`) as an ECU with a
pressure sensor would, is compared with its target, and an integral controller moves the
ignition angle for the next cycle:

    α_ign[k+1] = α_ign[k] - K (CA50[k] - CA50_target),

clipped to the cylinder's closed part. Cycle-to-cycle variation: each cycle's burn starts later
by a seeded random N(0, σ_start) and lasts a random factor exp(N(0, σ_duration)) of its nominal
duration. Because the variation is large, the gain must be small: the seed's "controller time
constant must be relatively large".

The loop is a System run by the core's Simulation in crank angle: the cylinder on a dynamometer
and the controller (:class:`CA50Controller`), which samples the cylinder's pressure and volume at
every step, finds CA50 at the end of each cycle and sets the next cycle's ignition angle; the
variation comes in as the cylinder's per-cycle inputs ``burn_delay_rad`` and
``burn_duration_ratio``. The run records once a cycle; its Result's per-cycle table holds the
ignition angle used, the CA50 found and the net IMEP of every controlled cycle.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import jax
import jax.numpy as jnp
import numpy as np

from ..analysis import heat_release
from ..components import cylinder_cycle as cc
from ..components.dynamometer import Dynamometer, DynamometerParams
from ..core.component import Component
from ..core.results import Result
from ..core.simulation import Simulation
from ..core.system import System
from ..errors import ParameterError, Problem
from ..params import Params, param
from ..physics import combustion
from ..physics.four_stroke import CYCLE_ANGLE_RAD


@dataclasses.dataclass(frozen=True)
class IgnitionControl:
    """The loop: a CA50 target, the integral gain per cycle (degrees of ignition per degree of CA50
    error), the cycles run, the variation and its seed."""

    target_ca50_rad: float = math.radians(8.0)
    gain_ratio: float = 0.3
    cycles: int = 60
    start_sigma_rad: float = 0.0
    duration_sigma_ratio: float = 0.0
    seed: int = 0

    def problems(self) -> list[Problem]:
        problems = []
        if self.cycles < 2:
            problems.append(Problem("cycles", self.cycles, "must be at least 2"))
        for name in ("start_sigma_rad", "duration_sigma_ratio"):
            if not getattr(self, name) >= 0.0:
                problems.append(Problem(name, getattr(self, name), "must be ≥ 0"))
        return problems


class CA50ControllerParams(Params):
    """The integral loop on CA50 (section 3.1.6): its target, gain, and the range the ignition angle
    is kept in (the cylinder's closed part)."""

    target_ca50_rad: float = param(math.radians(8.0), doc="the CA50 the loop holds, from firing TDC")
    gain_ratio: float = param(0.3, doc="integral gain K per cycle: degrees of ignition per degree of CA50 error "
                              "(beyond 2 the loop of a cycle's delay oscillates and grows)", gt=0.0, lt=2.0)
    earliest_ignition_rad: float = param(math.radians(-140.0), doc="the earliest ignition angle the loop sets")
    latest_ignition_rad: float = param(math.radians(140.0), doc="the latest ignition angle the loop sets")
    first_ignition_rad: float = param(math.radians(-25.0), doc="the ignition angle of the first cycle")


class CA50Controller(Component):
    """Closed-loop ignition control as an ECU with a cylinder-pressure sensor does it: the pressure
    and volume sampled at each of the cycle's ``steps_per_cycle`` steps (discrete states, one
    entry per point of the cycle from -360°), CA50 found from them at the cycle's end by the
    heat-release analysis (:func:`ca50_rad`), and the ignition angle of the next cycle
    α_ign[k+1] = α_ign[k] - K (CA50[k] - CA50_target), clipped to the closed part. Its update runs
    after every step of a run in crank angle that starts at -360°."""

    Params = CA50ControllerParams
    discrete_states = ("ignition_rad", "ca50_rad", "sample_count", "pressure_trace_pa", "volume_trace_m3")
    inputs = ("pressure_pa", "volume_m3")
    outputs = ("ignition_rad",)
    feedthrough = False

    def __init__(self, name: str, steps_per_cycle: int = 720):
        super().__init__(name)
        self.steps_per_cycle = steps_per_cycle
        self.shapes = {"pressure_trace_pa": (steps_per_cycle + 1,), "volume_trace_m3": (steps_per_cycle + 1,)}

    def initial_discrete_state(self, p: CA50ControllerParams):
        empty = jnp.zeros(self.steps_per_cycle + 1)
        return {"ignition_rad": p.first_ignition_rad, "ca50_rad": jnp.nan, "sample_count": 0.0,
                "pressure_trace_pa": empty, "volume_trace_m3": empty}

    def output(self, time_s, x, u, p):
        return {"ignition_rad": x["ignition_rad"]}

    def update(self, time_s, x, d, u, p):
        steps = self.steps_per_cycle
        count = jnp.asarray(d["sample_count"]) + 1.0
        slot = jnp.arange(steps + 1).reshape(-1, *(1,) * count.ndim)  # a batch's members on the last axis
        # the run's first point (-360°), which no update sees, takes the second's values: it lies outside the
        # windows the analysis reads
        unseen = (count == 1.0) & (d["pressure_trace_pa"][0] == 0.0)
        pressure, volume = (jnp.where((slot == count) | unseen, u[name], d[trace])
                            for name, trace in (("pressure_pa", "pressure_trace_pa"), ("volume_m3", "volume_trace_m3")))
        angles = cc.CYCLE_START_RAD + CYCLE_ANGLE_RAD / steps * jnp.arange(steps + 1)

        def cycle_end(_):
            ca50 = (ca50_rad(angles, pressure, volume) if count.ndim == 0 else
                    jax.vmap(ca50_rad, in_axes=(None, -1, -1))(angles, pressure, volume))
            following = jnp.clip(d["ignition_rad"] - p.gain_ratio * (ca50 - p.target_ca50_rad),
                                 p.earliest_ignition_rad, p.latest_ignition_rad)
            return {"ignition_rad": following, "ca50_rad": ca50, "sample_count": jnp.zeros_like(count),
                    "pressure_trace_pa": pressure.at[0].set(pressure[-1]),
                    "volume_trace_m3": volume.at[0].set(volume[-1])}

        def within(_):
            return {"ignition_rad": jnp.broadcast_to(d["ignition_rad"], count.shape),
                    "ca50_rad": jnp.broadcast_to(d["ca50_rad"], count.shape), "sample_count": count,
                    "pressure_trace_pa": pressure, "volume_trace_m3": volume}
        end = count == steps
        if count.ndim == 0:  # one run: CA50 only at a cycle's end
            return x, jax.lax.cond(end, cycle_end, within, None)
        return x, jax.tree.map(functools.partial(jnp.where, end), cycle_end(None), within(None))


def ca50_rad(angles_rad, pressure_pa, volume_m3):
    """CA50 of a cycle from its pressure trace: the apparent heat release with the compression's
    polytropic exponent as κ (:func:`enginelab.analysis.heat_release.analyse` with that κ; CA50
    within about 0.3° of the burn's on the default SI cycle), over the closed cycle."""
    first, last = heat_release.COMPRESSION_WINDOW_RAD
    compression = (angles_rad >= first) & (angles_rad <= last)
    exponent = heat_release.polytropic_exponent(pressure_pa, volume_m3, compression)
    closed = (angles_rad >= heat_release.ANALYSED_WINDOW_RAD[0]) & (angles_rad <= heat_release.ANALYSED_WINDOW_RAD[1])
    rate = jnp.where(closed, heat_release.apparent_heat_release_rate_j_rad(angles_rad, pressure_pa, volume_m3,
                                                                           exponent), 0.0)
    return combustion.burn_angle_rad(angles_rad, heat_release.cumulative_j(angles_rad, rate), 0.5)


@functools.cache
def _simulation(model: cc.CylinderModel, cycles: int, steps_per_cycle: int) -> Simulation:
    """The cylinder on a dynamometer under the controller, ``cycles`` cycles from -360°, recorded at
    each cycle's end; one compiled program for each (model, cycles, steps)."""
    system = System([Dynamometer("shaft", angle=True), cc.Cylinder("cylinder", model),
                     CA50Controller("ca50", steps_per_cycle)],
                    connections={"cylinder.crank_angle_rad": "shaft.crank_angle_rad",
                                 "cylinder.speed_rad_s": "shaft.speed_rad_s",
                                 "cylinder.ignition_rad": "ca50.ignition_rad",
                                 "ca50.pressure_pa": "cylinder.pressure_pa", "ca50.volume_m3": "cylinder.volume_m3"},
                    inputs=["shaft.set_speed_rad_s", *(f"cylinder.{name}" for name in cc.CONDITIONS[1:]
                                                       if name != "ignition_rad")])
    step = CYCLE_ANGLE_RAD / steps_per_cycle
    return Simulation.in_crank_angle(system, step, cycles * CYCLE_ANGLE_RAD, speed="shaft.speed_rad_s",
                                     record=[], prepare=False, output_step_s=CYCLE_ANGLE_RAD)


def run(model: cc.CylinderModel, p: cc.CylinderParams, c: cc.CycleConditions, loop: IgnitionControl,
        steps_per_cycle: int = 720) -> Result:
    """The controlled cycles, the first at the conditions' ignition angle after three cycles there
    from :func:`~enginelab.components.cylinder_cycle.initial_state`, with the seed's variations
    applied: a Result recorded at each cycle's end, its per-cycle table the ignition angle used,
    the CA50 found and the net IMEP of each cycle (numpy arrays)."""
    if problems := loop.problems() + cc.condition_problems(p, c):
        raise ParameterError(problems)
    margin = cc.IGNITION_MARGIN_RAD
    controller = CA50ControllerParams(target_ca50_rad=loop.target_ca50_rad, gain_ratio=loop.gain_ratio,
                                      earliest_ignition_rad=float(cc.in_cycle_rad(p.intake_closes_rad)) + margin,
                                      latest_ignition_rad=float(cc.in_cycle_rad(p.exhaust_opens_rad)) - margin,
                                      first_ignition_rad=c.ignition_rad)
    key = jax.random.PRNGKey(loop.seed)
    delays = loop.start_sigma_rad * jax.random.normal(key, (loop.cycles,))
    stretches = jnp.exp(loop.duration_sigma_ratio * jax.random.normal(jax.random.fold_in(key, 1), (loop.cycles,)))
    _, history, latches, _ = cc.run_cycles(model, p, c, 3, steps_per_cycle)
    inputs, start = cc.inputs_and_start(c, history[-1], latches[-1], cc.CYCLE_START_RAD)
    simulation = _simulation(model, loop.cycles, steps_per_cycle)
    cycle = np.minimum(np.arange(simulation.time_s.size) // steps_per_cycle, loop.cycles - 1)
    inputs = {k: v for k, v in inputs.items() if k != "cylinder.ignition_rad"}
    inputs |= {"cylinder.burn_delay_rad": np.asarray(delays)[cycle],
               "cylinder.burn_duration_ratio": np.asarray(stretches)[cycle]}
    result = simulation.run({"shaft": DynamometerParams(), "cylinder": p, "ca50": controller}, inputs, start)
    work = np.asarray(result["cylinder.work_j"])
    return result.replace(cycles={"ignition_rad": np.asarray(result["ca50.ignition_rad"])[:-1],
                                  "ca50_rad": np.asarray(result["ca50.ca50_rad"])[1:],
                                  "net_imep_pa": np.diff(work) / float(cc.displaced_volume_m3(p))})
