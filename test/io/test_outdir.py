"""Output folders: replaced only when empty or made by this package; refused otherwise without force."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

from seated_occupant.errors import OutputFolderError
from seated_occupant.io.outdir import MARKER_NAME, OutputFolder, check_output_folder, is_package_output

if TYPE_CHECKING:
    from pathlib import Path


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


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_forced_merge_never_replaces_a_file_of_the_user_and_says_so_before_the_work(tmp_path: Path) -> None:
    target = tmp_path / "mine"
    target.mkdir()
    (target / "result.txt").write_text("my own result")
    before = _files(target)
    with pytest.raises(OutputFolderError, match=r"result\.txt.*file it did not make"):
        check_output_folder(target, force=True, names=("result.txt",))  # before any work
    with pytest.raises(OutputFolderError, match=r"result\.txt.*file it did not make"):
        _write(target, "one", force=True)  # a tool that names nothing up front: still before anything moves
    assert _files(target) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


def test_files_added_to_a_users_folder_are_known_as_ours_while_they_hold_our_bytes(tmp_path: Path) -> None:
    from seated_occupant.io.outdir import ADDED_NAME

    target = tmp_path / "mine"
    target.mkdir()
    (target / "thesis.tex").write_text("precious")
    with OutputFolder(target, tool="test", version="0", force=True) as tmp:
        (tmp / "result.txt").write_text("one")
        (tmp / "plot.png").write_text("png")
    assert (target / ADDED_NAME).is_file() and not is_package_output(target)
    _write(target, "two", force=True)  # ours (unchanged since): replaced; plot.png not written again: removed
    assert (target / "result.txt").read_text() == "two" and not (target / "plot.png").exists()
    (target / "result.txt").write_text("edited by the user")  # now it is theirs
    with pytest.raises(OutputFolderError, match=r"result\.txt.*did not make"):
        _write(target, "three", force=True)
    assert (target / "result.txt").read_text() == "edited by the user"
    assert (target / "thesis.tex").read_text() == "precious"


def test_a_users_file_named_like_the_list_is_theirs(tmp_path: Path) -> None:
    from seated_occupant.io.outdir import ADDED_NAME

    target = tmp_path / "mine"
    target.mkdir()
    (target / ADDED_NAME).write_text("not ours")
    with pytest.raises(OutputFolderError, match=ADDED_NAME):
        check_output_folder(target, force=True, names=("result.txt",))
    assert (target / ADDED_NAME).read_text() == "not ours"


@pytest.mark.parametrize("inside", ["file/out", "file/a/b"])
def test_a_path_inside_a_file_is_refused_naming_the_file(tmp_path: Path, inside: str) -> None:
    (tmp_path / "file").write_text("keep")
    with pytest.raises(OutputFolderError, match=r"'.*file' is a file, not a folder"):
        check_output_folder(tmp_path / inside, force=True)
    assert (tmp_path / "file").read_text() == "keep"


def test_a_failed_run_leaves_no_folder_it_created(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError):
        with OutputFolder(tmp_path / "a" / "b" / "out", tool="test", version="0") as tmp:
            (tmp / "result.txt").write_text("half")
            raise RuntimeError("the work failed")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("existing", ["none", "empty"])
def test_a_collection_a_failed_run_created_or_marked_is_undone(tmp_path: Path, existing: str) -> None:
    from seated_occupant.io.outdir import OutputCollection

    target = tmp_path / "a" / "out"
    if existing == "empty":
        target.mkdir(parents=True)
    with pytest.raises(KeyboardInterrupt):
        with OutputCollection(target, tool="test", version="0") as out:
            assert is_package_output(out.target)
            raise KeyboardInterrupt
    assert (list(tmp_path.iterdir()) == []) if existing == "none" else (list(target.iterdir()) == [])


def test_a_collection_writes_beside_the_users_files_and_never_over_them(tmp_path: Path) -> None:
    from seated_occupant.io.outdir import OutputCollection

    target = tmp_path / "mine"
    target.mkdir()
    (target / "notes.txt").write_text("mine")
    with pytest.raises(OutputFolderError, match="did not make"):
        OutputCollection(target, tool="test", version="0", names=("summary.txt",))
    with OutputCollection(target, tool="test", version="0", force=True, names=("summary.txt",)) as out:
        out.write({"summary.txt": b"one"})
    with OutputCollection(target, tool="test", version="0", force=True, names=("summary.txt",)) as out:
        out.write({"summary.txt": b"two"})  # ours, unchanged: replaced
    assert (target / "summary.txt").read_bytes() == b"two" and (target / "notes.txt").read_text() == "mine"
    (target / "summary.txt").unlink()
    (target / "summary.txt").mkdir()
    with pytest.raises(OutputFolderError, match=r"summary\.txt.*folder it did not make"):
        OutputCollection(target, tool="test", version="0", force=True, names=("summary.txt",))


def test_sigterm_while_writing_leaves_the_target_as_it_was(tmp_path: Path) -> None:
    import os
    import signal

    target = tmp_path / "a" / "out"
    previous = signal.signal(signal.SIGTERM, signal.SIG_DFL)  # as in a fresh process (another test may set one)
    try:
        with pytest.raises(KeyboardInterrupt, match="SIGTERM"):
            with OutputFolder(target, tool="test", version="0") as tmp:
                (tmp / "result.txt").write_text("half")
                os.kill(os.getpid(), signal.SIGTERM)
        assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert list(tmp_path.iterdir()) == []


def test_an_output_folder_takes_the_users_umask(tmp_path: Path) -> None:
    import os

    previous = os.umask(0o022)
    try:
        with OutputFolder(tmp_path / "out", tool="test", version="0") as tmp:
            (tmp / "report.json").write_text("{}")
    finally:
        os.umask(previous)
    assert (tmp_path / "out").stat().st_mode & 0o777 == 0o755
