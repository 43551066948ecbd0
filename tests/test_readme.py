"""The README's Python examples run and print what their comments say (its commands:
tests/cli/test_readme_commands.py)."""

import ast
import re
from pathlib import Path

import pytest

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()
PYTHON_BLOCKS = re.findall(r"```python\n(.*?)```", README, re.S)
NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


def expected_prints(code: str) -> list[str | None]:
    """For each top-level ``print`` of a block, the comment that says what it prints (on its own
    lines, or on the line after it), up to a ": " that begins the prose; None where there is none."""
    lines = code.splitlines()
    expected = []
    for node in ast.parse(code).body:
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Call) and getattr(node.value.func, "id", "") == \
                "print":
            own = [line.partition("#")[2] for line in lines[node.lineno - 1:node.end_lineno] if "#" in line]
            after = lines[node.end_lineno].strip() if node.end_lineno < len(lines) else ""
            comment = own[-1] if own else after[1:] if after.startswith("#") else None
            expected.append(None if comment is None else re.split(r": (?=[a-z])", comment.strip())[0])
    return expected


def _numbers(text: str) -> list[float]:
    return [float(n) for n in NUMBER.findall(text)]


def _in_order(wanted: list[float], printed: list[float]) -> bool:
    found = iter(printed)
    return all(any(abs(value - number) <= 1e-12 * max(1.0, abs(value)) for number in found) for value in wanted)


@pytest.mark.parametrize("code", PYTHON_BLOCKS)
def test_python_examples_print_what_their_comments_say(code, capsys):
    exec(compile(code, "README.md", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    expected = expected_prints(code)
    assert len(printed) == len(expected)
    assert any(expected), "a block says what it prints"
    for line, comment in zip(printed, expected):
        if comment is not None:
            assert _in_order(_numbers(comment), _numbers(line)), (comment, line)


def test_the_comment_reader_pairs_prints_with_their_comments():
    code = "x = 1\nprint(x)  # 1: one\nprint(2)\nprint(3,\n      4)\n# 3 4\nprint(5)  # (5, 6): a pair\n"
    assert expected_prints(code) == ["1", None, "3 4", "(5, 6)"]
    assert _in_order([3.0, 4.0], [2.0, 3.0, 1.0, 4.0]) and not _in_order([4.0, 3.0], [3.0, 4.0])


def test_readme_shows_the_two_setup_commands():
    assert "make demo" in README and "make test" in README
