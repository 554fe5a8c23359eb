"""Hidden staging folders beside an output, named after the process that made them, their cleanup, and the
one atomic swap that puts a finished output in place.

A writer builds its output in ``.NAME.KIND-PID@HOST-TOKEN`` beside the target ``NAME`` (same file system,
so the final rename is atomic) and removes it when it fails. A process killed outright (SIGKILL, power
loss) cannot remove it; the next :func:`staging_folder` for the same target removes every staging
folder of that target whose process is gone: made on this host (the name says which) by a PID that is
no longer running (or a zombie). Folders of a live process, or of another host sharing the storage,
are left alone.

    tmp = staging_folder(parent, "road_bag", note=print)   # .road_bag.partial-4242@car-pc-1f2e3d4c
    ...                                                    # write the output into tmp
    swap_in(tmp, parent / "road_bag")                      # the old output (if any) replaced whole

:func:`swap_in` moves an existing target aside under a staging name of kind ``replaced`` (so that a process
killed between the two renames leaves nothing a later run cannot clean up), renames the new output in,
puts the old one back if that fails, and removes the old one; SIGINT and SIGTERM wait until both renames
are done, so there is never a moment without the old or the new output. The caller decides beforehand
whether the target may be replaced (its own output rule).
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
import shutil
import signal
import socket
import threading
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator

__all__ = ["StaleFolder", "pid_alive", "remove_stale", "signals_deferred", "staging_folder", "staging_prefix",
           "swap_in"]


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", socket.gethostname())[:64] or "host"


def staging_prefix(name: str, kind: str = "partial") -> str:
    """The name of this process's staging folders for target ``name``, before their random token."""
    return f".{name}.{kind}-{os.getpid()}@{_host()}-"


class StaleFolder(NamedTuple):
    """A staging folder left by a process that is gone: its path, that process and its size in bytes."""

    path: Path
    pid: int
    size_bytes: int


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` runs on this host (a zombie, dead but not yet reaped, does not)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    except OSError:
        return False
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return True  # no procfs: the signal test is all there is
    return stat.rpartition(")")[2].split()[:1] != ["Z"]


def _size(folder: Path) -> int:
    total = 0
    for root, _, files in os.walk(folder):
        for file in files:
            try:
                total += os.lstat(os.path.join(root, file)).st_size
            except OSError:
                pass
    return total


def remove_stale(parent: Path, name: str, kinds: tuple[str, ...] = ("partial",)) -> tuple[StaleFolder, ...]:
    """Remove the staging folders of target ``name`` in ``parent`` whose process is gone; returns them."""
    pattern = re.compile(rf"\.{re.escape(name)}\.(?:{'|'.join(map(re.escape, kinds))})-(\d+)@(.+)-[0-9a-f]{{8}}")
    host, removed = _host(), []
    try:
        entries = list(parent.iterdir())
    except OSError:
        return ()
    for entry in entries:
        match = pattern.fullmatch(entry.name)
        if match is None or match.group(2) != host:
            continue
        pid = int(match.group(1))
        if pid == os.getpid() or pid_alive(pid):
            continue
        size = _size(entry) if entry.is_dir() and not entry.is_symlink() else 0
        try:
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry)
            else:
                entry.unlink()
        except OSError:
            continue  # not ours to fight over (permissions): left as it is
        removed.append(StaleFolder(entry, pid, size))
    return tuple(removed)


def staging_folder(parent: Path, name: str, *, kind: str = "partial", mode: int = 0o777,
                   note: Callable[[str], None] | None = None) -> Path:
    """A new empty staging folder for target ``name`` in ``parent``, after removing stale ones (see the module
    docstring); ``note`` gets one line naming what was removed. OSError if ``parent`` is not writable."""
    stale = remove_stale(parent, name, (kind,))
    if stale and note is not None:
        what = ", ".join(f"{s.path.name} ({s.size_bytes / 1e6:.3g} MB)" for s in stale)
        processes = ", ".join(str(s.pid) for s in stale)
        note(f"removed {len(stale)} staging folder(s) of {parent / name} left by a process that is gone "
             f"(PID {processes}): {what}")
    prefix = staging_prefix(name, kind)
    while True:
        path = parent / f"{prefix}{secrets.token_hex(4)}"
        try:
            path.mkdir(mode=mode)
        except FileExistsError:
            continue
        return path


@contextlib.contextmanager
def signals_deferred() -> Iterator[None]:
    """SIGINT and SIGTERM wait until the block is done (the renames that put an output in place); in the main
    thread only (signals are delivered there)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


def swap_in(staged: Path, target: Path) -> None:
    """Put the finished output ``staged`` (a folder or file beside ``target``) at ``target``, replacing what is
    there whole (see the module docstring); OSError if a rename fails, with the target as it was."""
    with signals_deferred():  # never a moment without the old or the new output
        if not (target.is_symlink() or target.exists()):
            os.replace(staged, target)
            return
        old = staging_folder(target.parent, target.name, kind="replaced")
        if not target.is_dir() or target.is_symlink():
            old.rmdir()  # a file (a bare .mcap) takes the name itself
        os.replace(target, old)
        try:
            os.replace(staged, target)
        except OSError:
            os.replace(old, target)
            raise
    _remove(old)
