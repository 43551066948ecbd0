"""The README's Python examples run as printed (its commands: tests/cli/test_cli.py)."""

import re
from pathlib import Path

import pytest

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()
PYTHON_BLOCKS = re.findall(r"```python\n(.*?)```", README, re.S)


@pytest.mark.parametrize("code", PYTHON_BLOCKS)
def test_python_examples_run(code, capsys):
    exec(compile(code, "README.md", "exec"), {})
    assert capsys.readouterr().out.strip()


def test_otto_example_prints_the_book_value(capsys):
    exec(compile(PYTHON_BLOCKS[0], "README.md", "exec"), {})
    assert capsys.readouterr().out.splitlines()[0] == "0.617"


def test_readme_shows_the_two_setup_commands():
    assert "make demo" in README and "make test" in README
