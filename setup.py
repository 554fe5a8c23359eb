"""Build script of the seated_occupant ament_python package (also installable with plain pip)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from setuptools import Command, find_packages, setup
from setuptools.command.develop import develop
from setuptools.command.install import install

PACKAGE = "seated_occupant"
HERE = Path(__file__).resolve().parent
COMPILE_TIMEOUT_S = 1800  # about 2 min of compiling on a loaded 2-core machine; a hang guard, not a budget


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


class CompileKernels(Command):
    """Compile the numba kernels into the installed package's cache (``python -m seated_occupant._precompile``).

    Run by ``install`` (``colcon build``) and ``develop`` (``colcon build --symlink-install``), so that the
    first start of the node loads its kernels instead of compiling them for half a minute. It never fails
    the install: without numba, with a staged install (``--root``: a wheel for pip, a distribution package),
    or when compiling fails, it prints one line and the first start compiles instead.
    """

    description = "compile the numba kernels into the install's cache"
    user_options = [("package-dir=", None, "folder from which the installed seated_occupant is imported")]

    def initialize_options(self) -> None:
        """No folder yet."""
        self.package_dir: str | None = None
        self.staged = False

    def finalize_options(self) -> None:
        """By default the folder ``install`` puts the package in, which is staged under ``--root``."""
        if self.package_dir is None:
            install_command = self.get_finalized_command("install")
            self.package_dir = install_command.install_lib
            self.staged = install_command.root is not None

    def get_outputs(self) -> list[str]:
        """No installed files: the cache is numba's, beside the modules (``install --record`` asks)."""
        return []

    def run(self) -> None:
        """Compile in a child process of this Python with the installed package first on its path."""
        if self.staged:  # the files are not where they will run, and the modules they import may be missing
            print(f"{PACKAGE}: kernels not compiled in a staged install; the node's first start (or "
                  f"occupant_node --warm-up) compiles them")
            return
        where = str(self.package_dir)
        env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}  # the install's own __pycache__
        env["PYTHONPATH"] = os.pathsep.join(p for p in (where, env.get("PYTHONPATH", "")) if p)
        command = [sys.executable, "-m", f"{PACKAGE}._precompile", "--under", where]
        try:
            done = subprocess.run(command, env=env, cwd=where, stdin=subprocess.DEVNULL, capture_output=True,
                                  text=True, timeout=COMPILE_TIMEOUT_S, check=False)
        except (OSError, subprocess.SubprocessError) as error:
            print(f"{PACKAGE}: kernels not compiled at install ({error}); the node's first start compiles them")
            return
        lines = (done.stdout + done.stderr).strip().splitlines()
        if done.returncode != 0 or not lines:
            last = lines[-1] if lines else f"exit {done.returncode}"
            print(f"{PACKAGE}: kernels not compiled at install ({last}); the node's first start compiles them")
            return
        print(lines[-1])


class InstallAndCompile(install):
    """``install``, then :class:`CompileKernels` (the last sub-command: every file is in place)."""

    sub_commands = [*install.sub_commands, ("compile_kernels", None)]


class DevelopAndCompile(develop):
    """``develop``, then :class:`CompileKernels` on the development folder (not on ``--uninstall``)."""

    def run(self) -> None:
        """Develop, then compile."""
        super().run()
        if not self.uninstall:
            compile_kernels = self.reinitialize_command("compile_kernels")
            compile_kernels.package_dir = self.egg_path
            self.run_command("compile_kernels")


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
    cmdclass={"compile_kernels": CompileKernels, "install": InstallAndCompile, "develop": DevelopAndCompile},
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
            f"exposure = {PACKAGE}.cli.exposure:main",
        ],
    },
)
