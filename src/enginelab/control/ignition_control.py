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

All cycles run in one compiled ``lax.scan``, each from the state the one before left (its
residual gas).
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
from ..errors import ParameterError, Problem
from ..physics import combustion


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
        if not 0.0 < self.gain_ratio < 2.0:
            problems.append(Problem("gain_ratio", self.gain_ratio, "must lie in (0, 2): beyond 2 the loop of a "
                                    "cycle's delay oscillates and grows"))
        if self.cycles < 2:
            problems.append(Problem("cycles", self.cycles, "must be at least 2"))
        for name in ("start_sigma_rad", "duration_sigma_ratio"):
            if not getattr(self, name) >= 0.0:
                problems.append(Problem(name, getattr(self, name), "must be ≥ 0"))
        return problems


def _ca50(model, p, angles, history):
    """CA50 of a cycle from its pressure trace: the apparent heat release with the compression's
    polytropic exponent as κ (:func:`enginelab.analysis.heat_release.analyse` with that κ; CA50
    within about 0.3° of the burn's on the default SI cycle), over the closed cycle."""
    traces = jax.vmap(lambda a, x: cc.pressure_pa(model, p, a, x))(angles, history)
    volume = jax.vmap(lambda a: cc.volume_m3(a, p))(angles)
    first, last = heat_release.COMPRESSION_WINDOW_RAD
    compression = (angles >= first) & (angles <= last)
    exponent = heat_release.polytropic_exponent(traces, volume, compression)
    closed = (angles >= heat_release.ANALYSED_WINDOW_RAD[0]) & (angles <= heat_release.ANALYSED_WINDOW_RAD[1])
    rate = jnp.where(closed, heat_release.apparent_heat_release_rate_j_rad(angles, traces, volume, exponent), 0.0)
    heat = heat_release.cumulative_j(angles, rate)
    return combustion.burn_angle_rad(angles, heat, 0.5)


def run(model: cc.CylinderModel, p: cc.CylinderParams, c: cc.CycleConditions, loop: IgnitionControl,
        steps_per_cycle: int = 720) -> dict:
    """The controlled cycles, the first at the conditions' ignition angle after three cycles there
    from :func:`~enginelab.components.cylinder_cycle.initial_state`: per cycle the ignition angle used, the
    CA50 found and the net IMEP (numpy arrays), with the seed's variations applied."""
    if problems := loop.problems() + cc.condition_problems(p, c):
        raise ParameterError(problems)
    ivc, evo = float(cc.in_cycle_rad(p.intake_closes_rad)), float(cc.in_cycle_rad(p.exhaust_opens_rad))
    key = jax.random.PRNGKey(loop.seed)
    shifts = loop.start_sigma_rad * jax.random.normal(key, (loop.cycles,))
    stretches = jnp.exp(loop.duration_sigma_ratio * jax.random.normal(jax.random.fold_in(key, 1), (loop.cycles,)))
    return {k: np.asarray(v) for k, v in _run(model, p, c, loop.target_ca50_rad, loop.gain_ratio, shifts, stretches,
                                             ivc, evo, steps_per_cycle).items()}


@functools.partial(jax.jit, static_argnames=("model", "steps_per_cycle"))
def _run(model, p, c, target, gain, shifts, stretches, ivc, evo, steps_per_cycle):
    _, history, latches, _ = cc.run_cycles(model, p, c, 3, steps_per_cycle)

    def one(carry, variation):
        (x, held), ignition = carry
        shift, stretch = variation
        varied = dataclasses.replace(p, wiebe_start_rad=tuple(s + shift for s in p.wiebe_start_rad),
                                     wiebe_duration_rad=tuple(d * stretch for d in p.wiebe_duration_rad))
        conditions = dataclasses.replace(c, ignition_rad=ignition)
        angles, history, latches = cc.integrate(model, varied, conditions, x, held, cc.CYCLE_START_RAD,
                                                steps_per_cycle, steps_per_cycle)
        ca50 = _ca50(model, varied, angles, history)
        work = history[-1, cc.STATES.index("work_j")] - history[0, cc.STATES.index("work_j")]
        margin = cc.IGNITION_MARGIN_RAD
        following = jnp.clip(ignition - gain * (ca50 - target), ivc + margin, evo - margin)
        return ((history[-1], latches[-1]), following), (ignition, ca50, work / cc.displaced_volume_m3(p))
    _, (ignitions, ca50s, imeps) = jax.lax.scan(one, ((history[-1], latches[-1]), c.ignition_rad), (shifts, stretches))
    return {"ignition_rad": ignitions, "ca50_rad": ca50s, "net_imep_pa": imeps}
