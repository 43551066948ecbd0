"""Ideal thermodynamic cycles (Kiencke & Nielsen, sections 2.1.4-2.3.3).

Two views of every cycle:

* **closed forms** — the book's efficiency formulas for constant κ (``otto_efficiency`` …);
* **process chains** — the cycle built process by process from :mod:`.processes`
  (``otto_cycle`` …), returning a :class:`Cycle` with every state point and the work and heat
  of every process. With a constant-property gas its efficiency equals the closed form; with
  cp(T) it is the exact value for that gas.

State names follow the book's figures ("1", "2", "3", "3'", …). Every chain starts from the
state at the beginning of compression (``initial``), the coldest state at the largest volume,
and the chain's last process returns to it. Processes whose heat is exchanged inside the engine
(regenerator, recuperator) are flagged ``regenerated`` and are not counted as heat input.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from . import gas as g
from .gas import IdealGas
from .processes import (
    GasState,
    Process,
    isentropic,
    isentropic_to_pressure,
    isentropic_to_temperature,
    isobaric,
    isochoric,
    isothermal,
    state_mass_kg,
)


# ---- closed forms (constant κ) --------------------------------------------------------------
def carnot_efficiency(t_hot_k, t_cold_k):
    """η = 1 - ϑ_cold/ϑ_hot (eq. 2.53, 2.63)."""
    return 1.0 - t_cold_k / t_hot_k


def carnot_compression_ratio(t_hot_k, t_cold_k, heat_capacity_ratio):
    """Isentropic volume ratio ε of the Carnot cycle, from η = 1 - 1/ε^(κ-1) (eq. 2.64-2.66)."""
    return (t_hot_k / t_cold_k) ** (1.0 / (heat_capacity_ratio - 1.0))


def otto_efficiency(compression_ratio, heat_capacity_ratio):
    """η = 1 - 1/ε^(κ-1) (eq. 2.71)."""
    return 1.0 - compression_ratio ** (1.0 - heat_capacity_ratio)


def diesel_efficiency(compression_ratio, cutoff_ratio, heat_capacity_ratio):
    """η = 1 - (1/ε^(κ-1)) (ρ^κ - 1)/(κ(ρ - 1)) with ρ = V3/V2 (eq. 2.72, 2.73)."""
    k, rho = heat_capacity_ratio, cutoff_ratio
    return 1.0 - compression_ratio ** (1.0 - k) * (rho ** k - 1.0) / (k * (rho - 1.0))


def seiliger_efficiency(compression_ratio, pressure_ratio, cutoff_ratio, heat_capacity_ratio):
    """η = 1 - (1/ε^(κ-1)) (χρ^κ - 1)/(χ - 1 + κχ(ρ - 1)), χ = p3/p2, ρ = V3'/V3 (eq. 2.74, 2.75)."""
    k, chi, rho = heat_capacity_ratio, pressure_ratio, cutoff_ratio
    return 1.0 - compression_ratio ** (1.0 - k) * (chi * rho ** k - 1.0) / (chi - 1.0 + k * chi * (rho - 1.0))


def brayton_efficiency(pressure_ratio, heat_capacity_ratio):
    """η = 1 - ϑ1/ϑ2 = 1 - π^(-(κ-1)/κ), π = p2/p1 (eq. 2.79)."""
    return 1.0 - pressure_ratio ** ((1.0 - heat_capacity_ratio) / heat_capacity_ratio)


def brayton_recuperated_efficiency(pressure_ratio, t_hot_k, t_cold_k, heat_capacity_ratio):
    """Complete recuperation (ϑ2' = ϑ4, ϑ4' = ϑ2): η = 1 - ϑ2/ϑ3 (eq. 2.80-2.82)."""
    t2 = t_cold_k * pressure_ratio ** ((heat_capacity_ratio - 1.0) / heat_capacity_ratio)
    return 1.0 - t2 / t_hot_k


def stirling_efficiency(t_hot_k, t_cold_k):
    """With an ideal regenerator, η = 1 - ϑ1/ϑ3 (eq. 2.83), the Carnot value."""
    return 1.0 - t_cold_k / t_hot_k


