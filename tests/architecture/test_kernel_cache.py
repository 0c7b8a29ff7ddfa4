"""The kernel cache is per version of the kernels' sources (gcs.kernel_cache): Numba
alone would keep a kernel whose callee in another file changed."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from gcs.kernel_cache import kernel_sources, sources_digest

ROOT = Path(__file__).resolve().parents[2]


def _tree(tmp_path: Path) -> Path:
    (tmp_path / "sim_bridge" / "physics").mkdir(parents=True)
    (tmp_path / "gcs").mkdir()
    (tmp_path / "sim_bridge" / "__init__.py").write_text("")
    (tmp_path / "sim_bridge" / "physics" / "__init__.py").write_text("")
    (tmp_path / "sim_bridge" / "physics" / "kernel.py").write_text(
        "from numba import njit\nfrom .events import after, LIMIT\n\n\n"
        "@njit(cache=True)\ndef step(x):\n    return after(x) + LIMIT\n")
    (tmp_path / "sim_bridge" / "physics" / "events.py").write_text(
        "LIMIT = 1.0\n\n\ndef after(x):\n    return x\n")
    (tmp_path / "gcs" / "__init__.py").write_text("")
    (tmp_path / "gcs" / "tui.py").write_text("TITLE = 'cooplift'\n")
    return tmp_path


def test_a_change_in_a_kernel_s_callee_or_constant_changes_the_cache(tmp_path) -> None:
    root = _tree(tmp_path)
    names = {p.relative_to(root).as_posix() for p in kernel_sources(root)}
    assert names == {"sim_bridge/physics/kernel.py", "sim_bridge/physics/events.py"}
    before = sources_digest(root)
    (root / "gcs" / "tui.py").write_text("TITLE = 'cooplift 2'\n")
    assert sources_digest(root) == before  # not a kernel's: the cache stays
    (root / "sim_bridge" / "physics" / "events.py").write_text(
        "LIMIT = 2.0\n\n\ndef after(x):\n    return x\n")
    assert sources_digest(root) != before


def test_the_shipped_kernels_are_all_covered_and_a_user_s_folder_wins(tmp_path) -> None:
    names = {p.relative_to(ROOT).as_posix() for p in kernel_sources()}
    # the plant's step, its hybrid events and the constants they are compiled with
    assert {"sim_bridge/plant.py", "sim_bridge/physics/kernel.py",
            "sim_bridge/physics/hybrid.py", "sim_bridge/physics/params.py",
            "sim_bridge/physics/layout.py", "gcs/flatness/jets.py"} <= names
    code = "import gcs, os; print(os.environ['NUMBA_CACHE_DIR'])"
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    ours = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, cwd=ROOT, check=True).stdout.strip()
    assert ours == str(tmp_path / "cooplift" / "numba" / sources_digest())
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "mine")
    theirs = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                            text=True, cwd=ROOT, check=True).stdout.strip()
    assert theirs == str(tmp_path / "mine")
