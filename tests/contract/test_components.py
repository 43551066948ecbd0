"""One contract for every component: names, shapes, finiteness at defaults, pickling, file
round-trip of the parameters, and the autodiff Jacobian of rhs against finite differences."""

import dataclasses
import importlib
import pickle
import pkgutil

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import enginelab.components
import enginelab.control
from enginelab.core.component import Component
from enginelab.core.system import System
from enginelab.params import Params
from enginelab.units import unit_of


def _all_components():
    """Every component class of the package: the components' layer and the controllers of the
    control layer (which read an analysis, as the CA50 controller its heat release)."""
    for package in (enginelab.components, enginelab.control):
        for module in pkgutil.iter_modules(package.__path__):
            importlib.import_module(f"{package.__name__}.{module.name}")
    found, stack = [], list(Component.__subclasses__())
    while stack:
        cls = stack.pop()
        stack.extend(cls.__subclasses__())
        if cls is not System and hasattr(cls, "Params") and cls.__module__.startswith("enginelab."):
            found.append(cls)
    return sorted(found, key=lambda c: f"{c.__module__}.{c.__name__}")


COMPONENTS = _all_components()

# a plausible value for a signal, by its unit (pressures, temperatures, speeds, flows ...)
TYPICAL = {"Pa": 0.8e5, "K": 320.0, "rad/s": 200.0, "kg/s": 0.02, "rad": 0.3, "N·m": 50.0, "1": 0.9, "V": 14.0,
           "s": 2e-3, "kg": 1e-4, "W": 1e4, "m/s": 12.0, "m/s²": 0.5, "rad/s²": 2.0, "N": 600.0, "kg·m²": 0.2, "m": 0.3,
           "m³": 5e-4}


def _typical(names):
    return {n: jnp.asarray(TYPICAL[unit_of(n)]) for n in names}


def _states(component, params):
    return {**component.initial_state(params), **component.initial_discrete_state(params)}


@pytest.mark.parametrize("cls", COMPONENTS, ids=lambda c: c.__name__)
def test_declared_names_match_what_the_methods_return(cls):
    component, params = cls("part"), cls.Params()
    states = _states(component, params)
    assert set(component.initial_state(params)) == set(cls.states)
    assert set(component.initial_discrete_state(params)) == set(cls.discrete_states)
    inputs = _typical(cls.inputs)
    outputs = component.output(0.0, states, inputs, params)
    assert set(outputs) == set(cls.outputs)
    assert all(np.all(np.isfinite(np.asarray(v))) and np.shape(v) == tuple(component.shapes.get(k, ()))
               for k, v in outputs.items())
    derivatives = component.rhs(0.0, states, inputs, params)
    assert set(derivatives) == set(cls.states)
    assert all(np.all(np.isfinite(np.asarray(v))) and np.shape(v) == tuple(component.shapes.get(k, ()))
               for k, v in derivatives.items())
    x, d = component.update(0.0, component.initial_state(params), component.initial_discrete_state(params),
                            inputs, params)
    assert set(x) == set(cls.states) and set(d) == set(cls.discrete_states)


@pytest.mark.parametrize("cls", [c for c in COMPONENTS if c.inputs and c.outputs], ids=lambda c: c.__name__)
def test_outputs_read_only_the_inputs_their_feedthrough_declares(cls):
    """A System evaluates an output before the inputs it does not declare are known (they are NaN then)."""
    component, params = cls("part"), cls.Params()
    states, inputs = _states(component, params), _typical(cls.inputs)
    for output, reads in component.direct_inputs().items():
        unknown = {k: (v if k in reads else jnp.nan) for k, v in inputs.items()}
        assert np.all(np.isfinite(component.output(0.0, states, unknown, params)[output])), (output, reads)


@pytest.mark.parametrize("cls", COMPONENTS, ids=lambda c: c.__name__)
def test_components_and_parameters_pickle_and_round_trip_through_a_mapping(cls):
    component, params = cls("part"), cls.Params()
    assert type(pickle.loads(pickle.dumps(component))) is cls
    assert pickle.loads(pickle.dumps(params)) == params
    assert cls.Params.from_dict(params.to_dict()) == params
    for field in dataclasses.fields(cls.Params):
        assert field.metadata.get("doc") or isinstance(field.default, Params), field.name


