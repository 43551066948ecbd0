"""Reversible state changes of a closed mass of ideal gas (Kiencke & Nielsen, section 2.1.3).

Each function takes the start :class:`GasState` and the one quantity that fixes the end state,
and returns a :class:`Process` with the end state, the work done **by** the gas, the heat
brought **into** it, and the changes of internal energy, enthalpy and entropy (the book's sign
convention, eq. 2.3: dq = du + dw). Caloric properties come from the :class:`IdealGas`, so the
same function serves constant and temperature-dependent properties; with cp(T) the integrals
are exact (polynomials), not mean-κ approximations.
"""

from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp

from . import gas as g
from .gas import IdealGas


@dataclasses.dataclass(frozen=True)
class GasState:
    """Thermodynamic state of a closed gas mass: p, V, T (the mass follows from eq. 2.1)."""

    pressure_pa: jax.Array
    volume_m3: jax.Array
    temperature_k: jax.Array


@dataclasses.dataclass(frozen=True)
class Process:
    """A state change 1 → 2 and its energies: work by the gas, heat into the gas, Δu, Δh, ΔS."""

    start: GasState
    end: GasState
    work_j: jax.Array
    heat_j: jax.Array
    internal_energy_change_j: jax.Array
    enthalpy_change_j: jax.Array
    entropy_change_j_k: jax.Array


for _cls in (GasState, Process):
    jax.tree_util.register_dataclass(_cls, data_fields=[f.name for f in dataclasses.fields(_cls)],
                                     meta_fields=[])


def state_mass_kg(gas: IdealGas, state: GasState):
    """Mass of the gas in a state, m = pV/(RT) (eq. 2.1)."""
    return g.mass_kg(gas, state.pressure_pa, state.temperature_k, state.volume_m3)


def _process(gas: IdealGas, start: GasState, end: GasState, work_j) -> Process:
    """Assemble a Process: Δu, Δh, ΔS from the end states, heat from the first law q = Δu + w (eq. 2.3)."""
    m = state_mass_kg(gas, start)
    du = m * (g.internal_energy_j_kg(gas, end.temperature_k) - g.internal_energy_j_kg(gas, start.temperature_k))
    dh = m * (g.enthalpy_j_kg(gas, end.temperature_k) - g.enthalpy_j_kg(gas, start.temperature_k))
    ds = m * (g.entropy_j_kgk(gas, end.temperature_k, end.pressure_pa)
              - g.entropy_j_kgk(gas, start.temperature_k, start.pressure_pa))
    return Process(start, end, work_j, du + work_j, du, dh, ds)


def isothermal(gas: IdealGas, start: GasState, volume_m3) -> Process:
    """ϑ = const to volume V2: p1V1 = p2V2 (eq. 2.29), w = q = m R ϑ ln(V2/V1), Δu = Δh = 0."""
    end = GasState(start.pressure_pa * start.volume_m3 / volume_m3, jnp.asarray(volume_m3, float),
                   start.temperature_k)
    work = start.pressure_pa * start.volume_m3 * jnp.log(volume_m3 / start.volume_m3)
    return _process(gas, start, end, work)


def isobaric(gas: IdealGas, start: GasState, temperature_k) -> Process:
    """p = const to temperature ϑ2: V1/ϑ1 = V2/ϑ2 (eq. 2.31), q = Δh (2.32), w = m R (ϑ2 - ϑ1) (2.35)."""
    end = GasState(start.pressure_pa, start.volume_m3 * temperature_k / start.temperature_k,
                   jnp.asarray(temperature_k, float))
    return _process(gas, start, end, start.pressure_pa * (end.volume_m3 - start.volume_m3))


def isochoric(gas: IdealGas, start: GasState, temperature_k) -> Process:
    """V = const to temperature ϑ2: p1/ϑ1 = p2/ϑ2 (eq. 2.36), w = 0, q = Δu = m ∫cv dϑ (2.37, 2.38)."""
    end = GasState(start.pressure_pa * temperature_k / start.temperature_k, start.volume_m3,
                   jnp.asarray(temperature_k, float))
    return _process(gas, start, end, jnp.zeros_like(end.pressure_pa))


