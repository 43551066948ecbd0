"""Vectorised ideal-cycle evaluation: the Seiliger process chain (jit + vmap) over 10⁶ parameter
sets, against a plain numpy/Python loop over the same closed-system processes."""

from __future__ import annotations

import math

import jax
import numpy as np

from enginelab.analysis import cycles as C

from harness import Measurement, best_seconds

N_VECTOR = 1_000_000
N_LOOP = 20_000


def _seiliger_loop(eps, chi, rho, kappa=1.4, r=287.05, p1=1e5, t1=300.0, v1=5e-4):
    """Baseline: the same five processes, one parameter set at a time, in plain Python floats."""
    out = np.empty(len(eps))
    cv = r / (kappa - 1.0)
    for i in range(len(eps)):
        m = p1 * v1 / (r * t1)
        t2 = t1 * eps[i] ** (kappa - 1.0)
        t3 = t2 * chi[i]
        t3b = t3 * rho[i]
        v3b = v1 / eps[i] * rho[i]
        t4 = t3b * (v3b / v1) ** (kappa - 1.0)
        works = [-m * cv * (t2 - t1), 0.0, m * r * (t3b - t3), m * cv * (t3b - t4), 0.0]
        heats = [0.0, m * cv * (t3 - t2), m * cv * kappa * (t3b - t3), 0.0, m * cv * (t1 - t4)]
        out[i] = math.fsum(works) / (heats[1] + heats[2])
    return out


def run() -> list[Measurement]:
    rng = np.random.default_rng(0)
    eps, chi, rho = rng.uniform(8, 22, N_VECTOR), rng.uniform(1.0, 2.5, N_VECTOR), rng.uniform(1.0, 2.5, N_VECTOR)
    batch = C.SeiligerParams(*(np.full(N_VECTOR, v) for v in (1e5, 300.0, 5e-4, 1.4, 287.05)), eps, chi, rho)
    chain = C.cycle_function("seiliger")
    evaluate = jax.jit(jax.vmap(lambda p: chain(p)[0].thermal_eff))
    eta = evaluate(batch).block_until_ready()
    vector_s = best_seconds(lambda: evaluate(batch).block_until_ready(), repeats=3)
    reference = _seiliger_loop(eps[:N_LOOP], chi[:N_LOOP], rho[:N_LOOP])
    assert np.allclose(reference, np.asarray(eta[:N_LOOP]), atol=1e-12), "baseline and candidate disagree"
    loop_s = best_seconds(lambda: _seiliger_loop(eps[:N_LOOP], chi[:N_LOOP], rho[:N_LOOP]), repeats=2)
    vector_rate, loop_rate = N_VECTOR / vector_s, N_LOOP / loop_s
    return [Measurement("Seiliger process chain, 10⁶ parameter sets (jit + vmap)",
                        f"{vector_rate:.3g} cycles/s ({vector_s:.2f} s for 10⁶)",
                        f"plain Python/numpy loop, {loop_rate:.3g} cycles/s", vector_rate / loop_rate)]
