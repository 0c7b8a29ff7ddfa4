"""Fixtures of the TUI tests."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture
def missions_dir(tmp_path: Path) -> Path:
    d = tmp_path / "missions"
    d.mkdir()
    return d
