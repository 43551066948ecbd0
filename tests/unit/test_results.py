"""The one Result of every run: its save/load round trip, its per-cycle table, its failure, and its
life as a JAX pytree."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import enginelab as el
from enginelab.core.results import STOP, STOP_TIME, Result
from enginelab.core.settling import Settling
from enginelab.errors import DataError, ParameterError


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


def test_a_figure_that_is_not_finite_is_refused_and_an_unmeasured_change_comes_back_unmeasured(tmp_path):
    """A NaN figure is not saved as if it had no meaning: it belongs in ``absent``, with why. A
    settling whose change was never measured (infinite) comes back so."""
    with pytest.raises(ValueError, match=r"kpis\['gas_power_w'\] = nan is not finite.*absent"):
        _full_result().replace(kpis={"gas_power_w": float("nan")}).save(tmp_path / "run.npz")
    with pytest.raises(ValueError, match="metadata and provenance must be finite"):
        _full_result().replace(metadata={"step_s": float("nan")}).save(tmp_path / "run.npz")
    assert not (tmp_path / "run.npz").exists()
    unmeasured = _full_result().replace(settling=Settling(False, after_s=100.0, change={"speed": float("inf")}))
    unmeasured.save(tmp_path / "run.npz")
    assert Result.load(tmp_path / "run.npz").settling == unmeasured.settling


def test_a_file_that_is_not_a_saved_result_is_refused_by_name(tmp_path):
    np.savez(tmp_path / "other.npz", x=np.ones(3))
    np.save(tmp_path / "array.npy", np.ones(3))
    (tmp_path / "text.npz").write_text("time_s,speed\n")
    for name in ("other.npz", "array.npy", "text.npz"):
        with pytest.raises(DataError, match=f"{name}: not a Result that Result.save wrote"):
            Result.load(tmp_path / name)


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
    with pytest.raises(ParameterError, match="did you mean 'piston.position_m'"):
        result.plot("piston.positon_m", tmp_path / "typo.png")
    with pytest.raises(ParameterError, match="at least one signal"):
        result.plot([], tmp_path / "none.png")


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
