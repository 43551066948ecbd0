import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from enginelab.errors import ParameterError
from enginelab.params import Params, load_mapping, param, parse_overrides


class EngineParams(Params):
    compression_ratio: float = param(10.0, doc="ε", gt=1.0)
    intake_pressure_pa: float = param(1.0e5, doc="p", gt=0.0)
    efficiency_eff: float = param(0.3, doc="η", ge=0.0, le=1.0)


def test_reports_every_problem_at_once_with_range():
    with pytest.raises(ParameterError) as info:
        EngineParams(compression_ratio=0.9, intake_pressure_pa=-1.0, efficiency_eff=float("nan"))
    text = str(info.value)
    assert len(info.value.problems) == 3
    assert "compression_ratio = 0.9: must be a finite number > 1" in text
    assert "intake_pressure_pa = -1.0" in text and "efficiency_eff = nan" in text


def test_unknown_key_suggests_the_closest_name():
    with pytest.raises(ParameterError, match="did you mean 'compression_ratio'"):
        EngineParams.from_dict({"compresion_ratio": 11})


def test_unknown_key_and_bad_value_reported_together():
    with pytest.raises(ParameterError) as info:
        EngineParams.from_dict({"compresion_ratio": 11, "intake_pressure_pa": "-2 bar"})
    assert [p.path for p in info.value.problems] == ["compresion_ratio", "intake_pressure_pa"]


def test_values_with_units_from_files(tmp_path):
    toml = tmp_path / "engine.toml"
    toml.write_text('compression_ratio = 12\nintake_pressure_pa = "0.9 bar"\n')
    yml = tmp_path / "engine.yaml"
    yml.write_text("compression_ratio: 12\nintake_pressure_pa: 90 kPa\n")
    for path in (toml, yml):
        p = EngineParams.from_file(path, ["efficiency_eff=0.4"])
        assert (p.compression_ratio, p.intake_pressure_pa, p.efficiency_eff) == (12.0, pytest.approx(9e4), 0.4)


def test_bad_files_are_named(tmp_path):
    with pytest.raises(ParameterError, match="file not found"):
        load_mapping(tmp_path / "missing.toml")
    broken = tmp_path / "broken.toml"
    broken.write_text("compression_ratio = = 3")
    with pytest.raises(ParameterError, match="cannot be parsed"):
        load_mapping(broken)
    with pytest.raises(ParameterError, match="key=value"):
        parse_overrides(["compression_ratio"])
    with pytest.raises(ParameterError, match="is a folder; a file is needed here"):
        load_mapping(tmp_path)
    latin = tmp_path / "latin.yaml"
    latin.write_bytes("intake_pressure_pa: 0,9 bar # réglé\n".encode("latin-1"))
    with pytest.raises(ParameterError, match="is not UTF-8 text \\(byte 0xe9 at position 31\\)"):
        load_mapping(latin)
    twice = tmp_path / "twice.yaml"
    twice.write_text("compression_ratio: 11\ncompression_ratio: 12\n")
    with pytest.raises(ParameterError, match="the key 'compression_ratio' is written twice"):
        load_mapping(twice)


@pytest.mark.parametrize("value, complaint", [
    ([10.0, 11.0], "must be a number, not a list"), (None, "must be a number, not NoneType"),
    ("11", "must be a number, not str"), (True, "must be a number, not bool"),
    (10**400, "within the range of a float")])
def test_a_value_of_the_wrong_kind_is_a_parameter_error(value, complaint):
    with pytest.raises(ParameterError, match=complaint):
        EngineParams(compression_ratio=value)
    with pytest.raises(ParameterError, match=complaint):
        EngineParams().replace(compression_ratio=value)


def test_params_are_pytrees_for_jit_vmap_and_grad():
    batch = EngineParams(np.linspace(2.0, 20.0, 7), np.full(7, 1e5), np.full(7, 0.3))
    eta = jax.vmap(lambda p: 1.0 - p.compression_ratio ** -0.4)(batch)
    assert eta.shape == (7,) and np.all(np.diff(eta) > 0)
    gradient = jax.grad(lambda p: p.compression_ratio * p.intake_pressure_pa)(EngineParams())
    assert gradient.compression_ratio == pytest.approx(1e5)


