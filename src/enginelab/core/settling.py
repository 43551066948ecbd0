"""When a run has settled: one rule for every model that waits for steady running.

A run is sampled once a cycle (a cylinder's start state, a free piston's dead points and frequency)
or once a window of time (an engine's speed, torque and manifold pressure, each averaged over
consecutive windows, so that a ripple faster than the window does not count). A signal has settled
over ``window`` consecutive samples when their spread (largest less smallest) is less than
``tolerance`` of its scale (by default the size of its last sample there); a run has settled from
the first sample after which every such window, to the end, has settled in every signal.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import jax.numpy as jnp


def change_ratio(samples: Mapping[str, object], scale: Mapping[str, object] | None = None) -> dict:
    """Each signal's spread over its ``samples`` (along the last axis) relative to its ``scale``
    (default: the size of its last sample). Traceable."""
    scale = scale or {}
    return {name: (jnp.max(jnp.asarray(values), axis=-1) - jnp.min(jnp.asarray(values), axis=-1))
            / scale.get(name, jnp.abs(jnp.asarray(values)[..., -1])) for name, values in samples.items()}


def settled(samples: Mapping[str, object], tolerance: float, scale: Mapping[str, object] | None = None):
    """Whether every signal's :func:`change_ratio` over ``samples`` is below ``tolerance`` (False
    for one that is not finite). Traceable."""
    ratios = jnp.stack([jnp.asarray(r) for r in change_ratio(samples, scale).values()])
    return jnp.all(ratios < tolerance)


def settled_from(samples: Mapping[str, object], tolerance: float, window: int,
                 scale: Mapping[str, object] | None = None) -> int | None:
    """The first sample (0-based) from which every ``window`` consecutive ``samples`` (one value
    a cycle or a time window in each signal) have :func:`settled`, to the end; None if the last
    window has not."""
    count = min(len(values) for values in samples.values())
    first = None
    for start in range(count - window, -1, -1):
        if not bool(settled({name: values[start:start + window] for name, values in samples.items()}, tolerance,
                            scale)):
            break
        first = start
    return first


@dataclasses.dataclass(frozen=True)
class Settling:
    """How a run settled before its figures were taken: whether it did, after how long (simulated
    time, ``after_s``) or how many cycles (``after_cycles``), and each key figure's change at the
    end (its :func:`change_ratio`; per second for a settling over time)."""

    settled: bool
    after_s: float | None = None
    after_cycles: int | None = None
    change: dict[str, float] = dataclasses.field(default_factory=dict)
