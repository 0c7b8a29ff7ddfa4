"""The layers of the house (docs/architecture.md), held by reading every import.

math (gcs.control, flatness, trajectory) < gcs.mission < gcs.link < gcs.runner < gcs.app,
with gcs.tui a front end that runs ``cooplift`` as a child process, and sim_bridge apart:
the simulator shares no code with the ground station, and of the ground station only
gcs.app (the assembly of a run) imports it. Lazy imports inside functions count too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# package folder -> imports it must never make
FORBIDDEN: dict[str, tuple[str, ...]] = {
    "sim_bridge": ("gcs",),
    "gcs/mission": ("gcs.runner", "gcs.link", "gcs.app", "gcs.tui", "sim_bridge"),
    "gcs/link": ("gcs.runner", "gcs.app", "gcs.tui", "gcs.mission", "sim_bridge"),
    "gcs/runner": ("gcs.app", "gcs.tui", "sim_bridge"),
    "gcs/tui": ("gcs.app", "sim_bridge"),
    "gcs/view": ("gcs.runner", "gcs.link", "gcs.app", "gcs.tui", "sim_bridge"),
}


def _files(folder: str) -> list[Path]:
    return sorted((ROOT / folder).rglob("*.py"))


def _imports(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module))
    return found


CASES = [(folder, path) for folder in FORBIDDEN for path in _files(folder)]


@pytest.mark.parametrize(("folder", "path"), CASES,
                         ids=[str(p.relative_to(ROOT)) for _, p in CASES])
def test_no_import_crosses_a_boundary(folder: str, path: Path) -> None:
    bad = [f"line {line}: {name}" for line, name in _imports(path)
           if any(name == f or name.startswith(f + ".") for f in FORBIDDEN[folder])]
    assert not bad, f"{path.relative_to(ROOT)} imports across a boundary: {bad}"


def test_only_the_app_imports_the_simulator() -> None:
    importers = {path.relative_to(ROOT).parts[1] for path in _files("gcs")
                 if any(name.split(".")[0] == "sim_bridge" for _, name in _imports(path))}
    assert importers <= {"app"}, importers


def test_every_layer_has_files() -> None:
    assert all(len(_files(folder)) >= 5 for folder in FORBIDDEN)


def test_flying_real_vehicles_loads_nothing_of_the_simulator(tmp_path: Path) -> None:
    """``cooplift fly --connect`` (here to a port nobody serves: exit 3 after discovery)
    runs the whole ground station without importing one module of sim_bridge."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from gcs.app.cli import main\n"
        f"rc = main(['fly', {str(ROOT / 'mission_configs' / 'free-flying-quad.yaml')!r},"
        " '--connect', 'udpin://127.0.0.1:27999', '--connect-timeout', '0.5',"
        f" '--out', {str(tmp_path / 'run')!r}, '--quiet', '--no-plots'])\n"
        "print(rc, sorted(m for m in sys.modules if m.split('.')[0] == 'sim_bridge'))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, cwd=ROOT)
    assert out.stdout.strip() == "3 []", out.stdout + out.stderr
