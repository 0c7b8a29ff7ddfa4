"""The link fault injector: a UDP proxy between a ground station and a vehicle.

Two sockets: ``listen`` faces the ground station, a second one (bound at
``forward_bind``) faces the vehicle at ``forward``. Uplink datagrams (ground ->
vehicle) and downlink datagrams (vehicle -> ground) each pass through their own
``FaultChannel``. One ``pump(now)`` reads what has arrived (stamping it with
``now``) and sends what is due by ``now``:

- lockstep: the caller owns an external clock (anything with ``.now()``, e.g. the
  bridge's simulated time) and calls ``pump()`` once per step; the result is
  exact and deterministic for a seed (given the same arrivals per pump);
- wall clock: ``start()`` runs a thread that sleeps in ``select`` until a socket
  is readable or the next datagram is due, then pumps.

It never raises on traffic: bad, empty or huge datagrams are only bytes to it,
and socket errors are counted (``send_errors``) rather than raised.

For a lockstep simulator, whose time synchronisation is not part of the emulated
link, the caller may pass ``observer(direction, data)`` (sees every arrival before
any fault) and ``exempt(direction, data)`` (True: the datagram bypasses the faults
and goes out in the same pump, glued behind that pump's due datagrams of its
direction, so the receiver reads them together and in order).
"""

from __future__ import annotations

import math
import select
import socket
import threading
from collections.abc import Callable, Iterable

from ..clock import Clock, ElapsedClock
from .channel import FaultChannel
from .config import DIRECTIONS, DOWNLINK, UPLINK, Address, ProxyConfig
from .counters import FaultCounters

# Largest UDP datagram the OS can deliver; a smaller buffer would truncate.
_RECV_BUFFER = 65535


