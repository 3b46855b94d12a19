"""Stage 6: atomic write of a whole set of files: afterwards the target
folder holds either all the old files or all the new ones.

1. Every file is written to a temporary name in the target folder and
   flushed to disk; a failure here leaves the folder as it was.
2. Each changed file's old version is kept under a hard link (a backup
   name), then the new one is renamed over it.
3. If any rename fails, the files already replaced get their old version
   back (renamed from the backup) and files that did not exist before are
   removed, so a failure on the second file of the set does not leave the
   first one new. Then the temporary and backup names are removed.

Unchanged files are not touched at all, so that make does not rebuild
what depends on them. A power cut between two renames is the one case
this cannot cover (that would take swapping a whole folder through a
symbolic link, which would change where the generated files live).
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path


class WriteError(OSError):
    """A file of the set could not be written; nothing of the set was."""

    def __init__(self, path: Path, reason: str):
        super().__init__(reason)
        self.path, self.reason = path, reason


def _stage(out_dir: Path, name: str, text: str | bytes) -> str:
    fd, tmp = tempfile.mkstemp(prefix="." + name + ".", dir=out_dir)
    try:
        with (os.fdopen(fd, "wb") if isinstance(text, bytes)
              else os.fdopen(fd, "w", encoding="utf-8", newline="\n")) as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
    except BaseException:
        os.unlink(tmp)
        raise
    return tmp


def _backup(out_dir: Path, final: Path) -> str:
    """A second name for final's current contents (a hard link: no copy)."""
    fd, bak = tempfile.mkstemp(prefix="." + final.name + ".old.", dir=out_dir)
    os.close(fd)
    os.unlink(bak)
    try:
        os.link(final, bak)
    except OSError:  # a file system without hard links: copy instead
        Path(bak).write_bytes(final.read_bytes())
    return bak


def _sync_dir(out_dir: Path) -> None:
    try:
        fd = os.open(out_dir, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # some file systems cannot sync a folder; the renames stand
    finally:
        os.close(fd)


def write_all(out_dir: Path, files: dict[str, str | bytes]) -> list[Path]:
    """Write files (name -> text, or bytes for a binary file) into out_dir, all or none; WriteError
    names the file that failed."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WriteError(out_dir, exc.strerror or str(exc)) from exc
    staged: list[tuple[str, Path]] = []
    backups: dict[Path, str | None] = {}  # replaced file -> its old version (None: it was new)
    current = out_dir
    try:
        for name in sorted(files):
            current = out_dir / name
            staged.append((_stage(out_dir, name, files[name]), current))
        written = []
        for tmp, final in staged:
            current = final
            if final.is_file() and final.read_bytes() == Path(tmp).read_bytes():
                os.unlink(tmp)
            else:
                backups[final] = _backup(out_dir, final) if final.exists() else None
                os.replace(tmp, final)
            written.append(final)
        _sync_dir(out_dir)
        return written
    except BaseException as exc:
        for final, bak in backups.items():
            try:
                if bak is not None:
                    os.replace(bak, final)
                elif final.exists():
                    os.unlink(final)
            except OSError:
                pass  # keep restoring the others; the first error is reported
        if isinstance(exc, OSError) and not isinstance(exc, WriteError):
            raise WriteError(current, exc.strerror or str(exc)) from exc
        raise
    finally:
        for tmp, _ in staged:
            if os.path.exists(tmp):
                os.unlink(tmp)
        for bak in backups.values():
            if bak is not None and os.path.exists(bak):
                os.unlink(bak)
