"""Connection strings -> non-blocking byte transports (UDP in/out, TCP client, serial).

pymavlink's ``mavudp`` answers whoever spoke last, which breaks several vehicles on
one port; these transports keep every peer's address so frames for a vehicle go
to the address its sysid was heard from. Nothing listens beyond loopback unless
the string says so: ``udpin://:14540`` binds 127.0.0.1, only ``udpin://0.0.0.0:14540``
binds every interface.
"""

from __future__ import annotations

import errno
import socket
from collections.abc import Callable
from dataclasses import dataclass

Addr = tuple[str, int] | str
LOOPBACK = "127.0.0.1"
_UDP_MAX = 65535
_RCVBUF = 1 << 22  # room for telemetry bursts of several vehicles between two polls


@dataclass(frozen=True)
class Endpoint:
    """A parsed connection string. kind: 'udpin' | 'udpout' | 'tcp' | 'serial'."""

    kind: str
    host: str = ""
    port: int = 0
    device: str = ""
    baud: int = 0

    @property
    def key(self) -> str:
        """Identity of the local resource (two strings with one key share a socket)."""
        if self.kind == "serial":
            return f"serial:{self.device}"
        return f"{self.kind}:{self.host}:{self.port}"

    def __str__(self) -> str:
        if self.kind == "serial":
            return f"{self.device}:{self.baud}"
        return f"{self.kind}://{self.host}:{self.port}"


def _host_port(rest: str, url: str, where: str) -> tuple[str, int]:
    host, sep, port_s = rest.rpartition(":")
    if not sep or not port_s.isdigit() or not 0 < int(port_s) < 65536:
        raise ValueError(f"{where}: bad port in connection string {url!r}")
    return host, int(port_s)


def parse_url(url: str, where: str = "url") -> Endpoint:
    """Parse ``udpin://host:port``, ``udpout://host:port``, ``tcp://host:port``,
    ``serial:///dev/ttyUSB0:921600`` or ``/dev/ttyUSB0:921600`` (pymavlink's
    ``udpin:host:port`` spelling is accepted too)."""
    if not isinstance(url, str) or not url.strip():
        raise ValueError(f"{where}: empty connection string")
    s = url.strip()
    if s.startswith("serial://"):
        s = s[len("serial://"):]
    if s.startswith("/") or s.upper().startswith("COM"):
        dev, sep, baud_s = s.rpartition(":")
        if not sep or not baud_s.isdigit() or int(baud_s) <= 0:
            raise ValueError(f"{where}: serial connection string needs a baud rate, "
                             f"e.g. /dev/ttyUSB0:921600, got {url!r}")
        return Endpoint("serial", device=dev, baud=int(baud_s))
    scheme, sep, rest = s.partition(":")
    if not sep or scheme not in ("udpin", "udpout", "tcp"):
        raise ValueError(f"{where}: unknown connection string {url!r} "
                         "(use udpin://, udpout://, tcp:// or /dev/...:baud)")
    rest = rest[2:] if rest.startswith("//") else rest
    host, port = _host_port(rest, url, where)
    if scheme == "udpin":
        host = host or LOOPBACK
    elif not host:
        raise ValueError(f"{where}: {scheme} needs a host in {url!r}")
    return Endpoint(scheme, host=host, port=port)


class Transport:
    """Non-blocking datagram-or-stream pipe. ``recv`` returns what is pending now."""

    is_stream = False
    default_peer: Addr | None = None

    def __init__(self, endpoint: Endpoint) -> None:
        self.endpoint = endpoint
        self.send_errors = 0
        self.closed = False

    def fileno(self) -> int:
        raise NotImplementedError

    def recv(self, limit: int) -> list[tuple[bytes, Addr]]:
        raise NotImplementedError

    def send(self, data: bytes, peer: Addr | None) -> bool:
        raise NotImplementedError

    def close(self) -> None:
        self.closed = True


class _SocketTransport(Transport):
    """A transport over one socket, ``self.sock`` (UDP and TCP share its send and close)."""

    sock: socket.socket

    def fileno(self) -> int:
        return self.sock.fileno()

    def _sent(self, send: Callable[..., object], *args: object) -> bool:
        """Run one socket send; an OSError counts in ``send_errors`` and reads as not sent."""
        try:
            send(*args)
            return True
        except OSError:
            self.send_errors += 1
            return False

    def close(self) -> None:
        super().close()
        self.sock.close()


class _UdpTransport(_SocketTransport):
    def __init__(self, endpoint: Endpoint, sock: socket.socket) -> None:
        super().__init__(endpoint)
        self.sock = sock
        self.sock.setblocking(False)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, _RCVBUF)

    def recv(self, limit: int) -> list[tuple[bytes, Addr]]:
        out: list[tuple[bytes, Addr]] = []
        while len(out) < limit:
            try:
                data, addr = self.sock.recvfrom(_UDP_MAX)
            except (BlockingIOError, InterruptedError):
                break
            except OSError as e:  # ICMP errors surface here on some stacks
                if e.errno in (errno.ECONNREFUSED, errno.ECONNRESET):
                    continue
                raise
            if self._accept(addr):
                out.append((data, (addr[0], addr[1])))
        return out

    def _accept(self, addr: tuple[str, int]) -> bool:
        return True

    def send(self, data: bytes, peer: Addr | None) -> bool:
        if peer is None or isinstance(peer, str):
            return False
        return self._sent(self.sock.sendto, data, peer)


