"""Every command-line parser refuses abbreviated options (``--max-iter``, say).

A script that abbreviates would break the day an option with the same start is added.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from wolfhunt_ros.tools import sim

REPO = Path(__file__).resolve().parents[2]
SOURCES = sorted(path for folder in ("src", "scripts", "examples")
                 for path in (REPO / folder).rglob("*.py"))


def parser_calls(path: Path) -> list[tuple[int, bool]]:
    """Each ArgumentParser(...) or add_parser(...) call: its line, and allow_abbrev=False."""
    calls = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute | ast.Name):
            name = node.func.attr if isinstance(node.func, ast.Attribute) else node.func.id
            if name in ("ArgumentParser", "add_parser"):
                refused = any(k.arg == "allow_abbrev" and isinstance(k.value, ast.Constant)
                              and k.value.value is False for k in node.keywords)
                calls.append((node.lineno, refused))
    return calls


def test_the_check_sees_parsers():
    calls = [c for path in SOURCES for c in parser_calls(path)]
    assert len(calls) >= 15  # the tools, the benchmarks, the example world


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(REPO)))
def test_every_parser_refuses_abbreviations(path):
    lines = [line for line, refused in parser_calls(path) if not refused]
    assert not lines, f"{path.relative_to(REPO)}: lines {lines} lack allow_abbrev=False"


def test_an_abbreviated_option_is_refused_with_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        sim.main(["--max-iter", "3"])
    assert exc.value.code == 2
    assert "unrecognized arguments: --max-iter" in capsys.readouterr().err