def _isentropic_end(gas: IdealGas, start: GasState, temperature_k, volume_m3) -> Process:
    """q = 0, so w = -Δu (eq. 2.47); ΔS is computed from the states and vanishes to round-off."""
    end = GasState(start.pressure_pa * start.volume_m3 * temperature_k / (start.temperature_k * volume_m3),
                   volume_m3, temperature_k)
    m = state_mass_kg(gas, start)
    work = -m * (g.internal_energy_j_kg(gas, temperature_k) - g.internal_energy_j_kg(gas, start.temperature_k))
    return _process(gas, start, end, work)


def isentropic(gas: IdealGas, start: GasState, volume_m3) -> Process:
    """Isentropic change to volume V2: p V^κ = const for constant κ (eq. 2.44), w = m cv (ϑ1 - ϑ2) (2.47)."""
    volume_m3 = jnp.asarray(volume_m3, float)
    t2 = g.isentropic_temperature_for_volume_k(gas, start.temperature_k, volume_m3 / start.volume_m3)
    return _isentropic_end(gas, start, t2, volume_m3)


def isentropic_to_pressure(gas: IdealGas, start: GasState, pressure_pa) -> Process:
    """Isentropic change to pressure p2 (compressor, turbine; eq. 2.44 with ϑ p^((1-κ)/κ) = const)."""
    t2 = g.isentropic_temperature_for_pressure_k(gas, start.temperature_k, pressure_pa / start.pressure_pa)
    volume = start.volume_m3 * start.pressure_pa * t2 / (pressure_pa * start.temperature_k)
    return _isentropic_end(gas, start, t2, volume)


def isentropic_to_temperature(gas: IdealGas, start: GasState, temperature_k) -> Process:
    """Isentropic change to temperature ϑ2; the volume follows from ds = 0 (eq. 2.58 for constant κ)."""
    temperature_k = jnp.asarray(temperature_k, float)
    log_ratio = g.isentropic_log_volume_ratio(gas, start.temperature_k, temperature_k)
    return _isentropic_end(gas, start, temperature_k, start.volume_m3 * jnp.exp(log_ratio))


def polytropic(gas: IdealGas, start: GasState, exponent, volume_m3) -> Process:
    """p V^n = const to volume V2 (section 2.1.3, polytropic change): w = (p1V1 - p2V2)/(n - 1).

    The heat follows from the first law, q = Δu + w. At n = 1 this is the isothermal change;
    there the work formula's limit m R ϑ ln(V2/V1) is used.
    """
    volume_m3 = jnp.asarray(volume_m3, float)
    p2 = start.pressure_pa * (start.volume_m3 / volume_m3) ** exponent
    t2 = start.temperature_k * p2 * volume_m3 / (start.pressure_pa * start.volume_m3)
    near_one = jnp.abs(exponent - 1.0) < 1e-9
    safe = jnp.where(near_one, 2.0, exponent)
    work = jnp.where(near_one, start.pressure_pa * start.volume_m3 * jnp.log(volume_m3 / start.volume_m3),
                     (start.pressure_pa * start.volume_m3 - p2 * volume_m3) / (safe - 1.0))
    return _process(gas, start, GasState(p2, volume_m3, t2), work)


_PATH_BY_VOLUME = {"isothermal": isothermal, "isentropic": isentropic}
_PATH_BY_TEMPERATURE = {"isochoric": isochoric, "isobaric": isobaric}


@functools.partial(jax.jit, static_argnames=("kind", "points"))
def path(gas: IdealGas, kind: str, start: GasState, end: GasState, points: int = 60) -> GasState:
    """Intermediate states of a process of ``kind`` from ``start`` to ``end``, for p-V and T-s plots.

    Isothermal and isentropic paths are stepped in volume (geometrically), isochoric and isobaric
    ones in temperature; each point is the end state of the same process to that target.
    """
    if kind in _PATH_BY_VOLUME:
        targets = jnp.geomspace(start.volume_m3, end.volume_m3, points)
        change = _PATH_BY_VOLUME[kind]
    elif kind in _PATH_BY_TEMPERATURE:
        targets = jnp.linspace(start.temperature_k, end.temperature_k, points)
        change = _PATH_BY_TEMPERATURE[kind]
    else:
        raise ValueError(f"unknown process kind {kind!r}")
    return jax.vmap(lambda target: change(gas, start, target).end)(targets)
