"""``import enginelab as el``: the names a user needs, listed in ``__all__``, each loaded when
first used (importing enginelab loads no JAX)."""

import importlib
import subprocess
import sys

import pytest

import enginelab as el
from enginelab.errors import ParameterError


def test_every_public_name_is_there_and_listed():
    for name in el.__all__:
        assert getattr(el, name) is not None, name
    assert set(el.__all__) <= set(dir(el))
    assert el.Simulation.__module__ == "enginelab.core.simulation"
    assert el.presets.load is importlib.import_module("enginelab.presets").load
    assert el.drive_cycles is importlib.import_module("enginelab.scenarios.drive_cycles")
    with pytest.raises(AttributeError, match="Simulaton.*Simulation"):
        el.Simulaton  # noqa: B018


def test_importing_enginelab_loads_no_jax():
    code = "import sys, enginelab; print('jax' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"


def test_choices_given_as_strings_are_checked_with_a_did_you_mean():
    with pytest.raises(ParameterError, match="'si-2': .*did you mean 'si-2l'"):
        el.presets.load("si-2")
    with pytest.raises(ParameterError, match="'cilinder': .*did you mean 'cylinder'"):
        el.presets.load("si-2l", kind="cilinder")
    with pytest.raises(ParameterError, match="'udd': .*did you mean 'udds'"):
        el.drive_cycles.load("udd")
    with pytest.raises(ParameterError, match="'rk5': .*did you mean 'rk4'"):
        el.Simulation(el.presets.load("idle-4").system, 1e-3, 1.0, method="rk5")


def test_presets_of_every_kind_load_by_name():
    assert el.presets.load("si-2l").system.name
    assert el.presets.load("midsize-6at", kind="vehicle").params["body"].mass_kg > 0
    cylinder = el.presets.load("si-2l", kind="cylinder")
    assert cylinder.cylinder_count == 4
    assert "udds" in el.drive_cycles.names() and el.drive_cycles.load("udds").duration_s == pytest.approx(1369.0)
