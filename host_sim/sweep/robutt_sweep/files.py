"""files.py - atomic writes (a file is either the old one or the whole new
one), with the knowledge compiler's own temp-file-and-rename writer."""
from __future__ import annotations

from pathlib import Path

from robutt_gen.plot import _write


def write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    _write(path, text.encode("utf-8"))
