"""No import cycles in the package: every import of one of its modules by another, at the top, inside a
function or under TYPE_CHECKING, is an edge of one graph, and the graph has no cycle (a layer never
reaches back to the one above it). The same graph holds the layer table: each package imports only the
packages of its row (docs/architecture.md, "which layer may import which"), and none but ``ros/`` and
``cli/`` imports a ROS package."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "seated_occupant"

#: The packages each package's modules may import (besides its own and the base modules), anywhere in a file.
LAYERS: dict[str, set[str]] = {
    "comfort": set(),
    "occupant": set(),  # the model core reads no files: io/occupant_file.py reads occupant files
    "htmlpage": set(),
    "codec": set(),
    "live": {"codec", "comfort", "occupant"},  # codec: live/emission_cdr.py encodes the pipeline's emissions
    "io": {"codec", "comfort", "occupant"},
    "synthetic": {"comfort", "io"},  # io: the bag writer, for synthetic/bag.py only
    "offline": {"codec", "comfort", "htmlpage", "io", "live", "occupant"},
    "analysis": {"codec", "comfort", "htmlpage", "io", "occupant", "offline"},
    "fleet": {"comfort", "htmlpage", "io", "occupant", "offline"},
    "ros": {"codec", "io", "live", "occupant"},
    "cli": {"analysis", "codec", "comfort", "fleet", "io", "live", "occupant", "offline", "ros", "synthetic"},
}
#: The packages that may import a ROS package (rclpy, message packages, rosbag2_py, ament_index_python).
ROS_LAYERS = {"ros", "cli"}
ROS_PACKAGES = {"rclpy", "ament_index_python", "rosidl_runtime_py", "std_msgs", "sensor_msgs", "geometry_msgs",
                "diagnostic_msgs", "rosbag2_py", "builtin_interfaces", "rosgraph_msgs"}


def _modules() -> dict[str, Path]:
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        modules[".".join(parts)] = path
    return modules


def _imports(name: str, path: Path, modules: dict[str, Path], *, outside: bool = False) -> set[str]:
    """The package's modules that ``name`` imports anywhere in its file (``from a.b import c``: ``a.b.c``
    where that is a module, else ``a.b``); with ``outside``, the other imported names instead."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([node.module] if node.module else [])])
            for alias in node.names:
                found.add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base)
    if outside:
        return {module for module in found if not module.startswith("seated_occupant")}
    return {module for module in found if module in modules and module != name}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in sorted(graph[node]):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_package_has_no_import_cycle() -> None:
    modules = _modules()
    graph = {name: _imports(name, path, modules) for name, path in modules.items()}
    assert sum(map(len, graph.values())) > 300  # the graph is read (imports resolve to modules)
    assert _cycles(graph) == []


def test_a_cycle_is_found() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def _layer(module: str) -> str | None:
    """The package of ``module`` (``seated_occupant.io.records``: ``io``); None for a base module."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and (PACKAGE / parts[1]).is_dir() else None


def test_each_package_imports_only_the_packages_of_its_row() -> None:
    modules = _modules()
    assert {_layer(m) for m in modules} - {None} == set(LAYERS)  # every package has a row, every row a package
    crossings = sorted((name, target) for name, path in modules.items() if (layer := _layer(name)) is not None
                       for target in _imports(name, path, modules)
                       if (above := _layer(target)) not in (None, layer) and above not in LAYERS[layer])
    assert crossings == []


def test_only_ros_and_cli_import_a_ros_package() -> None:
    modules = _modules()
    found = sorted((name, top) for name, path in modules.items() if _layer(name) not in ROS_LAYERS
                   for top in {n.split(".")[0] for n in _imports(name, path, modules, outside=True)} & ROS_PACKAGES)
    assert found == []
    assert {"rclpy", "std_srvs"} <= {n.split(".")[0] for n in _imports(
        "seated_occupant.ros.node", modules["seated_occupant.ros.node"], modules, outside=True)}  # the check sees


def test_the_model_core_and_the_live_pipeline_import_no_file_or_bag_module() -> None:
    for layer in ("occupant", "comfort", "live"):
        assert not LAYERS[layer] & {"io", "synthetic", "offline", "analysis", "fleet", "ros", "cli"}, layer
