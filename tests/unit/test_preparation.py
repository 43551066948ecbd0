"""The preparation stage: what depends on the parameters alone leaves the loop, and the results do not change."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from enginelab import presets
from enginelab.core.preparation import prepared
from enginelab.core.simulation import Simulation

PARAMS = {"time_constant_s": 0.25, "limit": 1.5, "table": (0.5, 2.0)}


def step(p, x, index):
    """Divisions by parameters, nested jitted calls (clip, where), an integer division, a table."""
    decay = -x / p["time_constant_s"]
    bounded = jnp.clip(x, 0.0, p["limit"]) / (2.0 * p["limit"])
    weight = jnp.where(x > p["limit"], x, p["table"][0]) / (p["table"][1] - p["table"][0])
    return x + 1e-2 * (decay + bounded + weight) + (index // 3).astype(float)


def _divisions(jaxpr) -> int:
    """Division equations in a jaxpr and every jaxpr nested in it."""
    count = 0
    for eqn in jaxpr.eqns:
        count += eqn.primitive.name == "div"
        for sub in jax.extend.core.jaxprs_in_params(eqn.params):
            count += _divisions(sub)
    return count


def _loop(prepare: bool):
    def run(p, x):
        function = prepared(step, p, x, jnp.int64(0)) if prepare else (lambda x, i: step(p, x, i))
        return jax.lax.scan(lambda x, i: (function(x, i), None), x, jnp.arange(10))[0]
    return run


def _loop_body(run, *args):
    (loop,) = [eqn for eqn in jax.make_jaxpr(run)(*args).jaxpr.eqns if eqn.primitive.name == "scan"]
    return loop.params["jaxpr"].jaxpr


def test_divisions_by_parameters_leave_the_loop():
    x = jnp.array([0.3, 2.0])
    assert _divisions(_loop_body(_loop(False), PARAMS, x)) == 4
    assert _divisions(_loop_body(_loop(True), PARAMS, x)) == 1  # the integer division stays one


def test_prepared_step_gives_the_same_values_and_derivatives():
    x = jnp.array([0.3, 2.0])
    for transform in (lambda f: f, jax.jit):
        np.testing.assert_allclose(transform(_loop(True))(PARAMS, x), _loop(False)(PARAMS, x), rtol=1e-14)

    def total(run):
        return lambda p, x: run(p, x).sum()
    for argnums in (0, 1):
        for derivative in (jax.grad, jax.jacfwd):
            np.testing.assert_allclose(jax.tree.leaves(derivative(total(_loop(True)), argnums)(PARAMS, x)),
                                       jax.tree.leaves(derivative(total(_loop(False)), argnums)(PARAMS, x)),
                                       rtol=1e-13)
    batch = {**PARAMS, "time_constant_s": jnp.array([0.1, 0.25, 1.0])}
    axes = ({"time_constant_s": 0, "limit": None, "table": None}, None)
    np.testing.assert_allclose(jax.vmap(_loop(True), in_axes=axes)(batch, x),
                               jax.vmap(_loop(False), in_axes=axes)(batch, x), rtol=1e-14)


@pytest.mark.parametrize("name", ["si-2l", "crossley-cook"])
def test_parameters_as_arguments_run_as_compiled_in(name):
    """The preset's run with its parameters as arguments (prepared) and compiled in (folded by XLA)
    agree to rounding: with events (crossley-cook) too."""
    engine = presets.load(name)
    runs = [Simulation(engine.system, 1e-3, 1.0, fixed_params=fixed, record=()).run(engine.params,
                                                                                   engine.operating_point)
            for fixed in (None, engine.params)]
    for state in engine.system.states:
        np.testing.assert_allclose(runs[0][state], runs[1][state], rtol=1e-9, err_msg=state)
