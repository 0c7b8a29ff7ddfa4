"""House rule: the controller's math imports no plant, no I/O, no MAVLink, no UI."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FORBIDDEN = ("sim_bridge", "pymavlink", "mavsdk", "gcs.link", "gcs.runner", "gcs.tui",
             "gcs.mission", "gcs.app.cli", "socket", "asyncio", "time", "rich", "textual")
FILES = sorted(p for pkg in ("control", "flatness", "trajectory")
               for p in (ROOT / "gcs" / pkg).glob("*.py"))


@pytest.mark.parametrize("path", FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_math_packages_import_nothing_forbidden(path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names = [node.module or ""]
        else:
            continue
        for name in names:
            assert not any(name == f or name.startswith(f + ".") for f in FORBIDDEN), \
                f"{path.name} imports {name}"


def test_there_are_files_to_check():
    assert len(FILES) >= 15
