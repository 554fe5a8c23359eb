"""Output folders: replaced only when empty or made by this package; refused otherwise without force."""

from __future__ import annotations

from pathlib import Path

import pytest

from seated_occupant.errors import OutputFolderError
from seated_occupant.io.outdir import MARKER_NAME, OutputFolder, check_output_folder, is_package_output


def _write(target: Path, content: str, *, force: bool = False) -> None:
    with OutputFolder(target, tool="test", version="0", force=force) as tmp:
        (tmp / "result.txt").write_text(content)


def test_new_folder_gets_the_files_and_the_marker(tmp_path: Path) -> None:
    target = tmp_path / "a" / "out"
    _write(target, "one")
    assert (target / "result.txt").read_text() == "one" and is_package_output(target)
    assert sorted(p.name for p in target.parent.iterdir()) == ["out"]  # no temporary folder left


def test_own_folder_is_replaced_whole(tmp_path: Path) -> None:
    target = tmp_path / "out"
    _write(target, "one")
    (target / "stale.png").write_text("old")
    _write(target, "two")
    assert sorted(p.name for p in target.iterdir()) == [MARKER_NAME, "result.txt"]
    assert (target / "result.txt").read_text() == "two"


def test_empty_folder_is_used(tmp_path: Path) -> None:
    (tmp_path / "out").mkdir()
    _write(tmp_path / "out", "one")
    assert is_package_output(tmp_path / "out")


def test_foreign_folder_is_refused_and_kept_unless_forced(tmp_path: Path) -> None:
    target = tmp_path / "mine"
    target.mkdir()
    (target / "thesis.tex").write_text("precious")
    with pytest.raises(OutputFolderError, match=r"did not make.*--force"):
        _write(target, "one")
    assert (target / "thesis.tex").read_text() == "precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]
    _write(target, "one", force=True)
    # Forced: the new files are added, the user's own stay and the folder does not become ours.
    assert (target / "thesis.tex").read_text() == "precious" and not is_package_output(target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


def test_a_file_is_never_replaced(tmp_path: Path) -> None:
    target = tmp_path / "file"
    target.write_text("keep")
    with pytest.raises(OutputFolderError, match="not a folder"):
        check_output_folder(target, force=True)
    assert target.read_text() == "keep"


def test_failure_inside_leaves_the_old_output(tmp_path: Path) -> None:
    target = tmp_path / "out"
    _write(target, "one")
    with pytest.raises(KeyboardInterrupt):
        with OutputFolder(target, tool="test", version="0") as tmp:
            (tmp / "result.txt").write_text("half")
            raise KeyboardInterrupt
    assert (target / "result.txt").read_text() == "one"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


@pytest.mark.parametrize(("existing", "force", "allowed"), [
    ("none", False, True), ("empty", False, True), ("own", False, False), ("own", True, True),
    ("foreign", False, False), ("foreign", True, True),
])
def test_own_output_needs_force_when_the_tool_asks(tmp_path: Path, existing: str, force: bool,
                                                    allowed: bool) -> None:
    from seated_occupant.errors import OutputExistsError

    target = tmp_path / "out"
    if existing == "empty":
        target.mkdir()
    elif existing == "own":
        _write(target, "one")
    elif existing == "foreign":
        target.mkdir()
        (target / "thesis.tex").write_text("precious")
    if allowed:
        assert check_output_folder(target, force=force, own_needs_force=True) == target
        return
    error = OutputExistsError if existing == "own" else OutputFolderError
    with pytest.raises(error, match=r"(earlier output \(made by test\)|did not make).*--force"):
        OutputFolder(target, tool="test", version="0", force=force, own_needs_force=True)
    # Without the option the package's own output is replaced as before.
    assert existing != "own" or check_output_folder(target) == target


def test_forced_merge_refuses_to_replace_a_folder_of_the_user_before_anything_moves(tmp_path: Path) -> None:
    target = tmp_path / "mine"
    (target / "figures").mkdir(parents=True)
    (target / "figures" / "fig1.pdf").write_text("precious")
    with pytest.raises(OutputFolderError, match=r"figures.*folder it did not make"):
        with OutputFolder(target, tool="test", version="0", force=True) as tmp:
            (tmp / "result.txt").write_text("one")
            (tmp / "figures").mkdir()
            (tmp / "figures" / "a.png").write_text("png")
    assert sorted(p.name for p in target.iterdir()) == ["figures"], "result.txt was not moved in either"
    assert sorted(p.name for p in (target / "figures").iterdir()) == ["fig1.pdf"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]
