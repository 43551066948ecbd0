"""Files as enginelab writes and reads them: atomic, with the user's permissions; strict YAML."""

import os
import stat
import threading

import pytest
import yaml

from enginelab.errors import ParameterError
from enginelab import io
from enginelab.io import atomic_write, discard_unfinished, load_yaml, run_folder


@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_written_files_have_the_permissions_the_umask_gives(tmp_path, mask, mode):
    old = os.umask(mask)
    try:
        path = atomic_write(tmp_path / "sub" / "result.json", "{}")
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == mode
    assert path.read_text() == "{}" and [p.name for p in path.parent.iterdir()] == ["result.json"]  # no debris


def test_a_yaml_key_written_twice_is_refused_at_any_depth():
    assert load_yaml("a:\n  b: 1\n  c: 2\n") == {"a": {"b": 1, "c": 2}}
    for text in ("a: 1\na: 2\n", "a:\n  b: 1\n  b: 2\n"):
        with pytest.raises(yaml.YAMLError, match="written twice"):
            load_yaml(text)


def test_a_run_folder_is_written_as_one_unit_and_replaced_only_when_asked(tmp_path):
    with run_folder(tmp_path, "run") as folder:
        (folder / "old.csv").write_text("1")
        (folder / "plot.png").write_text("old")
    with pytest.raises(ParameterError, match="already holds the results run/ of an earlier run; give --overwrite"):
        with run_folder(tmp_path, "run"):
            pass
    with run_folder(tmp_path, "run", overwrite=True) as folder:
        assert not (tmp_path / "run" / "new.csv").exists()  # nothing is seen before the run has finished
        (folder / "new.csv").write_text("2")
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == ["new.csv"]  # no file of the old run is left
    with pytest.raises(RuntimeError):
        with run_folder(tmp_path, "run", overwrite=True) as folder:
            (folder / "half.csv").write_text("3")
            raise RuntimeError("the run failed")
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == ["new.csv"]  # the old results stand
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # and no staging folder is left


@pytest.mark.parametrize("place, complaint", [
    ("file", r"is a file \(or a device\), not a folder"), ("/dev/null", "is a device or system folder"),
    ("/proc/results", "is a device or system folder"), ("file/below", "cannot be made"),
])
def test_an_output_place_that_cannot_hold_results_is_refused_before_the_run(tmp_path, place, complaint):
    (tmp_path / "file").write_text("")
    with pytest.raises(ParameterError, match=complaint):
        with run_folder(tmp_path / place, "run"):
            raise AssertionError("the run must not start")


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_an_unwritable_output_place_is_refused(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    with pytest.raises(ParameterError, match="permission denied"):
        with run_folder(locked / "out", "run"):
            raise AssertionError("the run must not start")


def test_a_write_after_an_interrupt_cannot_bring_back_the_discarded_run_folder(tmp_path):
    """Ctrl-C's thread discards the unfinished run folders while the run goes on writing: a write
    that comes after waits (until the process ends) instead of making the folder again."""
    unfinished = run_folder(tmp_path, "run")
    staging = unfinished.__enter__()
    discard_unfinished()
    late = threading.Thread(target=atomic_write, args=(staging / "late.json", "{}"), daemon=True)
    late.start()
    late.join(0.5)
    try:
        assert late.is_alive() and not staging.exists()
    finally:  # this process goes on: the writes are let through again and the run ends unfinished
        io._WRITING.release()
        late.join()
        unfinished.__exit__(RuntimeError, RuntimeError("interrupted"), None)
    assert list(tmp_path.iterdir()) == []
