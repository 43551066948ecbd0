"""Every script in examples/ runs, writes its figure and prints what its physics says."""

import subprocess
import sys
from pathlib import Path

import numpy as np

EXAMPLES = {p.name: p for p in sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))}


def _run(name: str, folder: Path) -> list[str]:
    done = subprocess.run([sys.executable, str(EXAMPLES[name]), str(folder)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert list(folder.glob("*.png")), "an example writes its figure"
    return done.stdout.splitlines()


def test_every_example_is_checked_here():
    checked = {name.removeprefix("test_") + ".py" for name in globals() if name.startswith("test_")}
    assert set(EXAMPLES) <= checked


def test_otto_air_standard_vs_real_air(tmp_path):
    """The air standard is 1 - ε^-0.4 (Kiencke & Nielsen eq. 2.71); air whose cp rises with
    temperature does less, the less the more heat it is given (χ)."""
    rows = np.array([[float(v) for v in line.split()] for line in _run("otto_air_standard_vs_real_air.py", tmp_path)
                     if line[:5].strip().replace(".", "").isdigit()])
    eps, standard, real = rows[:, 0], rows[:, 1], rows[:, 2:]
    np.testing.assert_allclose(standard, 1.0 - eps ** -0.4, atol=5e-4)
    assert np.all(real < standard[:, None]) and np.all(np.diff(real, axis=1) < 0.0)


def test_idle_speed_control_by_spark(tmp_path):
    """A spark reserve catches the load step with about half the speed dip of the throttle alone, and
    costs fuel at idle (the retarded spark burns less efficiently)."""
    lines = _run("idle_speed_control_by_spark.py", tmp_path)
    (_, throttle_dip, throttle_fuel), (_, reserve_dip, reserve_fuel) = (
        line.rsplit(maxsplit=2) for line in lines[1:3])
    assert float(reserve_dip) < 0.6 * float(throttle_dip)  # about half (47 against 91 rpm)
    assert float(reserve_fuel) > float(throttle_fuel)
