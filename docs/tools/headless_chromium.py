"""Headless Chromium driven over the DevTools protocol on a pipe, and the helpers
the screenshot tool needs (process groups, a one-file HTTP server); stdlib only."""

from __future__ import annotations

import base64
import http.server
import json
import os
import select
import signal
import socket
import subprocess
import threading
import time
import urllib.parse
from pathlib import Path

T0 = time.monotonic()


def log(msg: str) -> None:
    print(f"[{time.monotonic() - T0:6.1f}s] {msg}", flush=True)


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_port(port: int, timeout: float, proc: subprocess.Popen | None = None) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"process exited early with code {proc.returncode}")
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.2)
    raise TimeoutError(f"nothing listening on 127.0.0.1:{port} after {timeout:.0f}s")


def group_members(pgid: int) -> list[int]:
    """Live (non-zombie) processes in process group (or session) pgid, from /proc."""
    pids = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            stat = Path(f"/proc/{d}/stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()  # after "pid (comm) "
        state, group, session = fields[0], int(fields[2]), int(fields[3])
        if pgid in (group, session) and state not in ("Z", "X"):
            pids.append(int(d))
    return pids


def stop_group(proc: subprocess.Popen | None, name: str, grace: float = 5.0) -> None:
    """Stop a process started with start_new_session=True, and its whole process group."""
    if proc is None:
        return
    pgid = proc.pid  # session leader: pgid == pid
    for sig, wait in ((signal.SIGTERM, grace), (signal.SIGKILL, 5.0)):
        if proc.poll() is not None and not group_members(pgid):
            break
        for pid in group_members(pgid):  # also members that left the group but not the session
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        try:
            os.killpg(pgid, sig)
        except ProcessLookupError:
            pass
        end = time.monotonic() + wait
        while time.monotonic() < end:
            if proc.poll() is not None and not group_members(pgid):
                break
            time.sleep(0.1)
    left = group_members(pgid)
    if proc.poll() is None or left:
        log(f"warning: {name} (pgid {pgid}) still has processes: {left}")
    else:
        log(f"stopped {name} (pgid {pgid}, exit code {proc.returncode})")


# --------------------------------------------------------------------------- file server


class _OneFileHandler(http.server.BaseHTTPRequestHandler):
    path_on_disk: Path
    url_name: str
    stats: dict

    def log_message(self, fmt, *args):  # quiet
        pass

    def _cors(self):
        self.send_header("Access-Control-Allow-Origin", "*")
        self.send_header("Access-Control-Allow-Headers", "*")
        self.send_header("Access-Control-Expose-Headers", "Content-Length")

    def do_OPTIONS(self):
        self.send_response(204)
        self._cors()
        self.end_headers()

    def do_HEAD(self):
        self.do_GET(body=False)

    def do_GET(self, body: bool = True):
        if urllib.parse.urlparse(self.path).path != "/" + self.url_name:
            self.send_error(404)
            return
        size = self.path_on_disk.stat().st_size
        self.send_response(200)
        self._cors()
        self.send_header("Content-Type", "application/octet-stream")
        self.send_header("Content-Length", str(size))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        if not body:
            return
        self.stats["requests"] += 1
        with open(self.path_on_disk, "rb") as f:
            while chunk := f.read(256 * 1024):
                self.wfile.write(chunk)
                self.stats["sent"] += len(chunk)
        self.stats["done"] += 1


def start_file_server(rrd: Path) -> tuple[http.server.ThreadingHTTPServer, str, dict]:
    url_name = urllib.parse.quote(rrd.name)
    stats = {"requests": 0, "sent": 0, "done": 0, "size": rrd.stat().st_size}
    handler = type(
        "Handler", (_OneFileHandler,), {"path_on_disk": rrd, "url_name": url_name, "stats": stats}
    )
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, name="rrd-file-server", daemon=True).start()
    url = f"http://127.0.0.1:{server.server_address[1]}/{url_name}"
    return server, url, stats


