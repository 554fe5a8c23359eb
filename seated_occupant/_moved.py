"""Import paths that moved: the old name imports the module at its new home (the same module object).

A package that moved a module away registers ``{old name: new name}`` here from its ``__init__``; importing
the old name then gives the module at the new one, so scripts and configuration (a fleet processor named
``module:function``) written against the old path keep running. The old files themselves are gone, so
that history and concurrent edits follow the move. CHANGELOG.md lists every move ("moved import paths").

``io/__init__.py`` registers the test-data modules that went to :mod:`seated_occupant.synthetic`
(``io.signals``, ``io.roads``, ``io.synthetic_sensors``, ``io.synthetic_bag``) and ``io.bag_sth`` (now
``analysis.bag_sth``); test/test_moved.py imports each old name.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence
    from importlib.machinery import ModuleSpec
    from types import ModuleType

__all__ = ["register_moved"]

_MOVED: dict[str, str] = {}


class _Alias(importlib.abc.Loader):
    """Loads an old name as the module at its new home."""

    def __init__(self, new_name: str) -> None:
        self.new_name = new_name

    def create_module(self, spec: ModuleSpec) -> ModuleType:
        return importlib.import_module(self.new_name)

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the module at the new home is imported already."""


class _MovedFinder(importlib.abc.MetaPathFinder):
    """Finds the registered old names, after every other finder (a real module of that name wins)."""

    def find_spec(self, fullname: str, path: Sequence[str] | None,
                  target: ModuleType | None = None) -> ModuleSpec | None:
        new_name = _MOVED.get(fullname)
        return None if new_name is None else importlib.util.spec_from_loader(fullname, _Alias(new_name))


def register_moved(moves: Mapping[str, str]) -> None:
    """Let each old module name of ``moves`` import the module at its new name."""
    _MOVED.update(moves)
    if not any(isinstance(finder, _MovedFinder) for finder in sys.meta_path):
        sys.meta_path.append(_MovedFinder())
