"""Build script of the seated_occupant ament_python package (also installable with plain pip)."""

from __future__ import annotations

import os
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "seated_occupant"
HERE = Path(__file__).resolve().parent


def _share_tree(directory: str) -> list[tuple[str, list[str]]]:
    """data_files entries installing every file under ``directory`` to share/PACKAGE/, keeping sub-folders.

    A rosbag2 recording is a folder (metadata.yaml plus .mcap files), so bags/ must install recursively.
    Paths are relative: setuptools refuses absolute data_files sources.
    """
    entries: list[tuple[str, list[str]]] = []
    for root, dirs, files in os.walk(HERE / directory):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d != "__pycache__")
        rel_root = Path(root).relative_to(HERE)
        sources = sorted(str(rel_root / f) for f in files if not f.startswith("."))
        if sources:
            entries.append((f"share/{PACKAGE}/{rel_root.as_posix()}", sources))
    return entries


setup(
    name=PACKAGE,
    version="0.1.0",
    # Only seated_occupant itself: tools/, benchmarks/ and test/ are not installed as top-level packages.
    packages=find_packages(include=[PACKAGE, f"{PACKAGE}.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        *_share_tree("config"),
        *_share_tree("bags"),
    ],
    # htmlpage: its own scripts and styles, and the vendored uPlot (tools/vendor_uplot.sh) with its licence
    # and checksums, inlined into every HTML report; package data, so pip and colcon install them alike.
    package_data={PACKAGE: ["py.typed", "htmlpage/assets/*", "htmlpage/vendor/*"]},
    install_requires=["setuptools", "numpy>=1.24", "scipy>=1.10", "numba>=0.58", "pyyaml>=6", "ruamel.yaml>=0.17",
                      "matplotlib>=3.6",
                      # bag tools: message definitions, type hashes and reading (rosbags), MCAP reading
                      # (mcap), chunk compression (zstandard); mcap-ros2-support carries the rosdep key
                      # that installs mcap and zstandard (package.xml)
                      "rosbags>=0.10", "mcap>=1.1", "zstandard>=0.21", "mcap-ros2-support>=0.5"],
    extras_require={
        # ruff and mypy are pinned: test/test_style.py runs them, and a new release must not break CI.
        # roadprofile is an independent reference in the road tests. playwright drives the system's Chromium
        # (never its own download) in the HTML report tests; pinned, as a new driver may not fit that browser.
        "test": ["pytest", "sympy", "ruff==0.17.5", "mypy==2.4.1", "roadprofile>=1.0", "playwright==1.66.0"],
        # Fleet processing on Dask (the `fleet` command): distributed engine and the Parquet table.
        "fleet": ["dask>=2024.1", "distributed>=2024.1", "pyarrow>=14"],
    },
    zip_safe=False,
    maintainer="seated_occupant maintainers",
    maintainer_email="maintainers@seated-occupant.invalid",
    description="Live ride-comfort estimation with a nonlinear 5-DOF seated-human model.",
    license="Apache-2.0",
    python_requires=">=3.10",
    entry_points={
        "console_scripts": [
            f"model_report = {PACKAGE}.cli.model_report:main",
            f"comfort = {PACKAGE}.cli.comfort:main",
            f"analyze = {PACKAGE}.cli.analyze:main",
            f"make_bag = {PACKAGE}.cli.make_bag:main",
            f"bag_info = {PACKAGE}.cli.bag_info:main",
            f"occupant_node = {PACKAGE}.cli.occupant_node:main",
            f"replay = {PACKAGE}.cli.replay:main",
            f"process = {PACKAGE}.cli.process:main",
            f"fleet = {PACKAGE}.cli.fleet:main",
        ],
    },
)