@pytest.mark.parametrize("cls", [c for c in COMPONENTS if c.states], ids=lambda c: c.__name__)
def test_autodiff_jacobian_of_rhs_matches_finite_differences(cls):
    component, params = cls("part"), cls.Params()
    inputs = _typical(cls.inputs)
    discrete = component.initial_discrete_state(params)
    names = list(cls.states)
    shapes = [tuple(component.shapes.get(n, ())) for n in names]
    sizes = [int(np.prod(shape)) for shape in shapes]
    initial = component.initial_state(params)
    start = np.concatenate([np.ravel(initial[n]) for n in names] or [np.zeros(0)]) + 0.01  # off any kink at 0

    def f(x):
        parts = jnp.split(x, np.cumsum(sizes)[:-1])
        d = component.rhs(0.0, {**{n: v.reshape(shape) for n, v, shape in zip(names, parts, shapes)}, **discrete},
                          inputs, params)
        return jnp.concatenate([jnp.ravel(jnp.asarray(d[n], dtype=float)) for n in names])
    jac = np.asarray(jax.jacfwd(f)(jnp.asarray(start)))
    assert np.all(np.isfinite(jac))
    for j in range(start.size):
        h = 1e-6 * max(abs(start[j]), 1.0)
        up, down = start.copy(), start.copy()
        up[j] += h
        down[j] -= h
        fd = (np.asarray(f(jnp.asarray(up))) - np.asarray(f(jnp.asarray(down)))) / (2 * h)
        np.testing.assert_allclose(jac[:, j], fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)) + 1e-12)


FACTORS = np.array([0.98, 1.0, 1.03])  # three batch members around the defaults


def _member(tree, i):
    return jax.tree.map(lambda v: v * FACTORS[i], tree)


@pytest.mark.parametrize("cls", COMPONENTS, ids=lambda c: c.__name__)
def test_a_batch_along_the_last_axis_gives_each_member_its_single_result(cls):
    """Simulation.run_batch carries a batch as the last axis of every value: a component must work
    element-wise (nothing summed or stacked over an axis a batch may occupy)."""
    component, params = cls("part"), cls.Params()
    states, inputs = _states(component, params), _typical(cls.inputs)
    batch = [jax.tree.map(lambda v: jnp.asarray(v, dtype=float)[..., None] * FACTORS, tree)
             for tree in (params, states, inputs)]
    members = [[_member(tree, i) for tree in (params, states, inputs)] for i in range(len(FACTORS))]

    def evaluate(p, x, u):
        continuous = {k: x[k] for k in cls.states}
        discrete = {k: x[k] for k in cls.discrete_states}
        return {"output": component.output(0.0, x, u, p),
                "rhs": component.rhs(0.0, x, u, p), "update": component.update(0.0, continuous, discrete, u, p)}
    batched = evaluate(*batch)
    for i, member in enumerate(members):
        single = evaluate(*member)
        jax.tree.map(lambda b, s, i=i: np.testing.assert_allclose(np.asarray(b)[..., i], s, rtol=1e-12, atol=1e-300),
                     batched, single)


@pytest.mark.parametrize("cls", [c for c in COMPONENTS if c.events], ids=lambda c: c.__name__)
def test_events_have_finite_conditions_and_effects_on_the_declared_states(cls):
    """Each event's condition is a finite number, and its effect returns every declared state (no
    other), finite and of its declared shape. The effect is applied at a generic state (the
    defaults moved off their round values, as a run meets them), not at the initial state, where a
    reset to zero would already hold: an event that is not a failure must change some state there
    (an effect that does nothing, or that a typo in its name sends to the default, is caught)."""
    component, params = cls("part"), cls.Params()
    states, inputs = _states(component, params), _typical(cls.inputs)
    conditions = component.event_conditions(0.0, states, inputs, params)
    assert set(conditions) == set(cls.events) and all(np.isfinite(float(v)) for v in conditions.values())

    def generic(values):
        return {k: jnp.asarray(v, dtype=float) * 1.02 + 0.01 for k, v in values.items()}
    x0, d0 = generic(component.initial_state(params)), generic(component.initial_discrete_state(params))
    for name in cls.events:
        x, d = component.on_event(name, 0.0, x0, d0, inputs, params)
        assert set(x) == set(cls.states) and set(d) == set(cls.discrete_states), name
        for key, value in (*x.items(), *d.items()):
            assert np.shape(value) == tuple(component.shapes.get(key, ())), (name, key)
            assert np.all(np.isfinite(np.asarray(value))), (name, key)
        changed = [k for old, new in ((x0, x), (d0, d)) for k in old if not np.array_equal(new[k], old[k])]
        assert changed or name in cls.failures, f"{cls.__name__}: event {name!r} changes no state"
