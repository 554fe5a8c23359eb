"""The shipped sample bags: regenerating them with bags/regenerate.sh gives the same messages."""

from __future__ import annotations

import os
import subprocess
import sys
from typing import TYPE_CHECKING, Any

import numpy as np
import pytest

from seated_occupant.io.bag_messages import iter_messages
from seated_occupant.io.bag_reader import open_bag

if TYPE_CHECKING:
    from collections.abc import Iterator
    from pathlib import Path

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


def _fields(message: Any, prefix: str = "") -> Iterator[tuple[str, Any]]:
    """(dotted path, value) of every leaf field of a deserialised rosbags message."""
    for name in message.__dataclass_fields__:
        value = getattr(message, name)
        if hasattr(value, "__dataclass_fields__"):
            yield from _fields(value, f"{prefix}{name}.")
        else:
            yield f"{prefix}{name}", value


def _columns(bag: Path) -> tuple[list[tuple[str, str, int]], dict[str, list[Any]], dict[str, list[np.ndarray]]]:
    """A bag's (topic, type, log time) per message, its non-float fields and its float fields per topic.field."""
    from seated_occupant.codec.cdr import typestore

    store = typestore()
    heads: list[tuple[str, str, int]] = []
    exact: dict[str, list[Any]] = {}
    floats: dict[str, list[np.ndarray]] = {}
    for message in iter_messages(bag):
        heads.append((message.topic, message.msgtype, message.log_time_ns))
        for key, value in _fields(store.deserialize_cdr(message.data, message.msgtype)):
            array = np.asarray(value)
            where = floats if array.dtype.kind == "f" else exact
            where.setdefault(f"{message.topic}:{key}", []).append(array if where is floats else value)
    return heads, exact, floats


@pytest.mark.parametrize("name", SAMPLES)
def test_regenerating_gives_the_same_messages(repo_root: Path, regenerated: Path, name: str) -> None:
    """Message for message: the same topics, types, log times, strings and integers, and every float field
    within 1e-9 of that field's largest magnitude in the bag. Bit-identical floats hold on one installation
    (test_make_bag's seed test); across numpy and scipy releases the road generator's last bits may round
    differently (seen: 6e-12 m/s^2 in a ground-truth acceleration of 1 m/s^2 r.m.s.)."""
    shipped, again = repo_root / "bags" / name, regenerated / name
    new_heads, new_exact, new_floats = _columns(again)
    old_heads, old_exact, old_floats = _columns(shipped)
    assert new_heads == old_heads
    assert new_exact == old_exact
    assert new_floats.keys() == old_floats.keys()
    for key, values in new_floats.items():
        a, b = np.concatenate([v.ravel() for v in values]), np.concatenate([v.ravel() for v in old_floats[key]])
        assert a.shape == b.shape, key
        scale = max(float(np.abs(b).max(initial=0.0)), 1e-300)
        assert np.abs(a - b).max(initial=0.0) <= 1e-9 * scale, (key, float(np.abs(a - b).max()), scale)
    assert open_bag(again).custom_data == open_bag(shipped).custom_data
