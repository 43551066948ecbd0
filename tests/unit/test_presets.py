"""The preset registry: every bundled parameter set once, with its kind, and each loads as its kind's model."""

from collections import Counter
from importlib import resources

import pytest

from enginelab import assemblies, presets
from enginelab.components.free_piston import FreePistonModel, FreePistonParams
from enginelab.core.system import System
from enginelab.errors import ParameterError
from enginelab.io import load_yaml
from enginelab.units import INCH_M, POUND_FORCE_N, POUND_MASS_KG, PSI_PA

DATA = resources.files("enginelab").joinpath("data")


def _parameter_sets():
    """Every YAML file under data/ that is a named parameter set (not a table of cycles, fuels or species)."""
    for folder in DATA.iterdir():
        if folder.is_dir():
            for file in folder.iterdir():
                if file.name.endswith(".yaml") and "name" in load_yaml(file.read_text()):
                    yield f"data/{folder.name}/{file.name}"


def test_every_bundled_file_is_in_the_registry_once_with_its_kind():
    entries = presets.registry()
    assert Counter(entry.file for entry in entries) == Counter(_parameter_sets())
    assert all(presets.FOLDERS[entry.kind] == entry.file.rpartition("/")[0] for entry in entries)
    assert len({(entry.kind, entry.name) for entry in entries}) == len(entries)  # a name is unique within its kind


def test_every_entry_loads_as_what_it_builds():
    for entry in presets.registry():
        chosen = presets.load(entry.name, kind=entry.kind)
        if entry.kind in presets.MODELS:
            assert type(chosen.model).__name__ == entry.builds == presets.MODELS[entry.kind]
        else:
            assert callable(getattr(assemblies, entry.builds)) and isinstance(chosen.system, System)
        assert chosen.metadata["illustrative"] is entry.illustrative
        assert chosen.metadata["description"] == entry.description


def test_a_name_is_resolved_in_the_kind_asked_an_engine_unless_told():
    assert {entry.kind for entry in presets.registry() if entry.name == "si-2l"} == {"engine", "cylinder"}
    assert presets.load("si-2l").system.name and presets.load("si-2l", kind="cylinder").cylinder_count == 4
    with pytest.raises(ParameterError, match="midsize-6at is a preset of kind 'vehicle' .*kind='vehicle'"):
        presets.load("midsize-6at")
    with pytest.raises(ParameterError, match="'free_piston': .*did you mean 'free-piston'"):
        presets.registry("free_piston")


def test_the_free_piston_preset_is_me_240_s_standard_gasifier():
    """ME-240 Table 1 (5.20 in stroke, 58 lbm, 127.60 in² compressor pistons) and Table 2 (η 0.75,
    160 lbf Coulomb friction, 14.70 psia ambient), the defaults of FreePistonParams."""
    chosen = presets.load("me-240-gasifier", kind="free-piston")
    assert chosen.params == FreePistonParams() and chosen.model == FreePistonModel()
    p = chosen.params
    assert p.stroke_limit_m == pytest.approx(5.20 * INCH_M) and p.piston_mass_kg == pytest.approx(58 * POUND_MASS_KG)
    assert p.compressor_area_m2 == pytest.approx(127.60 * INCH_M**2) and p.diesel_eff == 0.75
    assert p.coulomb_friction_n == pytest.approx(160 * POUND_FORCE_N)
    assert p.ambient_pressure_pa == pytest.approx(14.70 * PSI_PA)
    assert "ME-240" in chosen.metadata["source"] and chosen.metadata["licence"]
