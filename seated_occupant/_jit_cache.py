"""Where numba caches the package's compiled kernels, and keeping that cache honest about their sources.

numba keys a cached kernel on the file that defines it, but a kernel compiles in the functions and
module-level constants it calls from other files. After an edit or an update of only those files, numba
would load the old machine code: the simulation would silently run the old physics. :func:`cache_kernels`
gives each kernel of a module a cache whose index is stamped with a SHA-256 over every source file its
kernels are built from, so a change to any of them makes the old code unusable and the kernels compile
again; this holds in a folder the process cannot write, too, as nothing needs flushing.

New compiles are saved in the first writable one of
1. ``NUMBA_CACHE_DIR``, when it is set;
2. the ``__pycache__`` beside the kernel module (``colcon build`` and ``setup.py install`` fill it, see
   :mod:`seated_occupant._precompile`);
3. the user's cache folder (numba's: ``$XDG_CACHE_HOME/numba`` or ``~/.cache/numba``).
Where that is the user's folder (the module's folder is read-only, no NUMBA_CACHE_DIR), a kernel missing
there is loaded from the module's own ``__pycache__``, so the kernels that root compiled into a system-wide
install serve every user. When nothing can be written, the kernels compile in memory at each start: a
cache never stops a process.
"""

from __future__ import annotations

import hashlib
import inspect
import os
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping

__all__ = ["cache_folders", "cache_kernels", "sources_digest"]


def sources_digest(paths: Iterable[str | Path]) -> str:
    """SHA-256 over the names and contents of ``paths`` (order-independent)."""
    digest = hashlib.sha256()
    for path in sorted(Path(p).resolve() for p in paths):
        digest.update(path.name.encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


def _kernel_cache_class() -> Any:  # Any: numba's cache objects are untyped
    """numba's per-function cache with the stamp given by :func:`cache_kernels`, a read-only second place
    to load from, and saving that gives up quietly where it cannot write. Built on first use (numba is
    imported only by the kernel modules)."""
    from numba.core import caching

    # Older numba releases name the locators with a leading underscore.
    user_provided, in_tree, user_wide = (getattr(caching, name, None) or getattr(caching, f"_{name}") for name in
                                         ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator"))

    class InstalledCacheLocator(in_tree):  # type: ignore[misc, valid-type]  # a class numba picks at run time
        """The module's own ``__pycache__``, chosen even when it cannot be written (load only)."""

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> Any:  # Any: numba's cache objects are untyped
            return cls(py_func, py_file) if os.path.exists(py_file) else None

    class KernelCacheImpl(caching.CompileResultCacheImpl):
        _locator_classes = [user_provided, in_tree, user_wide, InstalledCacheLocator]

    class KernelCache(caching.FunctionCache):
        _impl_class = KernelCacheImpl

        def __init__(self, py_func: Any, stamp: tuple[str, str]) -> None:  # Any: numba's cache objects are untyped
            super().__init__(py_func)  # type: ignore[no-untyped-call]  # numba's cache methods are unannotated
            base = self._impl.filename_base
            self._cache_file = caching.IndexDataCacheFile(self._cache_path, base, stamp)
            # Only where the module's folder is not writable and no NUMBA_CACHE_DIR is set: that variable
            # keeps meaning "this folder alone" (an empty one is how a cold start is measured).
            installed = os.path.join(os.path.dirname(inspect.getfile(py_func)), "__pycache__")
            in_user_cache = isinstance(self._impl.locator, user_wide)
            self._installed = caching.IndexDataCacheFile(installed, base, stamp) if in_user_cache else None

        def _load_overload(self, sig: Any, target_context: Any) -> Any:  # Any: numba's cache objects are untyped
            data = super()._load_overload(sig, target_context)  # type: ignore[no-untyped-call]  # numba's cache methods are unannotated
            if data is None and self._enabled and self._installed is not None:
                try:
                    payload = self._installed.load(self._index_key(sig, target_context.codegen()))
                except OSError:  # unreadable: compile instead
                    payload = None
                if payload is not None:
                    data = self._impl.rebuild(target_context, payload)
            return data

        def _save_overload(self, sig: Any, data: Any) -> None:  # Any: numba's cache objects are untyped
            try:
                super()._save_overload(sig, data)  # type: ignore[no-untyped-call]  # numba's cache methods are unannotated
            except OSError:  # nowhere writable (the read-only install folder): the kernel stays in memory
                pass

    return KernelCache


_KERNEL_CACHE: list[Any] = []


# Any: JSON/YAML-ready values of mixed types
def cache_kernels(module_file: str, namespace: Mapping[str, Any], *, depends_on: Iterable[str] = ()) -> None:
    """Give the numba dispatchers defined in ``namespace`` the package's on-disk cache (see the module).

    Call it at the end of a kernel module whose kernels are plain ``@njit`` (numba's own ``cache=True``
    cache would be replaced; it also raises at import when nowhere is writable).

    Args:
        module_file: the file defining the dispatchers (``__file__`` of the kernel module).
        namespace: the kernel module's ``globals()``; dispatchers imported from other modules are left alone.
        depends_on: files of the modules the kernels compile in (functions or constants they import).
    """
    stamp = ("sources-sha256", sources_digest([module_file, *depends_on]))
    module = namespace.get("__name__")
    for value in tuple(namespace.values()):
        py_func = getattr(value, "py_func", None)
        if py_func is None or not hasattr(value, "_cache") or py_func.__module__ != module:
            continue
        try:
            if not _KERNEL_CACHE:
                _KERNEL_CACHE.append(_kernel_cache_class())
            # What Dispatcher.enable_caching does, with this cache class.
            value._cache = _KERNEL_CACHE[0](py_func, stamp)  # noqa: SLF001 - numba has no public way to set a cache
        except (AttributeError, TypeError) as error:
            # A numba whose cache internals differ: uncached rather than numba's own cache, which would
            # load kernels compiled against older versions of the files in depends_on.
            warnings.warn(f"{module}: kernels compile at every start: numba's cache API differs ({error})",
                          RuntimeWarning, stacklevel=2)
            return
        except (RuntimeError, OSError):
            pass  # no folder at all to keep a cache in: the kernel stays uncached


# Any: JSON/YAML-ready values of mixed types
def flush_if_sources_changed(module_file: str, namespace: Mapping[str, Any], *, depends_on: Iterable[str]) -> None:
    """The former name of :func:`cache_kernels`, for kernel modules written against it."""
    cache_kernels(module_file, namespace, depends_on=depends_on)


def cache_folders(namespace: Mapping[str, Any]) -> set[str]:  # Any: JSON/YAML-ready values of mixed types
    """Folders the dispatchers defined in a kernel module's ``namespace`` save their compiled code in."""
    module = namespace.get("__name__")
    folders: set[str] = set()
    for value in namespace.values():
        py_func = getattr(value, "py_func", None)
        path = getattr(getattr(value, "_cache", None), "cache_path", None)
        if py_func is not None and py_func.__module__ == module and path is not None:
            folders.add(str(path))
    return folders
