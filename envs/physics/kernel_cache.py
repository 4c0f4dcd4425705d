"""Numba's on-disk cache of the compiled kernels, made to follow the whole physics.

Numba keys a cached kernel on the content of the file that defines it. A
kernel compiled from several files (``agents/mpc.py`` inlines the step of
``envs/physics/step.py``; every kernel freezes the row layout's offsets from
``envs/physics/layout.py``) is therefore served stale after an edit of one of
the others: with an editable install, a ``git pull`` that changes only the
step would run yesterday's physics in mpc's rollouts, silently, or with
yesterday's offsets into today's rows.

:class:`KernelCacheLocator` is numba's own locator for each of this package's
kernels (the same cache folder, ``NUMBA_CACHE_DIR`` respected) with one
change: the freshness stamp also holds a digest of every source file of the
package that defines compiled kernels, so an edit of any of them recompiles
them all. Kernels of other packages are untouched (the locator declines
them). :func:`install` puts it first in numba's list of locators; it runs
when ``envs.physics`` is imported, before any kernel is decorated.
"""
from __future__ import annotations

import functools
import hashlib
from pathlib import Path

from numba.core import caching

# The folders of the package whose modules may define kernels (the package's
# root, one level above envs/physics).
PACKAGE_ROOT = Path(__file__).resolve().parents[2]
KERNEL_FOLDERS = ("envs", "agents", "training")
MARKERS = (b"@njit", b"@jit", b"numba.njit", b"numba.jit")


def _kernel_sources(root: Path, folders):
    """(path, content) of each .py file under root/folder that defines compiled kernels, sorted."""
    for folder in folders:
        for f in sorted((root / folder).rglob("*.py")):
            data = f.read_bytes()
            if any(m in data for m in MARKERS):
                yield f, data


def kernel_files(root: Path, folders=KERNEL_FOLDERS) -> list[Path]:
    """The .py files under root/folder that define compiled kernels, sorted."""
    return [f for f, _ in _kernel_sources(root, folders)]


def kernel_digest(root: Path, folders=KERNEL_FOLDERS) -> str:
    """sha256 over the names and contents of :func:`kernel_files` (each file read once)."""
    h = hashlib.sha256()
    for f, data in _kernel_sources(root, folders):
        h.update(f.relative_to(root).as_posix().encode() + b"\0" + data + b"\0")
    return h.hexdigest()


def make_locator(root: Path, folders=KERNEL_FOLDERS):
    """A locator class for the kernels defined in files under root/folders.

    The digest is taken once per process, at the first kernel looked up:
    files edited while a process runs are seen by the next process."""
    root = Path(root).resolve()
    dirs = tuple(root / f for f in folders)
    digest = functools.lru_cache(maxsize=1)(lambda: kernel_digest(root, folders))

    class KernelCacheLocator(caching._CacheLocator):
        def __init__(self, inner):
            self._inner = inner

        def ensure_cache_path(self):
            self._inner.ensure_cache_path()

        def get_cache_path(self):
            return self._inner.get_cache_path()

        def get_source_stamp(self):
            return (self._inner.get_source_stamp(), digest())

        def get_disambiguator(self):
            return self._inner.get_disambiguator()

        @classmethod
        def from_function(cls, py_func, py_file):
            path = Path(py_file).resolve()
            if not any(d in path.parents for d in dirs):
                return None
            for other in caching.CacheImpl._locator_classes:
                if getattr(other, "_kernel_root", None) is not None:
                    continue
                inner = other.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner)
            return None

    KernelCacheLocator._kernel_root = root
    return KernelCacheLocator


def install(root: Path = PACKAGE_ROOT, folders=KERNEL_FOLDERS):
    """Put a :func:`make_locator` class for root first in numba's locators
    (once per root); returns it."""
    classes = caching.CacheImpl._locator_classes
    for c in classes:
        if getattr(c, "_kernel_root", None) == Path(root).resolve():
            return c
    cls = make_locator(root, folders)
    classes.insert(0, cls)
    return cls
