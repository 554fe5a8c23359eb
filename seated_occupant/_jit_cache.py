"""Keep numba's on-disk cache honest about the modules a compiled kernel calls into.

numba keys a cached kernel on the stamp (modification time, size) of the one file that defines it, but a
kernel compiles in the functions and module-level constants it calls from other files. After an edit or
an update of only those files, numba would load the old machine code: the simulation would silently run
the old physics. ``flush_if_sources_changed`` keeps a hash of every source file a module's kernels are
built from beside numba's cache and empties that module's cache index when the hash differs, so the
kernels recompile once.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any


def sources_digest(paths: Iterable[str | Path]) -> str:
    """SHA-256 over the names and contents of ``paths`` (order-independent)."""
    digest = hashlib.sha256()
    for path in sorted(Path(p).resolve() for p in paths):
        digest.update(path.name.encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


def flush_if_sources_changed(module_file: str, namespace: Mapping[str, Any], *, depends_on: Iterable[str]) -> bool:
    """Empty the cache of the numba ``@njit(cache=True)`` kernels in ``namespace`` when their sources changed.

    Args:
        module_file: the file defining the dispatchers (``__file__`` of the kernel module).
        namespace: the kernel module's ``globals()``; its cached numba dispatchers are found in it.
        depends_on: files of the modules the kernels compile in (functions or constants they import).

    Returns:
        True when a stale cache was flushed. An unwritable cache folder is left alone: numba itself then
        falls back to another folder or compiles without caching.
    """
    digest = sources_digest([module_file, *depends_on])
    by_folder: dict[Path, list[Any]] = {}
    for value in tuple(namespace.values()):
        cache = getattr(value, "_cache", None) if hasattr(value, "py_func") else None
        cache_path = getattr(cache, "cache_path", None)
        if cache_path is not None:
            by_folder.setdefault(Path(cache_path), []).append(cache)
    flushed = False
    for folder, caches in by_folder.items():
        stamp = folder / f"{Path(module_file).stem}.sources.sha256"
        try:
            if stamp.is_file() and stamp.read_text(encoding="ascii").strip() == digest:
                continue
            for cache in caches:
                cache.flush()
            folder.mkdir(parents=True, exist_ok=True)
            partial = stamp.with_suffix(".partial")
            partial.write_text(digest + "\n", encoding="ascii")
            partial.replace(stamp)
            flushed = True
        except OSError:
            continue
    return flushed
