#!/usr/bin/env python3
"""Screenshot a Rerun recording (.rrd) as shown by Rerun's own *web viewer*.

    python3 web_view_screenshot.py RECORDING.rrd OUT.png [options]

What it does, all on 127.0.0.1 only:
  1. serves the .rrd over HTTP from a tiny stdlib file server (with CORS),
  2. starts `rerun --serve-web http://127.0.0.1:<p>/<file>.rrd --bind 127.0.0.1`,
     which hosts the bundled web viewer (wasm) and nothing else,
     (`--source grpc` instead runs `rerun --serve-web FILE.rrd`, which also
     starts Rerun's gRPC proxy; slower here, see --help),
  3. starts headless Chromium (Debian's `chromium`) with SwiftShader WebGL and
     drives it over the Chrome DevTools protocol on a pipe (no extra Python
     packages: stdlib only),
  4. waits for the viewer to start, moves the time cursor to the end of the
     recording (command palette -> "End of timeline"), waits until the page
     stops changing, and saves a PNG,
  5. stops everything it started (process groups of rerun and chromium, the
     file server thread, the temporary Chromium profile).

Needs: `chromium` (apt-get install chromium), and a `rerun` CLI with the web
viewer (rerun-sdk's `rerun`; found on PATH, next to this Python, or --rerun).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.parse
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from headless_chromium import (  # noqa: E402
    CDP,
    Page,
    free_port,
    log,
    start_file_server,
    stop_group,
    wait_port,
)


def find_rerun(explicit: str | None) -> str:
    candidates = [explicit, os.environ.get("RERUN_BIN"), shutil.which("rerun"),
                  str(Path(sys.executable).parent / "rerun")]
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return c
    sys.exit("error: no `rerun` CLI found; pass --rerun PATH (e.g. <venv>/bin/rerun)")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("rrd", type=Path, help="recording to show (.rrd)")
    ap.add_argument("out", type=Path, help="PNG to write")
    ap.add_argument("--size", default="1600x1000",
                    help="viewport WxH in CSS px (default 1600x1000)")
    ap.add_argument("--rerun",
                    help="path of the rerun CLI (default: PATH, then next to this python)")
    ap.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    ap.add_argument("--source", choices=("http", "grpc"), default="http",
                    help="http (default): the viewer loads the .rrd over HTTP from this script's "
                         "file server; grpc: `rerun --serve-web FILE.rrd` streams it through "
                         "Rerun's gRPC proxy (its server spins one CPU core while idle in 0.46.1, "
                         "so the viewer gets the data much more slowly on a small machine)")
    ap.add_argument("--renderer", choices=("webgl", "webgpu", "auto"), default="webgl",
                    help="web viewer graphics backend (default webgl: SwiftShader WebGL2)")
    ap.add_argument("--theme", choices=("light", "dark", "system"), default=None)
    ap.add_argument("--time", choices=("end", "as-is"), default="end",
                    help="end (default): move the time cursor to the end of the timeline; "
                         "as-is: leave the viewer playing from the start")
    ap.add_argument("--zoom-3d", type=int, default=0, metavar="N",
                    help="scroll the mouse wheel N notches (zoom in; negative: out) over --zoom-at "
                         "before the shot; default 0 (keep the blueprint's camera)")
    ap.add_argument("--zoom-at", default="0.3,0.5",
                    help="where to scroll, as fractions of the viewport width,height (default "
                         "0.3,0.5: the middle of a 3-D view on the left)")
    ap.add_argument("--pan-3d", metavar="DX,DY",
                    help="after zooming, drag with the right mouse button (pans a Rerun 3-D view) "
                         "by DX,DY pixels, starting at --zoom-at; e.g. 0,-250 moves the scene up")
    ap.add_argument("--chromium-arg", action="append", default=[], metavar="ARG",
                    help="extra chromium flag (repeatable), e.g. --chromium-arg=--disable-gpu")
    ap.add_argument("--min-wait", type=float, default=8.0,
                    help="seconds to wait after the viewer started before the first check")
    ap.add_argument("--timeout", type=float, default=240.0, help="overall limit in seconds")
    ap.add_argument("--keep-logs", type=Path, help="copy rerun/chromium logs into this directory")
    args = ap.parse_args()
    # a plain `kill` of this script still stops what it started (the finally: below)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))

    rrd = args.rrd.resolve()
    if not rrd.is_file():
        sys.exit(f"error: {rrd} not found")
    width, height = (int(v) for v in args.size.lower().split("x"))
    rerun_bin = find_rerun(args.rerun)
    if not Path(args.chromium).exists():
        sys.exit(f"error: {args.chromium} not found (apt-get install chromium)")
    deadline = time.monotonic() + args.timeout

    tmp = Path(tempfile.mkdtemp(prefix="rrd-web-shot-"))
    server = rerun = cdp = None
    try:
        # 1. the data source --------------------------------------------------------------
        web_port = free_port()
        if args.source == "http":
            server, data_url, stats = start_file_server(rrd)
            log(f"serving {rrd.name} ({rrd.stat().st_size / 1e6:.1f} MB) at {data_url}")
            rerun_argv = [rerun_bin, "--serve-web", data_url]
        else:
            grpc_port = free_port()
            stats = None
            data_url = f"rerun+http://127.0.0.1:{grpc_port}/proxy"
            rerun_argv = [rerun_bin, "--serve-web", str(rrd), "--port", str(grpc_port)]
        rerun_argv += ["--bind", "127.0.0.1", "--web-viewer-port", str(web_port)]

        # 2. rerun's web viewer -----------------------------------------------------------
        env = dict(os.environ, BROWSER="true")  # never open a browser by itself
        log("starting: " + " ".join(rerun_argv))
        rerun_log = tmp / "rerun.log"
        with open(rerun_log, "wb") as rl:
            rerun = subprocess.Popen(rerun_argv, stdin=subprocess.DEVNULL, stdout=rl,
                                     stderr=subprocess.STDOUT, env=env, start_new_session=True)
        wait_port(web_port, 60, rerun)
        if args.source == "grpc":
            wait_port(grpc_port, 60, rerun)
        query = {"url": data_url, "persist": "0", "hide_welcome_screen": ""}
        if args.renderer != "auto":
            query["renderer"] = args.renderer
        if args.theme:
            query["theme"] = args.theme
        page_url = f"http://127.0.0.1:{web_port}/?" + urllib.parse.urlencode(query)
        log(f"web viewer up: {page_url}")

        # 3. headless chromium ------------------------------------------------------------
        chrome_argv = [
            args.chromium,
            "--headless", "--no-sandbox", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--no-default-browser-check", "--disable-dev-shm-usage", "--mute-audio",
            "--hide-scrollbars", "--disable-extensions",
            # no crashpad handler: it would live outside chromium's process group
            "--disable-breakpad", "--disable-crash-reporter",
            # nothing but loopback: the page also asks for web fonts and example manifests
            "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
            # WebGL2 without a GPU: ANGLE on SwiftShader
            "--use-angle=swiftshader", "--use-gl=angle", "--enable-unsafe-swiftshader",
            "--ignore-gpu-blocklist",
            f"--user-data-dir={tmp / 'chromium-profile'}",
            f"--window-size={width},{height}",
            *args.chromium_arg,
            "about:blank",
        ]
        log("starting headless chromium")
        cdp = CDP(chrome_argv, tmp / "chromium.log")
        version = cdp.send("Browser.getVersion")
        log(f"chromium {version.get('product')}")
        targets = cdp.send("Target.getTargets")["targetInfos"]
        target = next(t for t in targets if t["type"] == "page")
        session = cdp.send("Target.attachToTarget",
                           {"targetId": target["targetId"], "flatten": True})["sessionId"]
        page = Page(cdp, session)
        page("Page.enable")
        page("Emulation.setDeviceMetricsOverride",
             {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})
        page("Emulation.setFocusEmulationEnabled", {"enabled": True})
        # count animation frames, to pace our input to the viewer's (low) frame rate
        page("Page.addScriptToEvaluateOnNewDocument", {"source": """
            window.__rafFrames = 0;
            (function tick() { window.__rafFrames++; requestAnimationFrame(tick); })();"""})
        page("Page.navigate", {"url": page_url})

        # 4. wait for the viewer -----------------------------------------------------------
        log("waiting for the wasm viewer to start")
        started = None
        while time.monotonic() < deadline:
            state = page.js("""(() => {
                const c = document.getElementById('center_text');
                return JSON.stringify({
                    started: !!window._handle,
                    panicked: !!(window._handle && window._handle.has_panicked()),
                    status: (document.getElementById('loading_status') || {}).textContent || '',
                    error: (c && c.classList.contains('visible'))
                        ? c.innerText.slice(0, 600) : ''});
            })()""")
            st = json.loads(state) if state else {}
            if st.get("error"):
                raise RuntimeError("web viewer shows an error page:\n" + st["error"])
            if st.get("panicked"):
                raise RuntimeError("the web viewer panicked: "
                                   + str(page.js("window._handle.panic_message()")))
            if st.get("started"):
                started = time.monotonic()
                break
            time.sleep(1.0)
        if started is None:
            raise TimeoutError("the web viewer did not start (window._handle never appeared)")
        gl = page.js("""(() => { const g = document.createElement('canvas').getContext('webgl2');
            if (!g) return 'no WebGL2';
            const e = g.getExtension('WEBGL_debug_renderer_info');
            return e ? g.getParameter(e.UNMASKED_RENDERER_WEBGL)
                     : g.getParameter(g.RENDERER); })()""")
        log(f"viewer started; WebGL2 renderer: {gl}")

        # keyboard focus for the egui canvas
        page.js("document.getElementById('the_canvas_id').focus()")

        while time.monotonic() < min(started + args.min_wait, deadline):
            if stats is not None and stats["done"]:
                break  # the file has been sent once; the viewer is ingesting it
            time.sleep(0.5)
        if stats is not None:
            log(f"file server: {stats['sent'] / 1e6:.1f} of {stats['size'] / 1e6:.1f} MB sent")

        if args.time == "end":
            # "End" as a bare key does not reach the timeline in 0.46.1's web viewer (Home/End are
            # ignored, arrows work), but the command palette's "End of timeline" does: it jumps to
            # the end and follows the data, so it stays at the end while the rest streams in.
            log('time cursor -> end (command palette: "End of timeline")')
            page.settle_input()
            page.key("k", "KeyK", 75, modifiers=2)  # Ctrl+K
            page.settle_input()
            page("Input.insertText", {"text": "End of timeline"})
            page.settle_input()
            page.key("Enter", "Enter", 13, text="\r")
            page.settle_input()
            page.key("Escape", "Escape", 27)  # close the palette (or any dialog) if still open
            page.settle_input()

        if args.zoom_3d:
            fx, fy = (float(v) for v in args.zoom_at.split(","))
            x, y = fx * width, fy * height
            log(f"zooming the view under ({x:.0f},{y:.0f}) by {args.zoom_3d} wheel notches")
            page.mouse("mouseMoved", x, y)
            for _ in range(abs(args.zoom_3d)):
                page.mouse("mouseWheel", x, y, deltaX=0, deltaY=-100 if args.zoom_3d > 0 else 100)
                page.settle_input(frames=2, at_least=0.3)
        if args.pan_3d:
            fx, fy = (float(v) for v in args.zoom_at.split(","))
            x0, y0 = fx * width, fy * height
            dx, dy = (float(v) for v in args.pan_3d.split(","))
            log(f"panning by ({dx:.0f},{dy:.0f}) px with the right button")
            page.mouse("mouseMoved", x0, y0)
            page.mouse("mousePressed", x0, y0, button="right", buttons=2, clickCount=1)
            time.sleep(0.5)
            steps = 8
            for k in range(1, steps + 1):
                page.mouse("mouseMoved", x0 + dx * k / steps, y0 + dy * k / steps,
                           button="right", buttons=2)
                page.settle_input(frames=2, at_least=0.3)
            page.mouse("mouseReleased", x0 + dx, y0 + dy, button="right", buttons=0, clickCount=1)
            time.sleep(0.5)

        # park the pointer in a corner so no hover highlight or tooltip shows
        page.mouse("mouseMoved", width - 1, 1)

        # 5. wait until two consecutive frames are identical, then keep that one ------------
        # (with --time as-is the viewer keeps playing: take one shot after --min-wait)
        log("waiting for the picture to settle" if args.time == "end" else "taking the screenshot")
        previous, shots = None, 0
        png = b""
        while True:
            if args.time != "end":
                time.sleep(max(0.0, started + args.min_wait - time.monotonic()))
                png = page.screenshot()
                break
            time.sleep(2.0)
            png = page.screenshot()
            shots += 1
            digest = hashlib.sha256(png).hexdigest()
            if digest == previous:
                log(f"settled after {shots} screenshots")
                break
            previous = digest
            if time.monotonic() > deadline:
                log("warning: timed out before the picture settled; keeping the last screenshot")
                break
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_bytes(png)
        log(f"wrote {args.out} ({len(png) / 1e3:.0f} kB, {width}x{height})")

        return 0
    finally:
        # 6. stop everything we started --------------------------------------------------
        if cdp is not None:
            try:
                cdp.send("Browser.close", timeout=10)
            except Exception:
                pass
            stop_group(cdp.proc, "chromium")
            cdp.close()
        stop_group(rerun, "rerun")
        if server is not None:
            server.shutdown()
            server.server_close()
            log("stopped file server")
        if args.keep_logs:
            args.keep_logs.mkdir(parents=True, exist_ok=True)
            for name in ("rerun.log", "chromium.log"):
                if (tmp / name).exists():
                    shutil.copy(tmp / name, args.keep_logs / name)
        shutil.rmtree(tmp, ignore_errors=True)
        log("done")


if __name__ == "__main__":
    sys.exit(main())
