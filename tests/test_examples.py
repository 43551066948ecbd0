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
    """A spark reserve catches the load step with about half the speed dip of the throttle alone
    (both dips short of a stall), and costs fuel at idle: the retarded spark burns less
    efficiently, by the spark efficiency η_σ(20°) of Guzzella & Onder, so the same torque takes
    more fuel, but less than 1/η_σ as much (the wider throttle pumps less)."""
    import enginelab as el
    from enginelab.physics.torque import parabolic_eff

    lines = _run("idle_speed_control_by_spark.py", tmp_path)
    (throttle_dip, throttle_fuel), (reserve_dip, reserve_fuel) = (
        [float(v) for v in line.rsplit(maxsplit=2)[1:]] for line in lines[1:3])
    idle = el.presets.load("idle-4").params
    idle_rpm = idle["idle"].idle_speed_rad_s * 30 / np.pi
    assert 0 < reserve_dip < 0.6 * throttle_dip < throttle_dip < idle_rpm  # about half (47 against 91 rpm)
    spark_eff = float(parabolic_eff(np.radians(20.0), idle["combustion"].spark_width_rad))
    assert 1 < reserve_fuel / throttle_fuel < 1 / spark_eff
