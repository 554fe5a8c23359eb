"""Light imports stay light: parameters, records, limits and each command's --help load no numba.

numba takes seconds to import (and compiles on first use); a node that only reads occupant files, a bag
tool that only reads CSV, and ``--help`` must not pay for it. Each check runs in a fresh interpreter.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

LIGHT_MODULES = [
    "seated_occupant",
    "seated_occupant.errors",
    "seated_occupant.limits",
    "seated_occupant._checks",
    "seated_occupant.occupant",
    "seated_occupant.occupant.parameters",
    "seated_occupant.comfort",
    "seated_occupant.comfort.axes",
    "seated_occupant.comfort.resample",
    "seated_occupant.io",
    "seated_occupant.io.records",
    "seated_occupant.io.yaml12",
    "seated_occupant.io.occupant_file",
    "seated_occupant.synthetic",
    "seated_occupant.cli.comfort",
    "seated_occupant.cli.model_report",
]
COMMANDS = ["comfort", "model_report", "exposure"]


def _run(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)


def test_light_modules_do_not_import_numba() -> None:
    code = "import importlib, sys\n"
    code += "".join(f"importlib.import_module({name!r})\n" for name in LIGHT_MODULES)
    code += "from seated_occupant.io.occupant_file import load_occupant\n"
    code += "from seated_occupant.occupant.parameters import default_occupant_file\n"
    code += "load_occupant(default_occupant_file())\n"
    code += "heavy = sorted(m for m in ('numba', 'scipy', 'matplotlib') if m in sys.modules)\n"
    code += "assert 'numba' not in heavy, heavy\nprint(heavy)\n"
    result = _run(code)
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize("command", COMMANDS)
def test_help_does_not_import_numba(command: str) -> None:
    code = (f"import sys\nfrom seated_occupant.cli import {command}\n"
            f"try:\n    {command}.main(['--help'])\nexcept SystemExit as stop:\n    assert stop.code == 0\n"
            "assert 'numba' not in sys.modules and 'numpy' not in sys.modules, sorted(sys.modules)\n")
    result = _run(code)
    assert result.returncode == 0, result.stderr
    assert "usage:" in result.stdout


def test_the_lazy_package_names_still_resolve() -> None:
    code = ("import seated_occupant.occupant as o, seated_occupant.comfort as c\n"
            "assert sorted(o.__all__) == o.__all__ and all(getattr(o, n) for n in o.__all__)\n"
            "assert all(getattr(c, n) for n in c.__all__)\n"
            "try:\n    o.no_such_name\nexcept AttributeError as e:\n    assert 'no_such_name' in str(e)\n"
            "else:\n    raise SystemExit('no AttributeError')\n")
    result = _run(code)
    assert result.returncode == 0, result.stderr


def test_lazy_tables_list_every_public_name_once() -> None:
    from seated_occupant import comfort, occupant

    for package in (comfort, occupant):
        names = [name for names in package._HOMES.values() for name in names]
        assert sorted(names) == package.__all__  # the literal list and the table agree, each name once