class LinkFaultProxy:
    """UDP proxy applying ``config.uplink`` and ``config.downlink`` faults.

    ``clock`` defaults to an ``ElapsedClock``. Sockets are bound in the constructor
    (so ``listen_address`` is known at once, also with port 0); ``close()`` (or
    leaving a ``with`` block) stops the thread, closes them and drops what is
    still queued. Thread-safe: ``pump``, ``counters`` and ``stop`` may be called
    from any thread.
    """

    def __init__(self, config: ProxyConfig, clock: Clock | None = None, *,
                 observer: Callable[[str, bytes], None] | None = None,
                 exempt: Callable[[str, bytes], bool] | None = None) -> None:
        if not isinstance(config, ProxyConfig):
            raise ValueError(f"config: must be a ProxyConfig, got {config!r}")
        if clock is not None and not callable(getattr(clock, "now", None)):
            raise ValueError(f"clock: must have a now() method, got {clock!r}")
        self.config = config
        self.clock: Clock = clock if clock is not None else ElapsedClock()
        self.channels = {
            UPLINK: FaultChannel(config.uplink, config.max_queue, salt=0),
            DOWNLINK: FaultChannel(config.downlink, config.max_queue, salt=1),
        }
        self.stray = 0  # datagrams on the vehicle socket from someone else
        self.observer, self.exempt = observer, exempt
        self.exempted = 0  # datagrams passed untouched by ``exempt``
        self._exempt_queue: dict[str, list[bytes]] = {UPLINK: [], DOWNLINK: []}
        self.discarded_at_stop = 0
        self._ground_peer: Address | None = None
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._closed = False
        self._ground_sock = self._bind(config.listen, "listen")
        try:
            self._vehicle_sock = self._bind(config.forward_bind, "forward_bind")
        except BaseException:
            self._ground_sock.close()
            raise

    @staticmethod
    def _bind(address: Address, name: str) -> socket.socket:
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.bind(address)
        except OSError as exc:
            sock.close()
            raise OSError(exc.errno, f"{name}: cannot bind {address[0]}:{address[1]}: "
                          f"{exc.strerror}") from None
        sock.setblocking(False)
        return sock

    @property
    def listen_address(self) -> Address:
        """Where ground stations send (the bound ``listen`` address)."""
        return self._ground_sock.getsockname()

    @property
    def vehicle_side_address(self) -> Address:
        """The address the vehicle hears the proxy from."""
        return self._vehicle_sock.getsockname()

    @property
    def ground_peer(self) -> Address | None:
        """Where downlink goes: ``config.ground`` or the last ground peer heard."""
        return self.config.ground or self._ground_peer

    def counters(self) -> dict[str, FaultCounters]:
        """Snapshot per direction, ``{"uplink": ..., "downlink": ...}``."""
        with self._lock:
            return {name: self.channels[name].counters.copy() for name in DIRECTIONS}

    def next_due(self) -> float | None:
        with self._lock:
            times = [t for c in self.channels.values() if (t := c.next_due()) is not None]
        return min(times) if times else None

    def pump(self, now: float | None = None, send: Iterable[str] = DIRECTIONS) -> int:
        """Read what has arrived, stamp it ``now`` (default ``clock.now()``), send
        what is due by ``now`` in the directions ``send``. Never blocks. Returns the
        number of copies sent."""
        with self._lock:
            if self._closed:
                return 0
            raw = self.clock.now() if now is None else now
            try:
                now = float(raw)
            except (TypeError, ValueError):
                now = math.nan
            if not math.isfinite(now):
                raise ValueError(f"now: must be a finite time in seconds, got {raw!r}")
            self._read(self._ground_sock, now, from_ground_socket=True)
            self._read(self._vehicle_sock, now, from_ground_socket=False)
            send = tuple(send)
            sent = 0
            if UPLINK in send:
                sent += self._send_due(UPLINK, now, self._vehicle_sock, self.config.forward)
            if DOWNLINK in send:
                sent += self._send_due(DOWNLINK, now, self._ground_sock, self.ground_peer)
            return sent

    def _submit(self, direction: str, data: bytes, now: float) -> None:
        if self.observer is not None:
            self.observer(direction, data)
        if self.exempt is not None and self.exempt(direction, data):
            self.exempted += 1
            self._exempt_queue[direction].append(data)
        else:
            self.channels[direction].submit(data, now)

    def _read(self, sock: socket.socket, now: float, from_ground_socket: bool) -> None:
        vehicle = self.config.forward
        for _ in range(self.config.read_batch):
            try:
                data, source = sock.recvfrom(_RECV_BUFFER)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                # e.g. ICMP port unreachable from an earlier send: not an arrival.
                continue
            if source == vehicle:
                self._submit(DOWNLINK, data, now)
            elif from_ground_socket:
                self._ground_peer = source
                self._submit(UPLINK, data, now)
            else:
                self.stray += 1

    def _send_due(self, direction: str, now: float, sock: socket.socket,
                  destination: Address | None) -> int:
        channel = self.channels[direction]
        sent = 0
        exempt, self._exempt_queue[direction] = self._exempt_queue[direction], []
        glued: list[bytes] = []
        for delivery in channel.pop_due(now):
            if destination is None:
                channel.counters.no_peer += 1
                continue
            if exempt:  # goes out with the exempt datagrams, in one piece
                glued.append(delivery.payload)
                channel.mark_sent(delivery)
                sent += 1
                continue
            try:
                sock.sendto(delivery.payload, destination)
            except OSError:
                # Full buffer, unreachable peer, oversize: the datagram is lost, as on a wire.
                channel.counters.send_errors += 1
                continue
            channel.mark_sent(delivery)
            sent += 1
        if exempt and destination is not None:
            try:
                sock.sendto(b"".join(glued + exempt), destination)
            except OSError:
                channel.counters.send_errors += 1
        return sent

    # -- wall-clock mode -------------------------------------------------------------

    def start(self) -> LinkFaultProxy:
        """Run the pump in a background thread until ``stop()``."""
        with self._lock:
            if self._closed:
                raise RuntimeError("proxy is closed")
            if self._thread is None:
                self._thread = threading.Thread(
                    target=self._run, name="link-fault-proxy", daemon=True
                )
                self._thread.start()
        return self

    def _run(self) -> None:
        socks = [self._ground_sock, self._vehicle_sock]
        while not self._stop.is_set():
            timeout = self.config.poll_s
            due = self.next_due()
            if due is not None:
                timeout = min(timeout, max(0.0, due - self.clock.now()))
            try:
                select.select(socks, [], [], timeout)
            except (OSError, ValueError):
                return  # sockets closed under us: we are stopping
            self.pump()

    def stop(self) -> None:
        """Stop the thread (if any), close the sockets, drop what is queued. Idempotent."""
        self._stop.set()
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join()
        with self._lock:
            if self._closed:
                return
            self._closed = True
            self.discarded_at_stop = sum(c.clear() for c in self.channels.values())
            self._ground_sock.close()
            self._vehicle_sock.close()

    close = stop

    def __enter__(self) -> LinkFaultProxy:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
