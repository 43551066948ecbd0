"""Results of a simulation: named signals over time, and the key figures of an engine run."""

from __future__ import annotations

import csv
import dataclasses
import io

import jax
import numpy as np

from .errors import unknown_choice
from .io import atomic_write


@dataclasses.dataclass(frozen=True)
class Result:
    """Signals of one run by dotted name (numpy arrays over ``time_s``) and what produced them.

    A Result is a JAX pytree (the time and the signals are its leaves), so a traced run returns one
    of JAX arrays through ``jit``, ``grad`` and ``vmap``."""

    time_s: np.ndarray
    signals: dict[str, np.ndarray]
    metadata: dict

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self.signals:
            raise KeyError(unknown_choice("signal", name, sorted(self.signals)).allowed)
        return self.signals[name]

    @property
    def names(self) -> list[str]:
        return list(self.signals)

    def final(self) -> dict[str, float]:
        """Every signal's last value."""
        return {k: float(v[-1]) for k, v in self.signals.items()}

    def mean_over_last(self, duration_s: float) -> dict[str, float]:
        """Every signal averaged over the last ``duration_s`` (steady values of a rippling run)."""
        window = self.time_s >= self.time_s[-1] - duration_s
        return {k: float(v[window].mean()) for k, v in self.signals.items()}

    def to_csv(self, path) -> None:
        """All signals, one column each (SI units, named with their suffix), written atomically."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(["time_s", *self.signals])
        writer.writerows(np.column_stack([self.time_s, *self.signals.values()]).tolist())
        atomic_write(path, buffer.getvalue())


jax.tree_util.register_pytree_node(
    Result, lambda r: ((r.time_s, r.signals), tuple(r.metadata.items())),
    lambda metadata, leaves: Result(*leaves, dict(metadata)))


def engine_kpis(result: Result, signals: dict[str, str], stoichiometric_afr_ratio: float,
                window_s: float = 0.5) -> dict[str, float]:
    """Speed, torque, power, λ, air and fuel flow and BSFC, averaged over the last ``window_s``.

    ``signals`` maps "speed", "torque", "air_flow", "fuel_flow" and "manifold_pressure" to the
    model's dotted names. BSFC = ṁ_f / P (Arifin eq. 88 with sfc = ṁ_g/P), NaN at zero power.
    """
    steady = result.mean_over_last(window_s)
    speed, torque = steady[signals["speed"]], steady[signals["torque"]]
    air, fuel = steady[signals["air_flow"]], steady[signals["fuel_flow"]]
    power = speed * torque
    return {"speed_rad_s": speed, "torque_nm": torque, "power_w": power,
            "lambda_ratio": air / (fuel * stoichiometric_afr_ratio), "air_flow_kg_s": air, "fuel_flow_kg_s": fuel,
            "manifold_pressure_pa": steady[signals["manifold_pressure"]],
            "bsfc_kg_j": fuel / power if power > 0 else float("nan")}
