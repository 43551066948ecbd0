"""The simulation core: batches, gradients, diffrax's constant-step loop, latency and memory.

- Batch: 1000 idle-4 parameter sets (crankshaft inertia) in one ``run_batch`` against a loop of
  single runs with parameters as arguments (100 runs timed, scaled to 1000), both recording states.
- Gradients: d(final speed)/d(three parameters) of idle-4 over 10 000 steps, forward mode (one
  jvp, jacfwd) and reverse mode (grad), against one forward run of the same compiled ``solve``; with
  XLA's figure of each compiled function's working memory.
- diffrax: the same Heun run of idle-4 as ``diffrax.diffeqsolve`` with a constant step against
  enginelab's scan (which the fixed-step path keeps).
- Latency: ``enginelab --help`` against ``python -c "import jax"``; a repeated engine run with the
  compilation cache warm against the same run with the cache off.
- Memory: peak resident memory of 1000 s of si-2l at 1 ms with every output, against the size of
  the result table.
"""

from __future__ import annotations

import os
import subprocess
import sys

import jax
import jax.numpy as jnp
import numpy as np

from enginelab import presets
from enginelab.core.simulation import Simulation

from harness import Measurement, best_seconds

DURATION_S, STEP_S, MEMBERS, LOOPED = 10.0, 1e-3, 1000, 100


def _inertias(engine, values):
    return {**engine.params, "crankshaft": engine.params["crankshaft"].replace(inertia_kg_m2=values)}


def _batch(method: str) -> Measurement:
    engine = presets.load("idle-4")
    simulation = Simulation(engine.system, STEP_S, DURATION_S, method=method, record=[])
    inertias = np.linspace(0.15, 0.25, MEMBERS)
    batch = _inertias(engine, inertias)
    singles = [_inertias(engine, float(i)) for i in inertias[:LOOPED]]
    batched = simulation.run_batch(batch, engine.operating_point)
    looped = simulation.run(singles[-1], engine.operating_point)
    assert np.allclose(batched["crankshaft.speed_rad_s"][LOOPED - 1], looped["crankshaft.speed_rad_s"], rtol=1e-10)
    batch_s = best_seconds(lambda: simulation.run_batch(batch, engine.operating_point), repeats=3)
    loop_s = best_seconds(lambda: [simulation.run(p, engine.operating_point) for p in singles], repeats=3)
    loop_s *= MEMBERS / LOOPED
    return Measurement(f"idle-4, {MEMBERS} parameter sets, 10 s at 1 ms, {method.upper()}, states recorded: "
                       "run_batch", f"{batch_s:.2f} s ({batch_s / MEMBERS * 1e3:.2f} ms a set)",
                       f"a loop of single runs with parameters as arguments, {loop_s:.1f} s", loop_s / batch_s)


def _gradients() -> list[Measurement]:
    engine = presets.load("idle-4")
    simulation = Simulation(engine.system, STEP_S, DURATION_S, record=[])

    def final_speed(x):
        params = {**_inertias(engine, x[0]),
                  "throttle": engine.params["throttle"].replace(discharge_coefficient_ratio=x[1]),
                  "manifold": engine.params["manifold"].replace(volume_m3=x[2])}
        return simulation.solve(params, engine.operating_point)["crankshaft.speed_rad_s"][-1]
    x = jnp.array([engine.params["crankshaft"].inertia_kg_m2, engine.params["throttle"].discharge_coefficient_ratio,
                   engine.params["manifold"].volume_m3])
    runs = {"forward run": final_speed, "jvp (one direction)": lambda x: jax.jvp(final_speed, (x,), (x,)),
            "jacfwd": jax.jacfwd(final_speed), "grad": jax.grad(final_speed)}
    compiled = {name: jax.jit(run).lower(x).compile() for name, run in runs.items()}
    memory = {name: run.memory_analysis().temp_size_in_bytes for name, run in compiled.items()}
    seconds = dict.fromkeys(runs, np.inf)
    for _ in range(5):  # in turn, the best of five each
        for name, run in compiled.items():
            jax.block_until_ready(run(x))
            seconds[name] = min(seconds[name], best_seconds(lambda run=run: jax.block_until_ready(run(x)), repeats=1))
    forward = seconds["forward run"]
    wrt = ["crankshaft.inertia_kg_m2", "throttle.discharge_coefficient_ratio", "manifold.volume_m3"]
    one_pass = {"run": lambda: simulation.run(engine.params, engine.operating_point),
                "sensitivities": lambda: simulation.sensitivities(engine.params, engine.operating_point, wrt)}
    passes = dict.fromkeys(one_pass, np.inf)
    for _ in range(5):
        for name, action in one_pass.items():
            passes[name] = min(passes[name], best_seconds(action, repeats=1))
    sensitivities = Measurement(
        "idle-4, 10 000 steps RK4, d(every state)/d(3 parameters), Simulation.sensitivities (one pass)",
        f"{passes['sensitivities'] * 1e3:.0f} ms = {passes['sensitivities'] / passes['run']:.1f} runs",
        f"one run with parameters as arguments, {passes['run'] * 1e3:.1f} ms", passes["run"] / passes["sensitivities"])
    return [sensitivities] + [Measurement(f"idle-4, 10 000 steps RK4, d(final speed)/d(3 parameters), {name}",
                        f"{seconds[name] * 1e3:.0f} ms = {seconds[name] / forward:.1f} forward runs, working memory "
                        f"{memory[name] / 1e6:.2f} MB", f"one forward run, {forward * 1e3:.1f} ms, "
                        f"{memory['forward run'] / 1e6:.2f} MB", forward / seconds[name])
            for name in ("jvp (one direction)", "jacfwd", "grad")]


