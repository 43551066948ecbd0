"""Files as enginelab writes and reads them: atomic, with the user's permissions; strict YAML."""

import os
import stat

import pytest
import yaml

from enginelab.io import atomic_write, load_yaml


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
