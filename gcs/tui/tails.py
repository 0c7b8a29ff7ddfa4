"""New bytes and new complete lines of files that are being written."""

from __future__ import annotations

from pathlib import Path


class ByteTail:
    """New bytes of a growing file since the last read."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.offset = 0

    def read(self) -> tuple[bytes, bool]:
        """(new bytes, restarted): restarted when the file shrank under us."""
        try:
            size = self.path.stat().st_size
        except FileNotFoundError:
            return b"", False
        restarted = size < self.offset
        if restarted:
            self.offset = 0
        if size == self.offset:
            return b"", restarted
        with self.path.open("rb") as f:
            f.seek(self.offset)
            data = f.read(size - self.offset)
        self.offset += len(data)
        return data, restarted


class LineTail:
    """Complete lines appended to a text file (the partial last one is kept)."""

    def __init__(self, path: Path) -> None:
        self._bytes = ByteTail(path)
        self._partial = b""
        self.restarted = False

    def lines(self) -> list[str]:
        data, restarted = self._bytes.read()
        self.restarted = restarted
        if restarted:
            self._partial = b""
        data = self._partial + data
        *complete, self._partial = data.split(b"\n")
        return [ln.decode("utf-8", "replace").rstrip("\r") for ln in complete]
