"""Stage 6: atomic write. Every file is written to a temporary name in the
target folder and renamed into place only after all of them rendered, so an
interrupted or failed build never leaves a half-written file behind."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path


def write_all(out_dir: Path, files: dict[str, str]) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    staged = []
    try:
        for name in sorted(files):
            fd, tmp = tempfile.mkstemp(prefix="." + name + ".", dir=out_dir)
            with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(files[name])
                fh.flush()
                os.fsync(fh.fileno())
            staged.append((tmp, out_dir / name))
        written = []
        for tmp, final in staged:
            # Unchanged files keep their mtime so make does not rebuild them.
            if final.exists() and final.read_bytes() == Path(tmp).read_bytes():
                os.unlink(tmp)
            else:
                os.replace(tmp, final)
            written.append(final)
        return written
    except BaseException:
        for tmp, _ in staged:
            if os.path.exists(tmp):
                os.unlink(tmp)
        raise
