"""Flow through the throttle: plate open area and compressible orifice flow.

Arifin et al., *State-space formulation for a CNG converted diesel engine*, eq. 1-11 (after
Heywood 1988, section 7.2). Crossley & Cook's empirical throttle is in :mod:`.crossley_cook`.

Sign convention: a mass flow is positive from side 1 (upstream when p1 > p2) to side 2; when
p2 > p1 the same function gives the reverse flow, negative, with side 2's temperature.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

#: Default start of the laminar branch: for p_low/p_high above this the flow function is
#: continued linearly to zero at pressure ratio 1, so flow and derivative stay finite.
LAMINAR_PRESSURE_RATIO = 0.99


# ---- throttle plate open area --------------------------------------------------------------
@jax.custom_jvp
def _strip_area(half_width_ratio):
    """Area of the strip |y| ≤ u of the unit disk, S(u) = 2(u√(1-u²) + asin u), 0 ≤ u ≤ 1."""
    u = half_width_ratio
    return 2.0 * (u * jnp.sqrt(1.0 - u * u) + jnp.arcsin(u))


@_strip_area.defjvp
def _strip_area_jvp(primals, tangents):
    (u,), (du,) = primals, tangents
    return _strip_area(u), 4.0 * jnp.sqrt(jnp.clip(1.0 - u * u, 0.0, None)) * du  # S'(u) = 4√(1-u²)


def throttle_open_area_m2(angle_rad, bore_m, shaft_m, closed_angle_rad=0.0):
    """Open area of a butterfly throttle (Arifin eq. 1 and 2, after Heywood 1988, section 7.2).

    The plate closes the bore (diameter D) at ``closed_angle_rad`` ψ0, angles measured from the
    plane normal to the bore axis; the shaft (diameter d) blocks a strip across the bore. Seen
    along the axis, the plate at angle ψ is an ellipse of semi-axes R and R c, c = cos ψ/cos ψ0:

        A = π R² (1 - c) - R² [S(a) - c S(a/c)],   a = d/D,   c ≥ a,

    with S the strip area of the unit disk; once c < a the plate hides behind the shaft and the
    area stays at its maximum π R² - R² S(a). The formula printed in the seed is damaged; this
    one is derived from the geometry and checked against a numerical area in the tests.
    """
    radius = 0.5 * bore_m
    a = shaft_m / bore_m
    c = jnp.maximum(jnp.cos(angle_rad) / jnp.cos(closed_angle_rad), a)
    # a/c ≤ 1 since c ≥ a; the bound changes no value, but lets XLA fuse the division into its users
    return radius ** 2 * (jnp.pi * (1.0 - c) - _strip_area(a) + c * _strip_area(jnp.minimum(a / c, 1.0)))


# ---- compressible orifice flow ------------------------------------------------------------------
def critical_pressure_ratio(heat_capacity_ratio):
    """(p/p0)* = (2/(γ+1))^(γ/(γ-1)), below which the throat is choked (Arifin eq. 5)."""
    g = heat_capacity_ratio
    return (2.0 / (g + 1.0)) ** (g / (g - 1.0))


def choked_flow_function(heat_capacity_ratio):
    """Ψ* = √γ (2/(γ+1))^((γ+1)/(2(γ-1))), the flow function at the critical ratio.

    Arifin's eq. 6 prints {γ (2γ/(γ-1))^((γ+1)/(γ-1))}^½, which is not the limit of eq. 4; this is
    (0.6847 for γ = 1.4).
    """
    g = heat_capacity_ratio
    return jnp.sqrt(g) * (2.0 / (g + 1.0)) ** ((g + 1.0) / (2.0 * (g - 1.0)))


def _isentropic_flow_function(pressure_ratio, g):
    """Ψ(Π) = {2γ/(γ-1) [Π^(2/γ) - Π^((γ+1)/γ)]}^½ (Arifin eq. 4 and 10), written with the one
    power a = Π^(1/γ) as {2γ/(γ-1) a (a - Π)}^½."""
    a = pressure_ratio ** (1.0 / g)
    return jnp.sqrt(2.0 * g / (g - 1.0) * a * (a - pressure_ratio))


def flow_function(pressure_ratio, heat_capacity_ratio, laminar_pressure_ratio=LAMINAR_PRESSURE_RATIO):
    """Flow function Ψ(Π) of an orifice, Π = p_downstream/p_upstream in [0, 1].

    Choked (constant Ψ*, eq. 5-6) below the critical ratio, isentropic (eq. 4) above it, and, for
    Π above ``laminar_pressure_ratio`` Π_l, the laminar branch that keeps dΨ/dΠ finite at Π = 1
    (where eq. 4's slope is infinite): with s = 1 - Π, Ψ = a s + c s³, the cubic with Ψ(1) = 0 and
    no curvature there (flow proportional to the pressure difference, as laminar flow is) that meets
    eq. 4 at Π_l in value and slope, so Ψ is continuously differentiable (C¹) throughout. For
    δ = Ψ(Π_l)/s_l and m = -dΨ/dΠ of eq. 4 at Π_l: a = (3δ - m)/2, c = (m - δ)/(2 s_l²); Ψ rises
    monotonically from Π = 1, since m ≈ δ/2 near Π = 1 (γ = 1.4, Π_l = 0.99: δ = 14.07, m = 6.96,
    dΨ/dΠ(1) = -a = -17.6).
    """
    g = heat_capacity_ratio
    # not clipped at 1 (the orifice's ratio never exceeds it): a clip's derivative at its bound is
    # one half, so the slope at Π = 1 (no flow, where linearisations sit) would come out halved,
    # and a where there makes XLA split a compiled RK4 step (idle-4: 2.7x slower)
    ratio = jnp.maximum(pressure_ratio, critical_pressure_ratio(g))
    turbulent = _isentropic_flow_function(jnp.minimum(ratio, laminar_pressure_ratio), g)
    at_switch, slope = jax.jvp(lambda r: _isentropic_flow_function(r, g), (jnp.asarray(laminar_pressure_ratio, float),),
                               (jnp.ones_like(laminar_pressure_ratio, dtype=float),))
    width = 1.0 - laminar_pressure_ratio
    secant, steepness = at_switch / width, -slope
    s = 1.0 - ratio
    laminar = s * (0.5 * (3.0 * secant - steepness) + 0.5 * (steepness - secant) * (s / width) ** 2)
    return jnp.where(ratio > laminar_pressure_ratio, laminar, turbulent)


def orifice_mass_flow_kg_s(area_m2, discharge_coefficient_ratio, pressure_1_pa, temperature_1_k, pressure_2_pa,
                           temperature_2_k, gas_constant_j_kgk, heat_capacity_ratio,
                           laminar_pressure_ratio=LAMINAR_PRESSURE_RATIO):
    """ṁ = C_D A p0/√(R ϑ0) Ψ(p/p0) (Arifin eq. 8-11) from side 1 to side 2, negative if p2 > p1.

    p0, ϑ0 are the stagnation state of whichever side has the higher pressure.
    """
    forward = pressure_1_pa >= pressure_2_pa
    p_up = jnp.where(forward, pressure_1_pa, pressure_2_pa)
    p_down = jnp.where(forward, pressure_2_pa, pressure_1_pa)
    t_up = jnp.where(forward, temperature_1_k, temperature_2_k)
    psi = flow_function(p_down / p_up, heat_capacity_ratio, laminar_pressure_ratio)
    flow = discharge_coefficient_ratio * area_m2 * p_up / jnp.sqrt(gas_constant_j_kgk * t_up) * psi
    # times ±1, not where(forward, flow, -flow): that form makes XLA split a compiled step at the
    # comparison when the pressures are run-time values (RK4 on idle-4: 1.8× slower)
    return flow * jnp.where(forward, 1.0, -1.0)
