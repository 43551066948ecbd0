"""The preparation stage of a run: what depends on the parameters alone is computed once, before the time loop.

:func:`prepared` traces a step function ``step(params, *args)`` to a jaxpr and splits it. Every
equation whose inputs do not depend on ``args`` (the states and the step index) — reciprocals,
areas, map coefficients, the interpolation weights of a parameter table — is evaluated once, where
:func:`prepared` is called, outside the loop; the loop runs only the rest, reading those values
from one array per shape and type. A division by a prepared value becomes a multiplication by its
reciprocal, prepared too.

Without this, a run with parameters as arguments (the path of sweeps, gradients and calibration)
pays inside every step for what a run with parameters compiled in gets folded away: XLA keeps a
division by a parameter a division and does not fuse it into more than one consumer, so a step
splits into more kernels, and on a CPU each kernel launch also costs per argument (one per
parameter). Components stay written as the equations read; nothing in them has to change.

The step is interpreted equation by equation, as :func:`jax.core.eval_jaxpr` does, so the result
works under ``jit``, ``grad``, ``jvp`` and ``vmap``. Calls of nested jitted functions (``jnp.clip``,
``jnp.where``) are split the same way; other higher-order equations (``cond``, ``while``,
custom derivatives) stay whole, in the loop unless all their inputs are prepared. Equations with
effects, and those whose output is larger than their inputs (a parameter broadcast to a batch,
cheaper in registers than read from memory), always stay in the loop.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from jax.extend.core import Literal, primitives

_INLINED = {primitives.jit_p}  # calls of jitted functions, whose bodies are split like the step itself


class _Plan:
    """The equations of a jaxpr split into those evaluated now and the steps left for the loop.
    ``needed`` maps each prepared value this jaxpr's loop steps read (a variable, or a division's
    reciprocal) to its value; a nested call has a plan of its own (one per call site: calls of one
    jitted function share their jaxpr, not their prepared values)."""

    def __init__(self, jaxpr, values: dict, memo: dict):
        self.jaxpr, self.steps, self.needed = jaxpr, [], {}
        for eqn in jaxpr.eqns:
            ready = [isinstance(v, Literal) or v in values for v in eqn.invars]
            if all(ready) and not eqn.effects and not _inflates(eqn):
                values.update(zip(eqn.outvars, _evaluated(eqn, [_read(values, v) for v in eqn.invars], memo)))
                continue
            if eqn.primitive in _INLINED:
                inner = eqn.params["jaxpr"]
                inner_values = dict(zip(inner.jaxpr.constvars, inner.consts))
                inner_values.update({var: _read(values, outer) for outer, var, known
                                     in zip(eqn.invars, inner.jaxpr.invars, ready) if known})
                plan = _Plan(inner.jaxpr, inner_values, memo)
                self.steps.append(("call", eqn, plan))
                values.update({var: inner_values[out] for var, out in zip(eqn.outvars, inner.jaxpr.outvars)
                               if not isinstance(out, Literal) and out in inner_values})
                continue
            if (eqn.primitive is primitives.div_p and ready[1] and not ready[0]
                    and jnp.issubdtype(eqn.outvars[0].aval.dtype, jnp.inexact)):  # not an integer division
                key = ("reciprocal", eqn)
                self.needed[key] = jnp.asarray(1.0 / _read(values, eqn.invars[1]), dtype=eqn.outvars[0].aval.dtype)
                self.steps.append(("reciprocal", eqn, key))
            else:
                self.steps.append(("bind", eqn, None))
                self.needed.update({v: values[v] for v in eqn.invars if not isinstance(v, Literal) and v in values})
        self.needed.update({v: values[v] for v in jaxpr.outvars if not isinstance(v, Literal) and v in values})
        self.known = set(values)

    def plans(self):
        """This plan and those of its nested calls."""
        yield self
        for kind, _, extra in self.steps:
            if kind == "call":
                yield from extra.plans()

    def run(self, env: dict, prepared: dict) -> list:
        """The jaxpr's outputs; ``env`` holds its unprepared inputs, ``prepared`` each plan's needed
        values (plan -> key -> value)."""
        env = {**prepared[self], **env}
        for kind, eqn, extra in self.steps:
            if kind == "call":
                outs = extra.run({var: _read(env, outer) for outer, var in zip(eqn.invars, extra.jaxpr.invars)
                                  if var not in extra.known}, prepared)
            elif kind == "reciprocal":
                outs = [jax.lax.mul(_read(env, eqn.invars[0]), env[extra])]
            else:
                outs = _bind(eqn, [_read(env, v) for v in eqn.invars])
            env.update(zip(eqn.outvars, outs))
        return [_read(env, v) for v in self.jaxpr.outvars]


def _inflates(eqn) -> bool:
    """Whether an equation's output is larger than its inputs (a broadcast of a parameter to a
    batch): such a value is cheaper computed in the loop, in registers, than read from memory
    (XLA's loop-invariant code motion leaves them in the loop for the same reason)."""
    largest = max((v.aval.size for v in eqn.invars), default=1)
    return any(v.aval.size > largest for v in eqn.outvars)


def _read(values: dict, var):
    return var.val if isinstance(var, Literal) else values[var]


def _evaluated(eqn, inputs: list, memo: dict) -> list:
    """The equation applied to ``inputs``, or its outputs where the same equation was applied to the
    same values before (``memo``): a step evaluates its right-hand side at each of its stages, whose
    prepared parts are one computation. (Each reader in the loop still has its own copy of a value
    in the bundle: with one slice read by several of the loop's kernels, midsize-6at's drive
    through WLTC 3b ran in 2.7-3.0 s instead of 2.0-2.3 s.)"""
    try:
        key = (eqn.primitive, tuple(sorted(eqn.params.items())),
               tuple(("literal", v, jnp.result_type(v)) if jnp.ndim(v) == 0 and not isinstance(v, jax.core.Tracer)
                     else id(v) for v in inputs))
        hash(key)
    except TypeError:  # parameters that cannot be compared (arrays): evaluated each time
        return _bind(eqn, inputs)
    if key not in memo:  # the memo keeps the inputs alive, so that the ids in the key stay theirs
        memo[key] = (inputs, _bind(eqn, inputs))
    return memo[key][1]


def _bind(eqn, inputs: list) -> list:
    """The equation applied to ``inputs`` (as :func:`jax.core.eval_jaxpr` does)."""
    with eqn.ctx.manager:
        outs = eqn.primitive.bind(*inputs, **eqn.primitive.get_bind_params(eqn.params))
    return list(outs) if eqn.primitive.multiple_results else [outs]


def prepared(step, params, *examples, bundle: bool = True):
    """``step(params, *args)`` as a function of ``args`` alone, with what depends on ``params``
    (and on values ``step`` closes over) computed now; ``examples`` give the shapes and types of
    ``args`` (arrays or :class:`jax.ShapeDtypeStruct`). Call it outside the loop whose body calls
    the function it returns. ``bundle``: the prepared values enter the loop as one array per shape
    and type (fewer kernel arguments). Leave it off where the traced function is differentiated
    afterwards (an outer ``grad`` of a jitted run): one value's tangent would make its whole bundle's
    nonzero. Values differentiated within the trace are bundled apart, by their kind of tracer."""
    leaves, structure = jax.tree.flatten(params)
    closed, out_shape = jax.make_jaxpr(lambda leaves, *args: step(jax.tree.unflatten(structure, leaves), *args),
                                       return_shape=True)(leaves, *examples)
    jaxpr = closed.jaxpr
    plan = _Plan(jaxpr, {**dict(zip(jaxpr.constvars, closed.consts)), **dict(zip(jaxpr.invars, leaves))}, {})
    # the prepared values that are traced (not constants) go into the loop in one array per shape,
    # type and kind of tracer, read back by slicing: one kernel argument instead of one per value.
    # (Values being differentiated here, whose tracers are of another kind, are bundled apart from
    # the others, whose tangents stay zero.)
    plans = list(plan.plans())
    traced = [(p, key, value) for p in plans for key, value in p.needed.items()
              if bundle and isinstance(value, jax.core.Tracer)]
    groups: dict = {}
    for entry in traced:
        value = entry[2]
        groups.setdefault((jnp.shape(value), jnp.result_type(value), type(value)), []).append(entry)
    bundles = {group: jnp.stack([value for _, _, value in entries]) for group, entries in groups.items()}
    out_structure = jax.tree.structure(out_shape)

    def function(*args):
        values = {p: dict(p.needed) for p in plans}
        for group, entries in groups.items():  # one split, whose transpose is one concatenation
            parts = jax.lax.split(bundles[group], (1,) * len(entries))
            for part, (p, key, _) in zip(parts, entries):
                values[p][key] = part.reshape(group[0])
        outs = plan.run(dict(zip(jaxpr.invars[len(leaves):], jax.tree.leaves(args))), values)
        return jax.tree.unflatten(out_structure, outs)
    return function
