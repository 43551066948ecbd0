"""A transport delay and a sensor lag as ordinary differential equations.

A pure delay e^(-sT) has no finite state; its first-order Padé approximant
e^(-sT) ≈ (1 - sT/2)/(1 + sT/2) has one: z' = (2/T)(u - z), delayed u ≈ 2z - u (exact in steady
state, with the right phase at low frequency: the form Guzzella & Onder (2010, ch. 3) use for the
exhaust gas between the cylinders and a λ sensor). A sensor of time constant τ is
y' = (u - y)/τ.
"""

from __future__ import annotations


def pade_state_rate(state, value, delay_s):
    """z' = (2/T)(u - z) of the first-order Padé delay."""
    return 2.0 / delay_s * (value - state)


def pade_delayed(state, value):
    """The delayed value 2z - u of the first-order Padé delay."""
    return 2.0 * state - value


def first_order_rate(measured, value, time_constant_s):
    """y' = (u - y)/τ of a first-order lag."""
    return (value - measured) / time_constant_s
