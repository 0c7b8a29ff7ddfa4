"""Where Numba keeps the compiled kernels: a folder named by a hash of the sources they
are compiled from, under the user's cache folder.

Why: Numba invalidates a cached kernel when the file that defines it changes, not when
a function it calls (and compiles into it) or a constant it reads changes in another
file. A cache kept across an update could then run the old physics without a word
(seen here: a kernel in ``kernel.py`` calling the hybrid events of ``hybrid.py``). The
hash covers every file of ``gcs/`` and ``sim_bridge/`` that defines a kernel and
every file of theirs those import, transitively, so one folder per version of that
code cannot be stale, while an edit elsewhere (the lifecycle, the TUI) keeps the
cache. A ``NUMBA_CACHE_DIR`` the user set wins. It takes effect when ``gcs`` is
imported before any kernel is (every ``cooplift`` command, the tests, the benchmarks);
a program that imports only ``sim_bridge`` (which never imports ``gcs``) keeps Numba's
own cache beside the sources, with Numba's blind spot.
"""

from __future__ import annotations

import hashlib
import os
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("gcs", "sim_bridge")


_IMPORT = re.compile(r"^[ \t]*from[ \t]+(\.+)?([\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[\w ,]*)",
                     re.M)


def _module_file(root: Path, dotted: str) -> Path | None:
    path = root.joinpath(*dotted.split("."))
    for candidate in (path.with_suffix(".py"), path / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _imports(root: Path, path: Path) -> list[Path]:
    """The package files ``path`` imports from (``from x import y``, absolute or relative;
    ``y`` may itself be a module)."""
    package = path.relative_to(root).parent.parts
    found = []
    for dots, name, names in _IMPORT.findall(path.read_text(encoding="utf-8")):
        if dots:
            base = package[:len(package) - (len(dots) - 1)]
            dotted = ".".join([*base, name] if name else base)
        elif name.split(".")[0] in PACKAGES:
            dotted = name
        else:
            continue
        for item in [""] + re.findall(r"\w+", names):
            target = _module_file(root, f"{dotted}.{item}" if item else dotted)
            if target is not None:
                found.append(target)
    return found


def kernel_sources(root: Path = ROOT) -> list[Path]:
    """Every package file that defines a Numba kernel, and what they import, transitively."""
    todo = [p for package in PACKAGES for p in (root / package).rglob("*.py")
            if "@njit" in p.read_text(encoding="utf-8")]
    seen: set[Path] = set()
    while todo:
        path = todo.pop()
        if path not in seen:
            seen.add(path)
            todo.extend(_imports(root, path))
    return sorted(seen)


def sources_digest(root: Path = ROOT) -> str:
    """16 hex digits over the kernels' sources (paths and contents)."""
    h = hashlib.sha256()
    for path in kernel_sources(root):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def kernel_cache_dir() -> Path:
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "cooplift" / "numba" / sources_digest()


def use_versioned_cache() -> None:
    """Point Numba at ``kernel_cache_dir()`` unless ``NUMBA_CACHE_DIR`` is set; child
    processes inherit it through the environment."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    folder = str(kernel_cache_dir())
    os.environ["NUMBA_CACHE_DIR"] = folder
    if "numba" in sys.modules:  # imported already: its config read the environment
        from numba.core import config

        config.CACHE_DIR = folder
