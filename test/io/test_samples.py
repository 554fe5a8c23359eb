"""The shipped sample bags: regenerating them with bags/regenerate.sh gives the same messages."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from seated_occupant.io.bag_messages import iter_messages
from seated_occupant.io.bag_reader import open_bag

SAMPLES = ["road_class_c_20mps", "random_0p5_20hz", "drive_a_to_c_bumps"]


@pytest.fixture(scope="module")
def regenerated(repo_root: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("regenerated")
    env = dict(os.environ, MAKE_BAG=f"{sys.executable} -m seated_occupant.cli.make_bag",
               MAKE_BAG_ARGS="--compression-level 1")  # the same messages; level 19 only makes them smaller
    subprocess.run(["bash", str(repo_root / "bags" / "regenerate.sh"), str(out)], check=True, env=env,
                   capture_output=True, timeout=300)
    return out


def test_samples_are_small_long_and_compressed(repo_root: Path) -> None:
    from mcap.reader import make_reader

    total = 0
    for name in SAMPLES:
        info = open_bag(repo_root / "bags" / name)
        assert (info.end_ns - info.start_ns) / 1e9 >= 59.9, name
        total += sum(f.stat().st_size for f in info.files)
        total += (repo_root / "bags" / name / "metadata.yaml").stat().st_size
        with open(info.files[0], "rb") as stream:
            summary = make_reader(stream).get_summary()
            assert summary is not None
            assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
    assert total <= 5_000_000


@pytest.mark.parametrize("name", SAMPLES)
def test_regenerating_gives_the_same_messages(repo_root: Path, regenerated: Path, name: str) -> None:
    shipped, again = repo_root / "bags" / name, regenerated / name
    assert list(iter_messages(again)) == list(iter_messages(shipped))
    assert open_bag(again).custom_data == open_bag(shipped).custom_data