def steam_efficiency(compression_ratio, cutoff_ratio, pressure_ratio, heat_capacity_ratio):
    """Steam-engine cycle of section 2.3.3, ε = V3/V1, ρ = V2/V1 = V3/V4, χ = p1'/p1.

    The printed eq. 2.86 is damaged; derived here from the book's process list: heat in
    q11' + q1'2, heat out q33' + q3'4, with ϑ4 = ϑ1 (ρ/ε)^(κ-1) and ϑ3 = χ ϑ4:

        η = 1 - (ρ^(κ-1)/ε^(κ-1)) ((χ - 1) + (κ - 1) ln ρ) / ((χ - 1) + (κ - 1) χ ln ρ)
    """
    k, rho, chi = heat_capacity_ratio, cutoff_ratio, pressure_ratio
    log_rho = jnp.log(rho)
    return 1.0 - (rho / compression_ratio) ** (k - 1.0) * ((chi - 1.0) + (k - 1.0) * log_rho) / (
        (chi - 1.0) + (k - 1.0) * chi * log_rho)


# ---- process chains ------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Cycle:
    """State points and processes of one ideal cycle (a JAX pytree; vmap adds a leading axis)."""

    state_names: tuple[str, ...]
    process_names: tuple[str, ...]
    process_kinds: tuple[str, ...]
    regenerated: tuple[bool, ...]
    pressure_pa: jax.Array
    volume_m3: jax.Array
    temperature_k: jax.Array
    entropy_j_kgk: jax.Array  # specific entropy relative to the initial state
    work_j: jax.Array  # by the gas, per process
    heat_j: jax.Array  # into the gas, per process
    internal_energy_change_j: jax.Array
    enthalpy_change_j: jax.Array
    entropy_change_j_k: jax.Array
    mass_kg: jax.Array
    closure_ratio: jax.Array  # worst of |x_end/x_start - 1| for p, V, T over the whole chain

    @property
    def net_work_j(self):
        """w = Σ w_i over the cycle (e.g. eq. 2.54)."""
        return self.work_j.sum(axis=-1)

    @property
    def heat_input_j(self):
        """Heat brought in from outside: Σ of the positive q_i not exchanged in a regenerator."""
        external = ~jnp.asarray(self.regenerated)
        return jnp.where(external & (self.heat_j > 0.0), self.heat_j, 0.0).sum(axis=-1)

    @property
    def thermal_eff(self):
        """η_th = w / q_in from the sum of the processes."""
        return self.net_work_j / self.heat_input_j

    @property
    def displacement_m3(self):
        """Largest minus smallest volume of the cycle (V_d for the piston cycles)."""
        return self.volume_m3.max(axis=-1) - self.volume_m3.min(axis=-1)

    @property
    def mean_effective_pressure_pa(self):
        """mep = w / V_d: the constant pressure that would do the net work over one stroke."""
        return self.net_work_j / self.displacement_m3


jax.tree_util.register_dataclass(
    Cycle, meta_fields=["state_names", "process_names", "process_kinds", "regenerated"],
    data_fields=[f.name for f in dataclasses.fields(Cycle)][4:])


def _assemble(gas: IdealGas, initial: GasState, states: dict[str, GasState],
              processes: list[tuple[str, str, Process, bool]]) -> Cycle:
    def stack(attr):
        return jnp.stack([jnp.asarray(getattr(s, attr), float) for s in states.values()], -1)

    def per_process(attr):
        return jnp.stack([getattr(p, attr) for _, _, p, _ in processes], -1)

    names = tuple(states)
    pressure, volume, temperature = stack("pressure_pa"), stack("volume_m3"), stack("temperature_k")
    entropy = (g.entropy_j_kgk(gas, temperature, pressure)
               - g.entropy_j_kgk(gas, initial.temperature_k, initial.pressure_pa)[..., None])
    first, last = processes[0][2].start, processes[-1][2].end
    closure = jnp.max(jnp.stack([jnp.abs(getattr(last, a) / getattr(first, a) - 1.0)
                                 for a in ("pressure_pa", "volume_m3", "temperature_k")]), axis=0)
    return Cycle(names, tuple(n for n, *_ in processes), tuple(k for _, k, _, _ in processes),
                 tuple(r for *_, r in processes), pressure, volume, temperature, entropy,
                 per_process("work_j"), per_process("heat_j"), per_process("internal_energy_change_j"),
                 per_process("enthalpy_change_j"), per_process("entropy_change_j_k"), state_mass_kg(gas, initial),
                 closure)


def _named(processes: list[tuple[str, str, Process, bool]], first: str) -> dict[str, GasState]:
    """State dict in process order: the start of the first process, then each end but the last."""
    states = {first: processes[0][2].start}
    for name, _, process, _ in processes[:-1]:
        states[name.split("→")[1]] = process.end
    return states