def _diffrax_constant_step() -> Measurement:
    import diffrax

    engine = presets.load("idle-4")
    system, params = engine.system, engine.params
    simulation = Simulation(system, STEP_S, DURATION_S, fixed_params=params, method="heun", record=[])
    names = system.states
    inputs = {k: jnp.asarray(v, float) for k, v in engine.operating_point.items()}
    discrete = {k: jnp.asarray(v, float) for k, v in system.initial_discrete_state(params).items()}
    x0 = jnp.array([float(system.initial_state(params)[n]) for n in names])
    term = diffrax.ODETerm(lambda t, x, _: jnp.stack(
        [system.rhs(t, {**dict(zip(names, x)), **discrete}, inputs, params)[n] for n in names]))
    saveat = diffrax.SaveAt(ts=jnp.asarray(simulation.output_time_s))
    solve = jax.jit(lambda: diffrax.diffeqsolve(term, diffrax.Heun(), 0.0, DURATION_S, STEP_S, x0, saveat=saveat,
                                                max_steps=int(DURATION_S / STEP_S) + 1).ys)
    ours = simulation.run(inputs=engine.operating_point)
    theirs = np.asarray(solve())
    assert np.allclose(theirs[:, names.index("crankshaft.speed_rad_s")], ours["crankshaft.speed_rad_s"], rtol=1e-9)
    ours_s = best_seconds(lambda: simulation.run(inputs=engine.operating_point), repeats=15)
    theirs_s = best_seconds(lambda: jax.block_until_ready(solve()), repeats=15)
    return Measurement("idle-4, 10 s at 1 ms, Heun, states recorded: enginelab's scan", f"{ours_s * 1e3:.1f} ms",
                       f"diffrax.diffeqsolve, constant step, {theirs_s * 1e3:.1f} ms", theirs_s / ours_s)


def _wall_seconds(command: list[str], env: dict | None = None, repeats: int = 3) -> float:
    env = {**os.environ, **(env or {})}
    return best_seconds(lambda: subprocess.run(command, env=env, capture_output=True, check=True), repeats=repeats)


def _latency(out: str) -> list[Measurement]:
    cli = [sys.executable, "-m", "enginelab"]
    help_s = _wall_seconds([*cli, "--help"])
    jax_s = _wall_seconds([sys.executable, "-c", "import jax"])
    # a tip-in: one 6 s run (steady now runs on until it settles, which takes si-2l two runs)
    engine = [*cli, "engine", "--preset", "si-2l", "--scenario", "tip-in", "--out", out, "--overwrite"]
    subprocess.run(engine, capture_output=True, check=True)  # fills the cache
    warm_s = _wall_seconds(engine)
    cold_s = _wall_seconds(engine, {"ENGINELAB_CACHE_DIR": "off"}, repeats=1)
    return [Measurement("`enginelab --help` (no JAX import)", f"{help_s:.2f} s wall",
                        f"python -c 'import jax', {jax_s:.2f} s", jax_s / help_s),
            Measurement("`enginelab engine --preset si-2l --scenario tip-in`, compilation cache warm",
                        f"{warm_s:.2f} s wall", f"the same with the cache off, {cold_s:.2f} s", cold_s / warm_s)]


_MEMORY_SCRIPT = """
import gc
from pathlib import Path
from enginelab import presets
from enginelab.core.simulation import Simulation

def status(field):
    line = next(l for l in Path("/proc/self/status").read_text().splitlines() if l.startswith(field))
    return int(line.split()[1]) * 1024

engine = presets.load("si-2l")
simulation = Simulation(engine.system, 1e-3, 1000.0, fixed_params=engine.params)
result = simulation.run(inputs=engine.operating_point)  # compiles
table = sum(v.nbytes for v in result.signals.values())
del result
gc.collect()
Path("/proc/self/clear_refs").write_text("5")  # resets the peak (VmHWM) to the current size
before = status("VmRSS")
result = simulation.run(inputs=engine.operating_point)
print(table, status("VmHWM") - before)
"""


def _memory() -> Measurement:
    done = subprocess.run([sys.executable, "-c", _MEMORY_SCRIPT], capture_output=True, text=True, check=True)
    table, growth = (int(v) for v in done.stdout.split())
    return Measurement("si-2l, 1000 s at 1 ms (10⁶ steps), every output: peak memory of a run",
                       f"{growth / 2**20:.0f} MB", f"its result table, {table / 2**20:.0f} MB", table / growth)


def run() -> list[Measurement]:
    import tempfile

    with tempfile.TemporaryDirectory() as out:
        latency = _latency(out)
    return [_batch("rk4"), _batch("euler"), *_gradients(), _diffrax_constant_step(), *latency, _memory()]
