"""Tables: piecewise-linear curves and bilinear maps, held at their ends.

The interpolants are written as sums of ramps over the (static) nodes, so that inside a compiled
step a map adds no lookup, gather or reduction kernel, and one clip per interval (half the work of
hat functions); they work elementwise on arrays of points, and under ``grad`` and ``vmap`` in
the points and the table's values alike.
"""

from __future__ import annotations

import jax.numpy as jnp


def ramps(value, nodes) -> list:
    """clip(x - x_i, 0, x_{i+1} - x_i) for each interval of the increasing ``nodes``."""
    return [jnp.clip(value - low, 0.0, high - low) for low, high in zip(nodes[:-1], nodes[1:])]


def piecewise_linear(value_ramps, nodes, values):
    """f_0 + Σ (f_{i+1} - f_i)/(x_{i+1} - x_i) ramp_i: the interpolant through (nodes, values),
    from the :func:`ramps` of the point."""
    return values[0] + sum((b - a) / (high - low) * ramp for ramp, a, b, low, high
                           in zip(value_ramps, values[:-1], values[1:], nodes[:-1], nodes[1:]))


def curve(value, nodes, values):
    """The piecewise-linear curve through (nodes, values) at ``value``, held at the end values outside."""
    return curve_of(value, linear_pieces(nodes, values))


def linear_pieces(nodes, values) -> tuple:
    """What :func:`curve` computes from its table alone: (the first value, and each interval's start,
    width and slope). A curve evaluated many times inside a loop (a root's search) takes them from
    outside it, where XLA does not move table arithmetic out of the loop itself."""
    return values[0], [(low, high - low, (b - a) / (high - low))
                       for a, b, low, high in zip(values[:-1], values[1:], nodes[:-1], nodes[1:])]


def curve_of(value, pieces):
    """The curve of :func:`linear_pieces` at ``value``: f_0 + Σ slope_i clip(x - x_i, 0, width_i)."""
    first, intervals = pieces
    return first + sum(slope * jnp.clip(value - low, 0.0, width) for low, width, slope in intervals)


def bilinear(row_value, column_value, row_nodes, column_nodes, table):
    """A map ``table[i][j]`` over rows (``row_nodes``) and columns (``column_nodes``) interpolated
    bilinearly, held at its edges: along the rows in each column, then along the columns."""
    by_row = ramps(row_value, row_nodes)
    columns = [piecewise_linear(by_row, row_nodes, [row[j] for row in table]) for j in range(len(column_nodes))]
    return curve(column_value, column_nodes, columns)