def carnot_cycle(gas: IdealGas, initial: GasState, t_hot_k, isothermal_ratio) -> Cycle:
    """Carnot cycle (section 2.1.4, Figure 2.9): 1→2 isothermal expansion at ϑ_hot by V2/V1 =
    ``isothermal_ratio``, 2→3 isentropic expansion to ϑ_cold, 3→4 isothermal compression,
    4→1 isentropic compression. ``initial`` is state 3 (coldest, largest volume)."""
    s4 = isothermal(gas, initial, initial.volume_m3 / isothermal_ratio).end
    s1 = isentropic_to_temperature(gas, s4, t_hot_k).end
    p12 = isothermal(gas, s1, s1.volume_m3 * isothermal_ratio)
    p23 = isentropic_to_temperature(gas, p12.end, initial.temperature_k)
    p34 = isothermal(gas, p23.end, p23.end.volume_m3 / isothermal_ratio)
    p41 = isentropic_to_temperature(gas, p34.end, t_hot_k)
    processes = [("1→2", "isothermal", p12, False), ("2→3", "isentropic", p23, False),
                 ("3→4", "isothermal", p34, False), ("4→1", "isentropic", p41, False)]
    return _assemble(gas, initial, _named(processes, "1"), processes)


def otto_cycle(gas: IdealGas, initial: GasState, compression_ratio, pressure_ratio) -> Cycle:
    """Otto (SI) cycle (section 2.2.1, Figure 2.10): isentropic compression by ε = V1/V2 (2.69),
    isochoric heat input to p3 = χ p2, isentropic expansion, isochoric heat rejection."""
    p12 = isentropic(gas, initial, initial.volume_m3 / compression_ratio)
    p23 = isochoric(gas, p12.end, p12.end.temperature_k * pressure_ratio)
    p34 = isentropic(gas, p23.end, initial.volume_m3)
    p41 = isochoric(gas, p34.end, initial.temperature_k)
    processes = [("1→2", "isentropic", p12, False), ("2→3", "isochoric", p23, False),
                 ("3→4", "isentropic", p34, False), ("4→1", "isochoric", p41, False)]
    return _assemble(gas, initial, _named(processes, "1"), processes)


def diesel_cycle(gas: IdealGas, initial: GasState, compression_ratio, cutoff_ratio) -> Cycle:
    """Diesel cycle (section 2.2.2, Figure 2.11): isentropic compression, isobaric heat input to
    V3 = ρ V2 (2.72), isentropic expansion, isochoric heat rejection."""
    p12 = isentropic(gas, initial, initial.volume_m3 / compression_ratio)
    p23 = isobaric(gas, p12.end, p12.end.temperature_k * cutoff_ratio)
    p34 = isentropic(gas, p23.end, initial.volume_m3)
    p41 = isochoric(gas, p34.end, initial.temperature_k)
    processes = [("1→2", "isentropic", p12, False), ("2→3", "isobaric", p23, False),
                 ("3→4", "isentropic", p34, False), ("4→1", "isochoric", p41, False)]
    return _assemble(gas, initial, _named(processes, "1"), processes)


def seiliger_cycle(gas: IdealGas, initial: GasState, compression_ratio, pressure_ratio, cutoff_ratio) -> Cycle:
    """Seiliger (dual) cycle (section 2.2.3, Figure 2.12): isentropic compression, isochoric heat
    input to p3 = χ p2, isobaric heat input to V3' = ρ V3 (2.74), isentropic expansion,
    isochoric heat rejection."""
    p12 = isentropic(gas, initial, initial.volume_m3 / compression_ratio)
    p23 = isochoric(gas, p12.end, p12.end.temperature_k * pressure_ratio)
    p33 = isobaric(gas, p23.end, p23.end.temperature_k * cutoff_ratio)
    p34 = isentropic(gas, p33.end, initial.volume_m3)
    p41 = isochoric(gas, p34.end, initial.temperature_k)
    processes = [("1→2", "isentropic", p12, False), ("2→3", "isochoric", p23, False),
                 ("3→3'", "isobaric", p33, False), ("3'→4", "isentropic", p34, False),
                 ("4→1", "isochoric", p41, False)]
    return _assemble(gas, initial, _named(processes, "1"), processes)


def brayton_cycle(gas: IdealGas, initial: GasState, pressure_ratio, t_hot_k) -> Cycle:
    """Brayton / Joule cycle (section 2.3.1, Figure 2.17): isentropic compression to p2 = π p1,
    isobaric heat input to ϑ3 = ``t_hot_k``, isentropic expansion to p1, isobaric heat rejection.
    The volumes are those of the gas parcel that passes through the machine."""
    p12 = isentropic_to_pressure(gas, initial, initial.pressure_pa * pressure_ratio)
    p23 = isobaric(gas, p12.end, t_hot_k)
    p34 = isentropic_to_pressure(gas, p23.end, initial.pressure_pa)
    p41 = isobaric(gas, p34.end, initial.temperature_k)
    processes = [("1→2", "isentropic", p12, False), ("2→3", "isobaric", p23, False),
                 ("3→4", "isentropic", p34, False), ("4→1", "isobaric", p41, False)]
    return _assemble(gas, initial, _named(processes, "1"), processes)


