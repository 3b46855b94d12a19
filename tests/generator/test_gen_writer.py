"""The generated set is written atomically as a whole (writer.py): after a
failed build the output folder holds all the old files, after a good one
all the new ones; never a mix, never a temporary name left behind."""
from __future__ import annotations

import os

import pytest

from genlib import SMALL, robutt_gen, variant
from robutt_gen import writer

OLD = {"a.h": "old a\n", "b.c": "old b\n", "c.c": "old c\n"}
NEW = {"a.h": "new a\n", "b.c": "new b\n", "c.c": "new c\n"}


def _folder(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    for name, text in OLD.items():
        (out / name).write_text(text)
    return out


def _contents(out):
    return {p.name: p.read_text() for p in sorted(out.iterdir())}


def _fail_on_call(monkeypatch, fn_name, n):
    """Make os.<fn_name> raise on its n-th call (1-based)."""
    real = getattr(os, fn_name)
    calls = []

    def flaky(*a, **k):
        calls.append(a)
        if len(calls) == n:
            raise OSError(28, "No space left on device")
        return real(*a, **k)

    monkeypatch.setattr(os, fn_name, flaky)
    return calls


def test_failure_on_the_second_rename_keeps_every_old_file(tmp_path, monkeypatch):
    out = _folder(tmp_path)
    _fail_on_call(monkeypatch, "replace", 2)
    with pytest.raises(writer.WriteError) as e:
        writer.write_all(out, NEW)
    monkeypatch.undo()
    assert e.value.path == out / "b.c"
    assert _contents(out) == OLD  # a.h was already new: it got its old text back


def test_failure_on_the_second_file_removes_a_first_file_that_was_new(tmp_path, monkeypatch):
    out = tmp_path / "fresh"
    _fail_on_call(monkeypatch, "replace", 2)
    with pytest.raises(writer.WriteError):
        writer.write_all(out, NEW)
    monkeypatch.undo()
    assert _contents(out) == {}


def test_failure_while_staging_the_second_file_touches_nothing(tmp_path, monkeypatch):
    out = _folder(tmp_path)
    _fail_on_call(monkeypatch, "fsync", 2)
    with pytest.raises(writer.WriteError):
        writer.write_all(out, NEW)
    monkeypatch.undo()
    assert _contents(out) == OLD


def test_success_writes_all_and_keeps_unchanged_files_untouched(tmp_path):
    out = _folder(tmp_path)
    os.utime(out / "a.h", (1_000_000_000, 1_000_000_000))
    writer.write_all(out, dict(NEW, **{"a.h": OLD["a.h"]}))
    assert _contents(out) == dict(NEW, **{"a.h": OLD["a.h"]})
    assert (out / "a.h").stat().st_mtime == 1_000_000_000


def test_build_that_fails_on_its_second_file_leaves_the_old_build(tmp_path, monkeypatch):
    """robutt-gen build (in-process, as a user runs it): the first build
    writes robutt_kb.c, .h and robutt_kb_image.c; a second build of a
    changed base fails when renaming its second file and must leave every
    file of the first."""
    from robutt_gen import cli
    out = tmp_path / "gen"
    assert cli.main(["build", str(SMALL), "-o", str(out)]) == 0
    first = _contents(out)
    assert sorted(first) == ["robutt_kb.c", "robutt_kb.h", "robutt_kb_image.c"]
    kb = variant(tmp_path, "changed", subs=[("rules.xml", "<speed>stop</speed>", "<speed>slow</speed>")])
    _fail_on_call(monkeypatch, "replace", 2)
    assert cli.main(["build", str(kb), "-o", str(out)]) == 1
    monkeypatch.undo()
    assert _contents(out) == first
    assert robutt_gen("build", kb, "-o", out).returncode == 0
    assert _contents(out) != first


def test_unwritable_output_is_a_file_error(tmp_path):
    (tmp_path / "gen").write_text("a file where the folder should be\n")
    res = robutt_gen("build", SMALL, "-o", tmp_path / "gen")
    assert res.returncode == 1
    assert res.stderr.splitlines() == [f"{tmp_path / 'gen'}: error: cannot write: File exists"]
