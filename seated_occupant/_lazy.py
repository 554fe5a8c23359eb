"""Lazy re-exports for package ``__init__`` modules (PEP 562 module ``__getattr__``).

A package lists where each public name lives; the module holding it is imported on first use, so that
importing a light module of the package (parameters, records) does not load numba with the kernels.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping


# Any: JSON/YAML-ready values of mixed types
def lazy_exports(package: str, namespace: dict[str, Any], homes: Mapping[str, tuple[str, ...]],
                 ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package`` whose names live in ``homes`` (submodule -> names)."""
    module_of = {name: module for module, names in homes.items() for name in names}

    def __getattr__(name: str) -> Any:  # Any: a lazily imported name can be anything
        module = module_of.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        namespace[name] = value  # later look-ups skip this function
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(module_of))

    return __getattr__, __dir__
