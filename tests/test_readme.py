"""The README's examples run as printed."""

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()
PYTHON_BLOCKS = re.findall(r"```python\n(.*?)```", README, re.S)
COMMANDS = [line for block in re.findall(r"```console\n(.*?)```", README, re.S)
            for line in block.splitlines() if line.startswith("enginelab ")]


@pytest.mark.parametrize("code", PYTHON_BLOCKS)
def test_python_examples_run(code, capsys):
    exec(compile(code, "README.md", "exec"), {})
    assert capsys.readouterr().out.strip()


def test_otto_example_prints_the_book_value(capsys):
    exec(compile(PYTHON_BLOCKS[0], "README.md", "exec"), {})
    assert capsys.readouterr().out.splitlines()[0] == "0.617"


@pytest.mark.parametrize("command", COMMANDS)
def test_cli_examples_run(command, tmp_path):
    args = shlex.split(command)[1:]
    done = subprocess.run([sys.executable, "-m", "enginelab", *args], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr


def test_readme_shows_the_two_setup_commands():
    assert "make demo" in README and "make test" in README