def test_batched_arrays_are_validated_elementwise():
    with pytest.raises(ParameterError, match=r"compression_ratio = 0.5: .* \(and 1 more\)"):
        EngineParams(compression_ratio=np.array([3.0, 0.5, 0.7]))


def test_params_are_frozen():
    with pytest.raises(AttributeError):
        EngineParams().compression_ratio = 3.0


@settings(max_examples=200, deadline=None)
@given(st.dictionaries(st.text(min_size=1, max_size=12), st.one_of(st.floats(), st.text(max_size=8), st.booleans()),
                       max_size=4))
def test_parser_either_builds_valid_params_or_names_every_bad_key(data):
    try:
        p = EngineParams.from_dict(data)
    except ParameterError as exc:
        paths = {problem.path for problem in exc.problems}
        assert paths, "a ParameterError must name at least one field"
        assert paths <= set(data) | set(EngineParams.field_names())
        assert {k for k in data if k not in EngineParams.field_names()} <= paths
    else:
        assert p.compression_ratio > 1.0 and p.intake_pressure_pa > 0.0 and 0.0 <= p.efficiency_eff <= 1.0


@settings(max_examples=100, deadline=None)
@given(st.floats(min_value=1e-3, max_value=1e3, allow_nan=False))
def test_parser_reads_engineering_units(bar):
    p = EngineParams.from_dict({"intake_pressure_pa": f"{bar!r} bar"})
    assert p.intake_pressure_pa == pytest.approx(bar * 1e5, rel=1e-12)


@settings(max_examples=60, deadline=None)
@given(ratio=st.floats(1.0001, 1e6), pressure_kpa=st.floats(1e-3, 1e6), fmt=st.sampled_from(["toml", "yaml"]))
def test_files_round_trip_through_the_parser(tmp_path_factory, ratio, pressure_kpa, fmt):
    path = tmp_path_factory.mktemp("cfg") / f"engine.{fmt}"
    if fmt == "toml":
        path.write_text(f'compression_ratio = {ratio!r}\nintake_pressure_pa = "{pressure_kpa!r} kPa"\n')
    else:
        path.write_text(f"compression_ratio: {ratio!r}\nintake_pressure_pa: {pressure_kpa!r} kPa\n")
    p = EngineParams.from_file(path)
    assert p.compression_ratio == pytest.approx(ratio, rel=1e-15)
    assert p.intake_pressure_pa == pytest.approx(pressure_kpa * 1e3, rel=1e-15)


class ManifoldParams(Params):
    volume_m3: float = param(2.0e-3, doc="plenum volume", gt=0.0)
    temperature_k: float = param(300.0, doc="gas temperature", gt=0.0)


class IntakeParams(Params):
    manifold: ManifoldParams = ManifoldParams()
    ambient_pressure_pa: float = param(1.0e5, doc="ambient pressure", gt=0.0)


def test_nested_sets_take_dotted_keys_and_tables(tmp_path):
    p = IntakeParams.from_dict({"manifold.volume_m3": "2.5 L", "ambient_pressure_pa": 9.5e4})
    assert p.manifold.volume_m3 == pytest.approx(2.5e-3) and p.manifold.temperature_k == 300.0
    config = tmp_path / "intake.toml"
    config.write_text("[manifold]\nvolume_m3 = 3e-3\n")
    q = IntakeParams.from_file(config, ["manifold.temperature_k=320"])
    assert (q.manifold.volume_m3, q.manifold.temperature_k) == (3e-3, 320.0)
    assert q.to_dict() == {"manifold": {"volume_m3": 3e-3, "temperature_k": 320.0}, "ambient_pressure_pa": 1e5}


def test_nested_problems_carry_the_full_key_path():
    with pytest.raises(ParameterError) as info:
        IntakeParams.from_dict({"manifold.volum_m3": 1.0, "manifold.temperature_k": -5, "ambient.x": 1})
    paths = [p.path for p in info.value.problems]
    assert paths == ["ambient.x", "manifold.volum_m3", "manifold.temperature_k"]
    assert "did you mean 'volume_m3'" in str(info.value)


