"""Numba's on-disk cache follows every kernel file (envs/physics/kernel_cache.py).

The end-to-end test builds a two-file package whose kernel in a.py inlines a
kernel of b.py, runs it in a fresh process, edits b.py only, and runs it
again: with the locator the edit is seen; with numba's own (the control) the
stale compiled copy is served, which is the failure the locator exists for."""
import importlib
import pkgutil
import subprocess
import sys
import textwrap

import pytest
from numba.core.registry import CPUDispatcher

from terminal_entry.envs.physics import kernel_cache

A = """
from numba import njit
from .b import g

@njit(cache=True)
def f(x):
    return g(x) + 1.0
"""
B = """
from numba import njit

@njit(cache=True)
def g(x):
    return {k} * x
"""
RUN = """
import sys
sys.path.insert(0, {root!r})
if {install}:
    from terminal_entry.envs.physics.kernel_cache import install
    install({root!r}, ("pkgk",))
import pkgk.a
print(pkgk.a.f(1.0))
"""


def _run(root, install):
    code = textwrap.dedent(RUN.format(root=str(root), install=install))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return float(out.stdout.split()[-1])


def _package(root, k):
    pkg = root / "pkgk"
    pkg.mkdir(exist_ok=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text(A)
    (pkg / "b.py").write_text(B.format(k=k))


@pytest.mark.parametrize("install", [True, False])
def test_an_edit_of_an_inlined_kernels_file_is_seen_only_with_the_locator(tmp_path, install):
    _package(tmp_path, 1.0)
    assert _run(tmp_path, install) == 2.0
    assert list((tmp_path / "pkgk" / "__pycache__").glob("a.f-*.nbc"))    # f came from the cache next time
    (tmp_path / "pkgk" / "b.py").write_text(B.format(k=5.0))           # a.py unchanged
    assert _run(tmp_path, install) == (6.0 if install else 2.0)


def test_the_digest_follows_kernel_files_and_only_them(tmp_path):
    _package(tmp_path, 1.0)
    (tmp_path / "pkgk" / "plain.py").write_text("X = 1\n")
    d0 = kernel_cache.kernel_digest(tmp_path, ("pkgk",))
    assert [p.name for p in kernel_cache.kernel_files(tmp_path, ("pkgk",))] == ["a.py", "b.py"]
    (tmp_path / "pkgk" / "plain.py").write_text("X = 2\n")
    assert kernel_cache.kernel_digest(tmp_path, ("pkgk",)) == d0
    (tmp_path / "pkgk" / "b.py").write_text(B.format(k=2.0))
    assert kernel_cache.kernel_digest(tmp_path, ("pkgk",)) != d0


def test_every_cached_kernel_of_the_package_uses_the_locator():
    names = []
    for sub in ("envs", "agents", "training"):
        pkg = importlib.import_module(f"terminal_entry.{sub}")
        names += [m.name for m in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + ".")]
    seen = 0
    for name in names:
        mod = importlib.import_module(name)
        for obj in vars(mod).values():
            if isinstance(obj, CPUDispatcher) and obj.__module__ == name and obj._cache.__class__.__name__ != "NullCache":
                assert getattr(type(obj._cache._impl.locator), "_kernel_root", None) is not None, (name, obj)
                seen += 1
    assert seen >= 50
    assert kernel_cache.PACKAGE_ROOT / "envs" / "physics" / "step.py" in kernel_cache.kernel_files(kernel_cache.PACKAGE_ROOT)
