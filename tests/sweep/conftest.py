"""Fixtures of the sweep tests: small sweep files in the test's folder."""

from __future__ import annotations

from pathlib import Path

import pytest
from sweep_support import FAILING, SMALL, write


@pytest.fixture
def small_sweep(tmp_path: Path) -> Path:
    return write(tmp_path, SMALL)


@pytest.fixture
def failing_sweep(tmp_path: Path) -> Path:
    return write(tmp_path, FAILING)
