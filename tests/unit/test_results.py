"""The one Result of every run: its save/load round trip, its per-cycle table, its failure, and its
life as a JAX pytree."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import enginelab as el
from enginelab.core.results import STOP, STOP_TIME, Result
from enginelab.core.settling import Settling
from enginelab.errors import ParameterError


def _full_result() -> Result:
    time_s = np.linspace(0.0, 1.0, 5)
    signals = {"piston.position_m": np.sin(time_s), "cylinders.pressure_pa": np.outer(time_s, [1.0, 2.0, 3.0]),
               STOP: np.array([0, 0, 0, 0, 2]), STOP_TIME: np.array([0.0, 0.0, 0.0, 0.0, 0.875])}
    metadata = {"integrator": "tsit5", "stops": [("piston.inner_dead_point", None),
                                                 ("piston.outer_limit", "the pistons hit the outer limit")]}
    return Result(time_s, signals, metadata, cycles={"idp_m": np.array([0.01, 0.011, np.nan])},
                  kpis={"idp_m": 0.011, "bsfc_kg_j": None}, absent={"bsfc_kg_j": "no brake work"},
                  warnings=("the cycle has not settled",), audit={"fuel_energy_j": 3.0, "unaccounted_j": -1e-9},
                  settling=Settling(False, after_cycles=None, change={"idp_m": 0.1}),
                  provenance={"params": el.presets.load("me-240-gasifier", kind="free-piston").params,
                              "preset": "me-240-gasifier"})


def test_a_saved_result_loads_back_equal_with_its_failure(tmp_path):
    """Every array bit for bit (NaN where a cycle did not finish), every figure and word; the
    parameter set of the provenance comes back as its dictionary."""
    result = _full_result()
    result.save(tmp_path / "run.npz")
    loaded = Result.load(tmp_path / "run.npz")
    np.testing.assert_array_equal(loaded.time_s, result.time_s)
    assert loaded.signals.keys() == result.signals.keys()
    for name, values in result.signals.items():
        np.testing.assert_array_equal(loaded[name], values)
    np.testing.assert_array_equal(loaded.cycles["idp_m"], result.cycles["idp_m"])
    assert (loaded.kpis, loaded.absent, loaded.warnings, loaded.audit, loaded.settling) == (
        result.kpis, result.absent, result.warnings, result.audit, result.settling)
    assert loaded.failure == result.failure and loaded.failure.event == "piston.outer_limit"
    assert loaded.failure.time_s == 0.875
    assert loaded.provenance["params"] == result.provenance["params"].to_dict()
    assert not list(tmp_path.glob(".*.tmp"))  # written through a temporary file, none left


def test_a_figure_that_is_not_finite_is_saved_as_absent_not_as_nan(tmp_path):
    result = _full_result().replace(kpis={"gas_power_w": float("nan"), "idp_m": 0.01})
    result.save(tmp_path / "run.npz")
    assert Result.load(tmp_path / "run.npz").kpis == {"gas_power_w": None, "idp_m": 0.01}


def test_the_per_cycle_table_is_a_frame_indexed_by_cycle_from_one():
    frame = _full_result().to_pandas("cycles")
    assert frame.index.name == "cycle" and list(frame.index) == [1, 2, 3]
    assert frame["idp_m"].iloc[1] == 0.011
    with pytest.raises(ParameterError, match="did you mean .cycles."):
        _full_result().to_pandas("cycle")


def test_plot_draws_the_named_signals_and_refuses_an_unknown_one(tmp_path):
    result = _full_result()
    result.plot(["piston.position_m"], tmp_path / "position.png", "a run")
    assert (tmp_path / "position.png").stat().st_size > 1000
    with pytest.raises(KeyError, match="did you mean 'piston.position_m'"):
        result.plot("piston.positon_m", tmp_path / "typo.png")


def test_a_result_with_its_figures_passes_through_jit_and_vmap():
    """The figures are leaves, so a traced function may compute them; the words and the settling
    travel as they are."""
    result = _full_result()

    @jax.jit
    def doubled(r: Result) -> Result:
        return r.replace(kpis={"idp_m": 2.0 * r.kpis["idp_m"]}, audit={k: -v for k, v in r.audit.items()})
    out = doubled(result.replace(kpis={"idp_m": 0.011}))
    assert float(out.kpis["idp_m"]) == pytest.approx(0.022) and float(out.audit["fuel_energy_j"]) == -3.0
    assert out.warnings == result.warnings and out.settling == result.settling
    members = jax.vmap(lambda scale: result.replace(signals={"x_m": scale * jnp.ones(5)}, kpis={"x_m": scale}))(
        jnp.arange(3.0))
    assert members.signals["x_m"].shape == (3, 5) and members.member(2)["x_m"][0] == 2.0