def test_nested_sets_are_pytrees():
    leaves = jax.tree_util.tree_leaves(IntakeParams())
    assert leaves == [2.0e-3, 300.0, 1.0e5]


def test_a_field_without_a_unit_suffix_is_refused_at_definition():
    with pytest.raises(ValueError, match="no unit suffix"):
        class Broken(Params):  # noqa: F841
            volume: float = param(1.0, doc="no unit")


class _Map(Params):
    axis_pa: tuple = param((1.0e4, 5.0e4), doc="an axis", gt=0.0)
    table_eff: tuple = param(((0.5, 0.6), (0.7, 0.8)), doc="a table", gt=0.0, le=1.5)


def test_tables_come_from_lists_with_units_and_every_entry_is_checked():
    loaded = _Map.from_dict({"axis_pa": ["0.1 bar", "0.5 bar"], "table_eff": [[1, 1.2], [0.9, 1]]})
    assert loaded.axis_pa == (1.0e4, 5.0e4) and loaded.table_eff == ((1.0, 1.2), (0.9, 1.0))
    assert _Map.from_dict(loaded.to_dict()) == loaded
    with pytest.raises(ParameterError, match=r"table_eff = 2.0: must be a finite number > 0 and ≤ 1.5"):
        _Map(table_eff=((0.5, 2.0), (0.7, 0.8)))
    with pytest.raises(ParameterError, match="axis_pa .* rectangular table"):
        _Map(axis_pa=((1.0,), (2.0, 3.0)))


def test_tables_are_pytree_leaves_for_jit():
    total = jax.jit(lambda p: jnp.sum(jnp.asarray(p.table_eff)) + jnp.sum(jnp.asarray(p.axis_pa)))(_Map())
    assert float(total) == pytest.approx(2.6 + 6.0e4)


class _Gas(Params):
    pressure_pa: float = param(1.0e5, doc="tunable", gt=0.0)
    heat_capacity_ratio: float = param(1.4, doc="compiled in", gt=1.0, tunable=False)


def test_non_tunable_fields_are_compiled_in_and_a_new_value_compiles_anew():
    assert jax.tree_util.tree_leaves(_Gas()) == [1.0e5]
    isentropic = jax.jit(lambda p: p.pressure_pa ** (1.0 / p.heat_capacity_ratio))
    assert float(isentropic(_Gas())) == pytest.approx(1.0e5 ** (1 / 1.4), rel=1e-14)
    assert float(isentropic(_Gas(heat_capacity_ratio=1.3))) == pytest.approx(1.0e5 ** (1 / 1.3), rel=1e-14)
    assert float(jax.grad(isentropic)(_Gas()).pressure_pa) == pytest.approx((1 / 1.4) * 1.0e5 ** (1 / 1.4 - 1))
    with pytest.raises(ParameterError, match="heat_capacity_ratio = 0.9"):
        _Gas(heat_capacity_ratio=0.9)


def test_a_count_is_a_whole_number():
    from enginelab.components.fuel import InjectorsParams

    assert InjectorsParams(cylinder_count=6).cylinder_count == 6.0
    with pytest.raises(ParameterError, match="cylinder_count = 4.5: must be a whole number"):
        InjectorsParams(cylinder_count=4.5)


def test_a_table_from_the_command_line_and_no_false_second_error():
    from enginelab.components.cylinders import MappedCylinderAirParams

    params = MappedCylinderAirParams.from_dict({"map_speed_rad_s": "[1000 rpm, 3000 rpm, 6000 rpm]"})
    assert params.map_speed_rad_s == pytest.approx((104.71976, 314.15927, 628.31853), rel=1e-6)
    with pytest.raises(ParameterError) as info:  # a speed axis that cannot be read, beside a 3 × 3 table
        MappedCylinderAirParams.from_dict({"map_speed_rad_s": "100,300,600", "displacement_m3": -1.0})
    assert [p.path for p in info.value.problems] == ["map_speed_rad_s", "displacement_m3"]
