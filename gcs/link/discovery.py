"""What ``GroundLink.connect`` found: each vehicle and the tracker, or who never appeared."""

from __future__ import annotations

from dataclasses import dataclass

from .commands import CommandResult
from .vehicle import AutopilotInfo


class LinkError(RuntimeError):
    """A link-level failure worth stopping for (a vehicle missing, a port in use)."""


@dataclass(frozen=True)
class VehicleReport:
    index: int
    name: str
    url: str
    found: bool
    sysid: int | None
    compid: int
    mode: str | None = None
    armed: bool | None = None
    system_status: int | None = None
    autopilot: AutopilotInfo | None = None
    setup: tuple[CommandResult, ...] = ()

    def problems(self, timeout_s: float) -> list[str]:
        if not self.found:
            who = f"sysid {self.sysid}" if self.sysid is not None else "any sysid"
            return [f"{self.name} ({self.url}, {who}) sent no HEARTBEAT within {timeout_s:g} s"]
        return [str(r) for r in self.setup if not r.accepted]


@dataclass(frozen=True)
class TrackerReport:
    url: str
    sysid: int
    found: bool


@dataclass(frozen=True)
class DiscoveryReport:
    """``ok`` when every vehicle and the tracker were heard; ``problems`` in one line each
    (missing systems, refused rate requests); ``unknown`` lists (url, sysid, compid)
    heard on our ports that belong to nobody."""

    vehicles: tuple[VehicleReport, ...]
    load_tracker: TrackerReport | None
    timeout_s: float
    elapsed_s: float
    unknown: tuple[tuple[str, int, int], ...] = ()

    @property
    def ok(self) -> bool:
        return not self.missing

    @property
    def missing(self) -> list[str]:
        out = [v.name for v in self.vehicles if not v.found]
        if self.load_tracker is not None and not self.load_tracker.found:
            out.append("load tracker")
        return out

    @property
    def problems(self) -> list[str]:
        out: list[str] = []
        for v in self.vehicles:
            out += v.problems(self.timeout_s)
        t = self.load_tracker
        if t is not None and not t.found:
            out.append(f"load tracker ({t.url}, sysid {t.sysid}) sent nothing "
                       f"within {self.timeout_s:g} s")
        return out

    def raise_for_missing(self) -> None:
        if not self.ok:
            raise LinkError("; ".join(p for p in self.problems if "within" in p))

    def __str__(self) -> str:
        lines = []
        for v in self.vehicles:
            if v.found:
                sw = f" PX4 {v.autopilot.flight_sw}" if v.autopilot is not None else ""
                lines.append(f"{v.name}: sysid {v.sysid}/{v.compid} on {v.url}, mode {v.mode}, "
                             f"{'armed' if v.armed else 'disarmed'}{sw}")
        lines += self.problems
        for url, s, c in self.unknown:
            lines.append(f"note: {url} also carries sysid {s}/{c}, which is no configured system")
        return "\n".join(lines)
