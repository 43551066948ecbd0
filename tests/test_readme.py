"""The README's examples run as printed."""

import re
import shlex
from pathlib import Path

import pytest
from cli.enginelab_cli import README_COMMANDS_CHECKED_HERE, run

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()
PYTHON_BLOCKS = re.findall(r"```python\n(.*?)```", README, re.S)
# (block, command): the commands of one console block run in turn in one folder, as a user types
# them (a later one may read what an earlier one wrote)
COMMANDS = [(index, line) for index, block in enumerate(re.findall(r"```console\n(.*?)```", README, re.S))
            for line in block.splitlines() if line.startswith("enginelab ")]
# those a CLI test runs as printed and checks further are left to it (none of them writes what a
# later command reads)
RUN_HERE = [(block, command) for block, command in COMMANDS if command not in README_COMMANDS_CHECKED_HERE]


@pytest.mark.parametrize("code", PYTHON_BLOCKS)
def test_python_examples_run(code, capsys):
    exec(compile(code, "README.md", "exec"), {})
    assert capsys.readouterr().out.strip()


def test_otto_example_prints_the_book_value(capsys):
    exec(compile(PYTHON_BLOCKS[0], "README.md", "exec"), {})
    assert capsys.readouterr().out.splitlines()[0] == "0.617"


@pytest.fixture(scope="module")
def block_folders(tmp_path_factory):
    return {index: tmp_path_factory.mktemp(f"block{index}") for index, _ in COMMANDS}


@pytest.mark.parametrize("block,command", RUN_HERE, ids=[command for _, command in RUN_HERE])
def test_cli_examples_run(block, command, block_folders):
    done = run(*shlex.split(command)[1:], cwd=block_folders[block])
    assert done.returncode == 0, done.stderr


def test_readme_shows_the_two_setup_commands():
    assert "make demo" in README and "make test" in README
