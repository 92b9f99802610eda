"""The code stays in pieces a reader can hold: no module under src/ or tests/ over 400 lines, no
function under src/ over 80 (``LONG_FUNCTIONS_ALLOWED`` would name an exception; there is none)."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
LONG_FUNCTIONS_ALLOWED: set[tuple[str, str]] = set()


def test_no_module_is_over_400_lines():
    files = [*SRC.rglob("*.py"), *(ROOT / "tests").glob("*.py")]
    long = {str(p.relative_to(ROOT)): n for p in files if (n := len(p.read_text().splitlines())) > 400}
    assert long == {}


def test_no_function_is_over_80_lines():
    long = set()
    for path in SRC.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if (
                isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
                and node.end_lineno - node.lineno >= 80
            ):
                long.add((str(path.relative_to(SRC)), node.name))
    assert long == LONG_FUNCTIONS_ALLOWED
