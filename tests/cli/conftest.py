"""Runs that two CLI test files check, made once per session."""

import json

import pytest
from enginelab_cli import run


@pytest.fixture(scope="session")
def hwfet_at_preset_mass(tmp_path_factory):
    """``drive --cycle hwfet --mode quasi-static`` at the preset's mass: its output folder and its
    JSON record (the README's run at 1800 kg is checked against it)."""
    out = tmp_path_factory.mktemp("hwfet")
    done = run("drive", "--cycle", "hwfet", "--mode", "quasi-static", "--out", str(out), "--format", "json")
    assert done.returncode == 0, done.stderr
    return out, json.loads(done.stdout)
