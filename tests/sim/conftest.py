"""The shared 30 s cooperative run (helpers in ``sim_helpers``)."""

from __future__ import annotations

import pytest
from sim_helpers import mission, run

from gcs.app.simulate import SimOutcome


@pytest.fixture(scope="session")
def cooperative_circle() -> SimOutcome:
    """The paper's Fig. 4 run (30 s), shared by the tests that compare against it."""
    return run(mission("paper-circle"))
