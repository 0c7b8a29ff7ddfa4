"""The measured reliability table: the paper circle flown by ``cooplift fly`` through
lossy, delayed links.

Each run: the embedded simulator bridge in a child process, real time; each
vehicle's offboard link through a ``LinkFaultProxy`` (wall clock) with the given
loss (independently per datagram, each direction) and one-way delay (each
direction, no jitter, so no reordering); the load tracker straight to the ground
station (``--fault-tracker``: through a proxy with the same faults); ``cooplift fly
MISSION --connect ... --tracker ...`` as a subprocess (the real program, real time).
The seeds differ per vehicle and direction, and are the same for every cell.

Columns: loss, delay, outcome (completed, or aborted with the monitor's reason,
or HUNG if fly outlived the mission by a minute), mission seconds flown, final load
error from metrics.json, setpoints sent by the ground station vs received by the
autopilots (lost %), and setpoints the autopilots still received after the abort
was logged (the ground station must stop streaming; those are the ones already on
the delayed link).

Run: .venv/bin/python bench/reliability.py [--duration 20] [--loss 0,5,10,20,30]
     [--delay 0,20,50] [--fault-tracker] [--out runs/bench-reliability] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "reliability"))  # the flight harness of the tests
sys.path.insert(0, str(ROOT / "tests"))  # its support package (free ports)

from flight_support import PAPER_CIRCLE, fly_faulted  # noqa: E402

from sim_bridge.faults import LinkFaults  # noqa: E402

SEED = 20261214
# Diagnostic variant (--no-slack-length): fly with the cable-length test of the slack
# monitor off, to see what the controller itself tolerates. Not the product.
NO_SLACK_LENGTH = (
    "import dataclasses, sys\n"
    "from gcs.runner import fly_monitors as m\n"
    "_init = m.FlyMonitor.__init__\n"
    "def _init_off(self, settings, events):\n"
    "    _init(self, dataclasses.replace(settings, slack_length_ratio=0.0), events)\n"
    "m.FlyMonitor.__init__ = _init_off\n"
    "from gcs.app.cli import main\n"
    "sys.exit(main(sys.argv[1:]))\n")


def _floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",") if x.strip()]


def link_faults(n: int, loss: float, delay_s: float, jitter_s: float = 0.0
                ) -> list[tuple[LinkFaults, LinkFaults]]:
    return [tuple(LinkFaults(loss=loss, delay_s=delay_s, jitter_s=jitter_s, seed=SEED + 2 * i + d)
                  for d in (0, 1)) for i in range(n)]


def run_cell(out: Path, loss_pct: float, delay_ms: float, duration_s: float,
             tracker: bool, no_slack_length: bool = False, jitter_ms: float = 0.0) -> dict:
    cell = out / f"loss{loss_pct:g}-delay{delay_ms:g}"
    faults = link_faults(3 if tracker else 2, loss_pct / 100.0, delay_ms / 1000.0,
                         jitter_ms / 1000.0)
    launcher = (sys.executable, "-c", NO_SLACK_LENGTH) if no_slack_length else None
    flight = fly_faulted(cell, mission=PAPER_CIRCLE, duration_s=duration_s,
                         link_faults=faults[:2], tracker_faults=faults[2] if tracker else None,
                         launcher=launcher)
    m = flight.metrics
    audit = flight.bridge.get("audit", [])
    received = sum(v["setpoints"] for v in audit)
    sent = int(m.get("setpoints_sent") or 0)
    after_n, after_s = flight.setpoints_after("ABORT")
    proxies = flight.bridge.get("proxies", [])
    return {
        "loss_pct": loss_pct, "delay_ms": delay_ms, "exit_code": flight.exit_code,
        "hung": flight.hung, "completed": bool(m.get("completed")),
        "abort_reason": m.get("abort_reason"), "phase": m.get("phase"),
        "jitter_ms": jitter_ms,
        "final_load_error_m": m.get("final_load_error_m"),
        "mean_load_error_m": m.get("mean_load_error_m"),
        "sim_seconds": m.get("sim_seconds"), "setpoints_sent": sent,
        "setpoints_received": received,
        "uplink_dropped": sum(p["uplink"]["dropped"] for p in proxies[:2]),
        "downlink_dropped": sum(p["downlink"]["dropped"] for p in proxies[:2]),
        "telemetry_gaps": m.get("telemetry_gaps"),
        "setpoints_after_abort": after_n, "stream_after_abort_s": round(after_s, 3),
        "wall_s": round(flight.wall_s, 1), "out": str(cell),
        # the bridge's taut-cable model broke (a real slack cable): the plant froze
        "engine_fault": flight.bridge.get("engine_fault"),
    }


def _fmt(x: float | None, spec: str = ".3f") -> str:
    return "-" if x is None else format(x, spec)


def outcome(r: dict) -> str:
    if r["hung"]:
        return "HUNG"
    if r["completed"]:
        return "completed"
    reason = " ".join(str(r["abort_reason"]).split())
    sim = f"; the simulator stopped ({r['engine_fault']})" if r.get("engine_fault") else ""
    return f"aborted ({reason[:60]}{sim})"


def table(rows: list[dict]) -> str:
    head = ("| loss | delay | outcome | flown (s) | final load error (m) | "
            "setpoints sent / received (lost) | after abort |")
    lines = [head, "|" + " --- |" * 7]
    for r in rows:
        sent, got = r["setpoints_sent"], r["setpoints_received"]
        lost = f"{100.0 * (sent - got) / sent:.1f} %" if sent else "-"
        after = (f"{r['setpoints_after_abort']} in {r['stream_after_abort_s']:.2f} s"
                 if not r["completed"] else "-")
        jitter = f" +- {r['jitter_ms']:g}" if r.get("jitter_ms") else ""
        lines.append(f"| {r['loss_pct']:g} % | {r['delay_ms']:g}{jitter} ms | {outcome(r)} | "
                     f"{_fmt(r['sim_seconds'], '.1f')} | {_fmt(r['final_load_error_m'])} | "
                     f"{sent} / {got} ({lost}) | {after} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=20.0, help="mission seconds per run")
    p.add_argument("--loss", type=_floats, default=[0, 5, 10, 20, 30], help="percent list")
    p.add_argument("--delay", type=_floats, default=[0, 20, 50], help="one-way ms list")
    p.add_argument("--jitter", type=float, default=0.0,
                   help="ms: each delay spread uniformly by +- this much")
    p.add_argument("--out", type=Path, default=ROOT / "runs" / "bench-reliability")
    p.add_argument("--json", type=Path, help="also write the rows as JSON here")
    p.add_argument("--fault-tracker", action="store_true",
                   help="the load tracker's link gets the same loss and delay (default: "
                        "straight, as a wired motion-capture network)")
    p.add_argument("--no-slack-length", action="store_true",
                   help="diagnostic: fly with the slack monitor's cable-length test off")
    args = p.parse_args(argv)
    rows = []
    cells = [(lo, de) for de in args.delay for lo in args.loss]
    t0 = time.monotonic()
    for k, (loss, delay) in enumerate(cells, 1):
        r = run_cell(args.out, loss, delay, args.duration, args.fault_tracker,
                     args.no_slack_length, args.jitter)
        rows.append(r)
        print(f"[{k}/{len(cells)} {time.monotonic() - t0:5.0f} s] loss {loss:g} %, delay "
              f"{delay:g} ms: {outcome(r)}, final error {_fmt(r['final_load_error_m'])} m, "
              f"setpoints {r['setpoints_sent']} sent / {r['setpoints_received']} received",
              flush=True)
        if args.json is not None:
            args.json.write_text(json.dumps(rows, indent=1))
    print()
    print(table(rows))
    return 0


def table_from_json(path: Path) -> str:
    """The table of a ``--json`` file (for the docs)."""
    return table(json.loads(path.read_text()))


if __name__ == "__main__":
    sys.exit(main())