def brayton_recuperated_cycle(gas: IdealGas, initial: GasState, pressure_ratio, t_hot_k) -> Cycle:
    """Brayton cycle with complete recuperation (section 2.3.1, Figure 2.18, eq. 2.80-2.82):
    the compressed air is heated by the exhaust to ϑ2' = ϑ4, the exhaust cooled to ϑ4' = ϑ2.
    Needs ϑ4 ≥ ϑ2; the two recuperator processes are flagged ``regenerated``."""
    p12 = isentropic_to_pressure(gas, initial, initial.pressure_pa * pressure_ratio)
    hot = GasState(p12.end.pressure_pa, p12.end.volume_m3 * t_hot_k / p12.end.temperature_k, t_hot_k)
    t4 = isentropic_to_pressure(gas, hot, initial.pressure_pa).end.temperature_k
    p22 = isobaric(gas, p12.end, t4)
    p23 = isobaric(gas, p22.end, t_hot_k)
    p34 = isentropic_to_pressure(gas, p23.end, initial.pressure_pa)
    p44 = isobaric(gas, p34.end, p12.end.temperature_k)
    p41 = isobaric(gas, p44.end, initial.temperature_k)
    processes = [("1→2", "isentropic", p12, False), ("2→2'", "isobaric", p22, True),
                 ("2'→3", "isobaric", p23, False), ("3→4", "isentropic", p34, False),
                 ("4→4'", "isobaric", p44, True), ("4'→1", "isobaric", p41, False)]
    return _assemble(gas, initial, _named(processes, "1"), processes)


def stirling_cycle(gas: IdealGas, initial: GasState, compression_ratio, t_hot_k) -> Cycle:
    """Stirling cycle with ideal regenerator (section 2.3.2, Figure 2.20): 1→2 isothermal
    compression at ϑ_cold by ε = V1/V2, 2→3 isochoric heating in the regenerator, 3→4 isothermal
    expansion at ϑ_hot, 4→1 isochoric cooling in the regenerator."""
    p12 = isothermal(gas, initial, initial.volume_m3 / compression_ratio)
    p23 = isochoric(gas, p12.end, t_hot_k)
    p34 = isothermal(gas, p23.end, initial.volume_m3)
    p41 = isochoric(gas, p34.end, initial.temperature_k)
    processes = [("1→2", "isothermal", p12, False), ("2→3", "isochoric", p23, True),
                 ("3→4", "isothermal", p34, False), ("4→1", "isochoric", p41, True)]
    return _assemble(gas, initial, _named(processes, "1"), processes)


def steam_cycle(gas: IdealGas, initial: GasState, compression_ratio, cutoff_ratio, pressure_ratio) -> Cycle:
    """Steam-engine cycle, the book's ideal-gas model (section 2.3.3, Figure 2.23):
    1→1' isochoric admission to ϑ1' = χ ϑ1 (χ = p1'/p1), 1'→2 isothermal expansion to V2 = ρ V1,
    2→3 isentropic expansion to V3 = ε V1, 3→3' isochoric release, 3'→4 isothermal compression to
    V4 = V3/ρ, 4→1 isentropic compression. ``initial`` is state 3' (coldest, largest volume)."""
    v_min = initial.volume_m3 / compression_ratio
    s4 = isothermal(gas, initial, initial.volume_m3 / cutoff_ratio).end
    s1 = isentropic(gas, s4, v_min).end
    p11 = isochoric(gas, s1, s1.temperature_k * pressure_ratio)
    p12 = isothermal(gas, p11.end, v_min * cutoff_ratio)
    p23 = isentropic(gas, p12.end, initial.volume_m3)
    p33 = isochoric(gas, p23.end, initial.temperature_k)
    p34 = isothermal(gas, p33.end, initial.volume_m3 / cutoff_ratio)
    p41 = isentropic(gas, p34.end, v_min)
    processes = [("1→1'", "isochoric", p11, False), ("1'→2", "isothermal", p12, False),
                 ("2→3", "isentropic", p23, False), ("3→3'", "isochoric", p33, False),
                 ("3'→4", "isothermal", p34, False), ("4→1", "isentropic", p41, False)]
    return _assemble(gas, initial, _named(processes, "1"), processes)