# --------------------------------------------------------------------------- CDP over a pipe


class CDP:
    """Minimal Chrome DevTools protocol client over --remote-debugging-pipe (fd 3 / fd 4)."""

    def __init__(self, argv: list[str], log_path: Path):
        to_chrome_r, self._to_chrome_w = os.pipe()
        self._from_chrome_r, from_chrome_w = os.pipe()

        def child_fds():  # runs in the child before exec
            a, b = os.dup(to_chrome_r), os.dup(from_chrome_w)  # avoid clobbering when fds are 3/4
            os.dup2(a, 3)  # os.dup2 makes them inheritable
            os.dup2(b, 4)

        self._log = open(log_path, "wb")
        self.proc = subprocess.Popen(
            argv + ["--remote-debugging-pipe"],
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            preexec_fn=child_fds,
            close_fds=False,  # our own pipe ends are non-inheritable (PEP 446), fds 3/4 are
            start_new_session=True,
        )
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._buf = b""
        self._id = 0
        self.events: list[dict] = []

    def _read_msg(self, deadline: float) -> dict:
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no answer from chromium")
            ready, _, _ = select.select([self._from_chrome_r], [], [], left)
            if ready:
                chunk = os.read(self._from_chrome_r, 1 << 20)
                if not chunk:
                    raise EOFError("chromium closed the devtools pipe (did it crash?)")
                self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method: str, params: dict | None = None, session: str | None = None,
             timeout: float = 60.0) -> dict:
        self._id += 1
        mid = self._id
        msg = {"id": mid, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._to_chrome_w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read_msg(deadline)
            if reply.get("id") == mid:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)
            del self.events[:-200]

    def close(self) -> None:
        for fd in (self._to_chrome_w, self._from_chrome_r):
            try:
                os.close(fd)
            except OSError:
                pass
        self._log.close()


class Page:
    def __init__(self, cdp: CDP, session: str):
        self.cdp, self.s = cdp, session

    def __call__(self, method, params=None, timeout=60.0):
        return self.cdp.send(method, params, session=self.s, timeout=timeout)

    def js(self, expr: str):
        r = self("Runtime.evaluate", {"expression": expr, "returnByValue": True})
        if "exceptionDetails" in r:
            return None
        return r.get("result", {}).get("value")

    def key(self, key: str, code: str, vk: int, modifiers: int = 0, text: str | None = None):
        down = {"type": "keyDown", "key": key, "code": code, "modifiers": modifiers,
                "windowsVirtualKeyCode": vk, "nativeVirtualKeyCode": vk}
        if text is not None:
            down["text"] = text
        self("Input.dispatchKeyEvent", down)
        self("Input.dispatchKeyEvent", {**down, "type": "keyUp", "text": ""})

    def frames(self) -> int:
        return int(self.js("window.__rafFrames || 0") or 0)

    def settle_input(self, frames: int = 4, at_least: float = 1.0, timeout: float = 30.0):
        """Give the (slow, software-rendered) viewer time to handle the last input: wait until
        the page has painted `frames` more animation frames, and at least `at_least` seconds."""
        start, t0 = self.frames(), time.monotonic()
        while time.monotonic() - t0 < timeout:
            time.sleep(0.25)
            if self.frames() - start >= frames and time.monotonic() - t0 >= at_least:
                return
        log(f"warning: the page painted only {self.frames() - start} frames in {timeout:.0f}s")

    def mouse(self, typ: str, x: float, y: float, **kw):
        self("Input.dispatchMouseEvent", {"type": typ, "x": x, "y": y, **kw})

    def screenshot(self, clip: dict | None = None) -> bytes:
        params = {"format": "png", "captureBeyondViewport": False}
        if clip:
            params["clip"] = {**clip, "scale": 1}
        return base64.b64decode(self("Page.captureScreenshot", params, timeout=120)["data"])


# --------------------------------------------------------------------------- main
