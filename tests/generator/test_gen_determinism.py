"""Same knowledge, same bytes: building twice, into different folders, and
from a copy of the base in another path gives identical files, with no
absolute path and no timestamp in them. Comments do not change the
output; a changed number does (and changes the fingerprint)."""
from __future__ import annotations

import re
import shutil

import pytest

from genlib import MARMOT, ROOT, SMALL, robutt_gen, synthetic_base, variant

STAMP = re.compile(r"\b(19|20)\d\d-\d\d-\d\d\b|\b\d\d:\d\d:\d\d\b")


def _build(kb, out, cwd=None):
    res = robutt_gen("build", kb, "-o", out, cwd=cwd)
    assert res.returncode == 0, res.stderr
    return {p.name: p.read_bytes() for p in sorted(out.iterdir())}


@pytest.mark.parametrize("base", ["small", "marmot", "synthetic_2000"])
def test_builds_are_byte_identical(base, tmp_path):
    kb = {"small": SMALL, "marmot": MARMOT}.get(base) or synthetic_base(tmp_path, 2000)
    a = _build(kb, tmp_path / "a")
    b = _build(kb, tmp_path / "deeper" / "b")
    elsewhere = tmp_path / "somewhere" / "else" / "kb"
    shutil.copytree(kb, elsewhere)
    c = _build(elsewhere, tmp_path / "c")
    d = _build("kb", tmp_path / "d", cwd=elsewhere.parent)   # a relative path
    assert a == b == c == d
    assert {"robutt_kb.h", "robutt_kb.c"} <= set(a)
    for name, data in a.items():
        text = data.decode()
        for path in (str(ROOT), str(tmp_path), "/tmp/", "/work/", "/home/"):
            assert path not in text, f"{name} holds the path {path}"
        assert not STAMP.search(text), f"{name} holds a date or time: {STAMP.search(text).group(0)}"


def test_comments_do_not_change_the_output(tmp_path):
    """Comments are dropped before the canonical form is hashed. (Whitespace
    and line numbers are kept: the C names each rule's line, and C14N keeps
    text nodes, so a comment on a line of its own does change the output.)"""
    kb = variant(tmp_path, "commented", subs=[
        ("rules.xml", "<rules>", "<rules><!-- a new comment -->"),
        ("robot_input.xml", "<robot_input>", "<robot_input><!-- and another -->")])
    assert _build(SMALL, tmp_path / "a") == _build(kb, tmp_path / "b")


def test_a_changed_number_changes_output_and_fingerprint(tmp_path):
    kb = variant(tmp_path, "moved", subs=[("robot_input.xml", "<c>100</c><d>300</d>", "<c>100</c><d>301</d>")])
    a, b = _build(SMALL, tmp_path / "a"), _build(kb, tmp_path / "b")
    fp = lambda files: re.search(rb'RB_KB_FINGERPRINT "([0-9a-f]{64})"', files["robutt_kb.h"]).group(1)  # noqa: E731
    assert fp(a) != fp(b)
    assert a["robutt_kb.c"] != b["robutt_kb.c"]


def test_rebuild_keeps_unchanged_files_untouched(tmp_path):
    """The writer does not rewrite identical files, so make does not
    recompile the C that depends on them."""
    out = tmp_path / "out"
    _build(SMALL, out)
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    _build(SMALL, out)
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")], "no temporary file left behind"
