"""The htmlpage layer stays small and below the others: numpy and the standard library only (no rclpy, numba,
scipy or matplotlib, checked in a fresh interpreter), no import of the package's other layers, no module
over 450 lines."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import seated_occupant.htmlpage

PACKAGE = Path(seated_occupant.htmlpage.__file__).parent
# What the layer may use of the package: its own modules, the errors and the argument checks.
ALLOWED = ("seated_occupant.htmlpage", "seated_occupant.errors", "seated_occupant._checks", "seated_occupant.limits")


def test_htmlpage_loads_no_heavy_or_ros_module() -> None:
    code = ("import sys\nfrom seated_occupant.htmlpage import *\n"
            "plot = time_history('t', [0.0, 1.0], [Band('z', [0.0, 1.0], [1.0, 2.0])], Axis('a', 'm/s^2'))\n"
            "table = Table(['a', 'b'], [Row([Value(1.0, 'a.b'), Verdict(Tone.GOOD, 'ok')], status='ok')],\n"
            "              interactive=True)\n"
            "Page('p', [Section('s', [table, plot, Provenance({'x': 1})])]).render()\n"
            "print(sorted(m for m in ('rclpy', 'numba', 'scipy', 'matplotlib', 'playwright') if m in sys.modules))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


def _imports(path: Path) -> list[str]:
    names = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.append(node.module)
        elif isinstance(node, ast.Import):
            names.extend(alias.name for alias in node.names)
    return names


def test_htmlpage_imports_no_other_layer_of_the_package() -> None:
    for module in sorted(PACKAGE.glob("*.py")):
        above = [n for n in _imports(module) if n.startswith("seated_occupant") and not n.startswith(ALLOWED)
                 and n != "seated_occupant"]
        assert above == [], f"{module.name} imports {above}"


def test_no_module_is_over_450_lines() -> None:
    sizes = {m.name: len(m.read_text(encoding="utf-8").splitlines()) for m in PACKAGE.glob("*.py")}
    assert max(sizes.values()) <= 450, sizes