class UdpIn(_UdpTransport):
    """Bind host:port and answer each peer at the address it was heard from."""

    def __init__(self, endpoint: Endpoint) -> None:
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.bind((endpoint.host, endpoint.port))
        except OSError as e:
            sock.close()
            raise OSError(f"cannot listen on {endpoint}: {e.strerror}") from e
        super().__init__(endpoint, sock)

    @property
    def local_address(self) -> tuple[str, int]:
        return self.sock.getsockname()


class UdpOut(_UdpTransport):
    """Send to a fixed host:port from one ephemeral port (PX4 locks onto the first
    peer it hears), accepting datagrams from that address only."""

    def __init__(self, endpoint: Endpoint) -> None:
        try:
            infos = socket.getaddrinfo(endpoint.host, endpoint.port, socket.AF_INET,
                                       socket.SOCK_DGRAM)
        except socket.gaierror as e:
            raise OSError(f"cannot resolve {endpoint}: {e}") from e
        dest = infos[0][4]
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        loopback = dest[0].startswith("127.")
        sock.bind((LOOPBACK if loopback else "", 0))
        super().__init__(endpoint, sock)
        self.default_peer = (dest[0], dest[1])

    def _accept(self, addr: tuple[str, int]) -> bool:
        return (addr[0], addr[1]) == self.default_peer


class TcpClient(_SocketTransport):
    """A TCP connection to host:port (a stream: frames may straddle reads)."""

    is_stream = True

    def __init__(self, endpoint: Endpoint, connect_timeout_s: float) -> None:
        super().__init__(endpoint)
        try:
            self.sock = socket.create_connection((endpoint.host, endpoint.port),
                                                 timeout=connect_timeout_s)
        except OSError as e:
            raise OSError(f"cannot connect to {endpoint}: {e}") from e
        self.sock.setblocking(False)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.default_peer = str(endpoint)

    def recv(self, limit: int) -> list[tuple[bytes, Addr]]:
        out: list[tuple[bytes, Addr]] = []
        while not self.closed and len(out) < limit:
            try:
                data = self.sock.recv(_UDP_MAX)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self.close()
                break
            if not data:
                self.close()
                break
            out.append((data, str(self.endpoint)))
        return out

    def send(self, data: bytes, peer: Addr | None) -> bool:
        if self.closed:
            return False
        return self._sent(self.sock.sendall, data)


class SerialPort(Transport):
    """A serial device (pyserial), read without blocking."""

    is_stream = True

    def __init__(self, endpoint: Endpoint) -> None:
        super().__init__(endpoint)
        try:
            import serial  # pyserial comes with pymavlink/MAVProxy installs
        except ImportError as e:
            raise OSError(f"{endpoint}: pyserial is not installed") from e
        try:
            self.port = serial.Serial(endpoint.device, endpoint.baud, timeout=0,
                                      write_timeout=0)
        except (serial.SerialException, ValueError) as e:
            raise OSError(f"cannot open {endpoint}: {e}") from e
        self.default_peer = str(endpoint)

    def fileno(self) -> int:
        return self.port.fileno()

    def recv(self, limit: int) -> list[tuple[bytes, Addr]]:
        n = self.port.in_waiting
        return [(self.port.read(n), str(self.endpoint))] if n else []

    def send(self, data: bytes, peer: Addr | None) -> bool:
        try:
            self.port.write(data)
            return True
        except Exception:  # pyserial raises SerialTimeoutException on a full buffer
            self.send_errors += 1
            return False

    def close(self) -> None:
        super().close()
        self.port.close()


def open_transport(endpoint: Endpoint, connect_timeout_s: float) -> Transport:
    """Open the transport a parsed connection string names (OSError with the endpoint)."""
    if endpoint.kind == "udpin":
        return UdpIn(endpoint)
    if endpoint.kind == "udpout":
        return UdpOut(endpoint)
    if endpoint.kind == "tcp":
        return TcpClient(endpoint, connect_timeout_s)
    return SerialPort(endpoint)


def udp_ports_free(base: int, count: int, host: str = "127.0.0.1") -> bool:
    """Whether ports base .. base + count - 1 all bind for UDP on ``host`` (released again:
    another process may take one before the caller binds it, so callers retry)."""
    socks = []
    try:
        for port in range(base, base + count):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            socks.append(s)
            s.bind((host, port))
    except OSError:
        return False
    finally:
        for s in socks:
            s.close()
    return True


# PX4 SITL's and MAVLink's usual ports (14540.., 14550, 14580.., 18570..) lie in here; a
# test drawing one would meet a PX4 or a default mission started beside it.
MAVLINK_DEFAULT_PORTS = (14000, 19000)


def _ephemeral_port_floor() -> int:
    """The lowest port the kernel hands out to sockets bound to port 0 (Linux's
    ip_local_port_range; 32768 where it cannot be read)."""
    try:
        with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
            return int(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return 32768


def free_udp_port_bases(count: int, span: int = 1) -> list[int]:
    """``count`` bases of ``span`` consecutive free loopback UDP ports, far apart, drawn at
    random below the kernel's ephemeral range: a port in that range can be taken between
    this probe and the caller's bind by any socket bound to port 0 (a client's, a
    resolver's), which once failed a CI run. Several processes probing at once rarely
    meet; callers that bind later leave room for ``base + 1000`` too."""
    import os
    import random
    import time

    high = max(_ephemeral_port_floor(), 12000) - 1000 - span
    rng = random.Random(os.getpid() ^ time.monotonic_ns())
    out: list[int] = []
    while len(out) < count:
        base = rng.randrange(10000, high)
        if base + span > MAVLINK_DEFAULT_PORTS[0] and base < MAVLINK_DEFAULT_PORTS[1]:
            continue
        if any(abs(base - b) <= span for b in out):
            continue
        if udp_ports_free(base, span):
            out.append(base)
    return out
