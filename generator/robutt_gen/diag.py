"""Diagnostics: every problem in the input is gathered, then reported at once.

Messages read `file:line: error: text` (GCC style), so editors can jump to them;
`file: error: text` when the problem is the file as a whole (no line).
"""
from __future__ import annotations

import difflib
import sys
from dataclasses import dataclass, field


@dataclass(frozen=True, order=True)
class Diagnostic:
    file: str
    line: int
    severity: str  # "error" or "warning"
    message: str

    def __str__(self) -> str:
        if self.line <= 0:  # the file as a whole: `file: error: ...`, as docs/errors.md says
            return f"{self.file}: {self.severity}: {self.message}"
        return f"{self.file}:{self.line}: {self.severity}: {self.message}"


class KbError(Exception):
    """Raised after a stage when errors were gathered; carries them all."""

    def __init__(self, diags: list[Diagnostic]):
        super().__init__("\n".join(str(d) for d in diags))
        self.diags = diags


@dataclass
class Diagnostics:
    items: list[Diagnostic] = field(default_factory=list)

    def error(self, file: str, line: int | None, message: str) -> None:
        self.items.append(Diagnostic(file, line or 0, "error", message))

    def warning(self, file: str, line: int | None, message: str) -> None:
        self.items.append(Diagnostic(file, line or 0, "warning", message))

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "error"]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "warning"]

    def raise_if_errors(self) -> None:
        if self.errors:
            raise KbError(sorted(self.errors))

    def print_warnings(self, stream=sys.stderr) -> None:
        for d in sorted(self.warnings):
            print(d, file=stream)


def suggest(name: str, known) -> str:
    """' (known: a, b, c; did you mean 'x'?)' for unknown-name errors."""
    known = sorted(known)
    text = f" (defined: {', '.join(known)})" if known else " (none are defined)"
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.5)
    if close:
        text = text[:-1] + f"; did you mean '{close[0]}'?)"
    return text
