"""Shipped occupants by name: one loader, so the node, process, comfort, fleet and analyze all accept a name."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from seated_occupant.errors import ConfigFileError, ParameterError
from seated_occupant.io.occupant_file import load_occupant
from seated_occupant.occupant.shipped import SHIPPED_OCCUPANTS, resolve_occupant_file, shipped_occupant_file

CONFIG = Path(__file__).resolve().parents[2] / "config"


@pytest.mark.parametrize("name", ["bae_kang_2018", "iso5982_mean"])
def test_each_shipped_name_is_its_config_file(name: str) -> None:
    file = shipped_occupant_file(name)
    assert file.read_bytes() == (CONFIG / f"occupant_{name}.yaml").read_bytes()
    assert load_occupant(name) == load_occupant(file) and load_occupant(name).name == name
    assert resolve_occupant_file(name) == file


def test_the_default_is_the_papers_subject() -> None:
    assert resolve_occupant_file(None) == resolve_occupant_file("") == shipped_occupant_file("bae_kang_2018")
    assert list(SHIPPED_OCCUPANTS)[0] == "bae_kang_2018"


@pytest.mark.parametrize(("given", "fragments"), [
    ("iso5982_mea", ["'iso5982_mea'", "no such file", "bae_kang_2018, iso5982_mean", "did you mean 'iso5982_mean'"]),
    ("nobody.yaml", ["'nobody.yaml'", "no such file", "bae_kang_2018, iso5982_mean"]),
])
def test_an_unknown_name_lists_the_shipped_ones(given: str, fragments: list[str]) -> None:
    with pytest.raises(ConfigFileError) as info:
        load_occupant(given)
    assert all(f in str(info.value) for f in fragments), str(info.value)


def test_a_folder_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ConfigFileError, match="a folder"):
        resolve_occupant_file(tmp_path)


def test_a_local_file_named_like_a_shipped_occupant_is_reached_as_a_path(tmp_path: Path,
                                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    mine = tmp_path / "iso5982_mean"
    shutil.copy(CONFIG / "occupant_bae_kang_2018.yaml", mine)
    monkeypatch.chdir(tmp_path)
    assert load_occupant("iso5982_mean").name == "iso5982_mean"  # the name means the shipped occupant
    assert load_occupant("./iso5982_mean").name == "bae_kang_2018"  # a path means the file


def test_every_caller_takes_a_name() -> None:
    # The node's occupant_file parameter (loaded for the live pipeline, which reads no files), process's and
    # comfort's settings, and the provenance they write all go through the one loader.
    from seated_occupant.analysis.bag_process import live_settings, occupant_provenance
    from seated_occupant.analysis.provenance import load_analysis_occupant
    from seated_occupant.io.occupant_file import load_model
    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.live.pipeline import LivePipeline

    model = load_model(LiveSettings(occupant_file="iso5982_mean").occupant_file)
    assert LivePipeline(LiveSettings(occupant_file="iso5982_mean"), model=model).model is model
    assert model.params.name == "iso5982_mean"
    with pytest.raises(ParameterError, match="'iso5982_mean': the live pipeline reads no files"):
        LivePipeline(LiveSettings(occupant_file="iso5982_mean"))
    settings = live_settings(occupant_file="iso5982_mean")
    assert Path(settings.occupant_file) == shipped_occupant_file("iso5982_mean").resolve()
    provenance = occupant_provenance(LiveSettings(occupant_file="iso5982_mean"))
    assert provenance["name"] == "iso5982_mean" and provenance["file"] == settings.occupant_file
    assert load_analysis_occupant("iso5982_mean").params.name == "iso5982_mean"
    with pytest.raises(ConfigFileError, match="bae_kang_2018, iso5982_mean"):
        live_settings(occupant_file="nobody")
