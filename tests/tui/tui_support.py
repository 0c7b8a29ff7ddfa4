"""Helpers of the TUI tests: short missions written to a temporary folder and a
pilot wait that gives up after a bounded time."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from support.ports import free_port_bases

REPO = Path(__file__).resolve().parents[2]
MISSIONS = REPO / "mission_configs"


def short_mission(folder: Path, duration_s: float, name: str = "paper-circle",
                  source: str = "paper-circle.yaml", edit: Callable[[str], str] | None = None
                  ) -> Path:
    """A copy of a shipped mission with another duration (profiles: the shipped ones)."""
    text = (MISSIONS / source).read_text(encoding="utf-8")
    lines = [f"duration_s: {duration_s}" if ln.startswith("duration_s:") else ln
             for ln in text.splitlines()]
    lines = [f"name: {name}" if ln.startswith("name:") else ln for ln in lines]
    text = "\n".join(lines) + "\n"
    if edit is not None:
        text = edit(text)
    path = folder / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


async def wait_until(pilot: object, condition: Callable[[], bool], timeout_s: float,
                     what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
        await pilot.pause(0.1)


def free_udp_base(count: int) -> int:
    """A port P with P .. P + count - 1 free for UDP on 127.0.0.1 (checked by binding)."""
    return free_port_bases(1, span=count)[0]


def fly_port_args(n: int) -> tuple[str, ...]:
    """``cooplift fly`` arguments putting the embedded bridge on free ports (tests run
    next to others that use the PX4 SITL defaults)."""
    base = free_udp_base(2 * n + 1)
    return ("--gcs-port-base", str(base), "--port-base", str(base + n),
            "--mocap-port", str(base + 2 * n))
