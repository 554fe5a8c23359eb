"""Fixtures of the htmlpage tests: the demo pages module (synthetic data at the real reports' sizes).

In pytest's importlib mode a test module cannot import a sibling by name, so the module is loaded by path
(as benchmarks/bench_html.py loads it) and handed out by the `demo` fixture. The browser fixtures come
from harness.py, which test/conftest.py registers for every folder.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from types import ModuleType


def _load(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, Path(__file__).with_name(f"{name}.py"))
    assert spec is not None and spec.loader is not None
    module = sys.modules[name] = importlib.util.module_from_spec(spec)  # dataclasses look it up there
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def demo() -> ModuleType:
    """test/htmlpage/demo_pages.py: recording, fleet and exposure pages from synthetic data."""
    return sys.modules.get("demo_pages") or _load("demo_pages")
