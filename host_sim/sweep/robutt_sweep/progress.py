"""progress.py - a progress bar with the rate and an ETA, on stderr.

On a terminal it redraws one line; elsewhere (make, CI logs) it prints a line
at every tenth of the work, so logs stay short.
"""
from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, label: str = "fields", stream=None, width: int = 30):
        self.total, self.label, self.width = total, label, width
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.monotonic()
        self.done = 0
        self._next_decile = 1

    def line(self) -> str:
        el = time.monotonic() - self.t0
        rate = self.done / el if el > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("inf")
        fill = int(self.width * self.done / self.total) if self.total else self.width
        eta_s = f"{eta:.0f} s" if eta != float("inf") else "-"
        return (f"[{'#' * fill}{'.' * (self.width - fill)}] {self.done}/{self.total} {self.label}"
                f"  {rate:.1f}/s  ETA {eta_s}")

    def update(self, n: int = 1) -> None:
        self.done += n
        if self.tty:
            self.stream.write("\r" + self.line())
            self.stream.flush()
        elif self.total and self.done * 10 >= self._next_decile * self.total:
            while self.done * 10 >= self._next_decile * self.total:
                self._next_decile += 1
            self.stream.write(self.line() + "\n")
            self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
