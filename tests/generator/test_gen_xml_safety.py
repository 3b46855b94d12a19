"""Hostile XML: an XXE entity or an external DTD is refused, never resolved.

"Refused" is not enough: the file the entity names must never be opened.
The test watches that file with inotify (IN_OPEN | IN_ACCESS) while
robutt-gen runs, and first proves that the watch does see an open. The
secret file holds exactly the text that would make the base valid, so if
the entity were expanded the build would succeed and write tables.
"""
from __future__ import annotations

import ctypes
import os
import time

import pytest

from genlib import robutt_gen, variant

IN_ACCESS, IN_OPEN, IN_NONBLOCK = 0x1, 0x20, 0o4000
LAUGHS = "DOCTYPE is not allowed: knowledge files never use DTDs or entities"


class Watch:
    def __init__(self, path):
        self.libc = ctypes.CDLL(None, use_errno=True)
        self.fd = self.libc.inotify_init1(IN_NONBLOCK)
        if self.fd < 0:
            pytest.skip("inotify is not available")
        wd = self.libc.inotify_add_watch(self.fd, os.fsencode(str(path)), IN_OPEN | IN_ACCESS)
        assert wd >= 0

    def events(self) -> int:
        try:
            return len(os.read(self.fd, 65536))
        except BlockingIOError:
            return 0

    def close(self):
        os.close(self.fd)


def _xxe_base(tmp_path, secret, decl, use):
    return variant(tmp_path, "xxe", subs=[
        ("robot_input.xml", '<?xml version="1.0"?>\n<robot_input>',
         f'<?xml version="1.0"?>\n<!DOCTYPE robot_input [\n  {decl}\n]>\n<robot_input>'),
        ("robot_input.xml", "<c>135</c></E>", f"<c>{use}</c></E>")])


@pytest.mark.parametrize("form", ["entity", "parameter_entity", "external_dtd"])
def test_xxe_never_reads_the_file(form, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("135")
    uri = f"file://{secret}"
    if form == "entity":
        kb = _xxe_base(tmp_path, secret, f'<!ENTITY x SYSTEM "{uri}">', "&x;")
    elif form == "parameter_entity":
        kb = _xxe_base(tmp_path, secret, f'<!ENTITY % p SYSTEM "{uri}"> %p;', "135")
    else:
        kb = variant(tmp_path, "xxe", subs=[
            ("robot_input.xml", '<?xml version="1.0"?>\n<robot_input>',
             f'<?xml version="1.0"?>\n<!DOCTYPE robot_input SYSTEM "{uri}">\n<robot_input>')])
    w = Watch(secret)
    try:
        assert w.events() == 0
        secret.read_text()  # the watch works: a read is seen
        assert w.events() > 0
        out = tmp_path / "out"
        res = robutt_gen("build", kb, "-o", out)
        time.sleep(0.05)
        assert w.events() == 0, "robutt-gen opened the file an external entity names"
    finally:
        w.close()
    assert res.returncode == 2
    assert f"{kb}/robot_input.xml:2: error: {LAUGHS}" in res.stderr.splitlines()
    assert not out.exists()


def test_billion_laughs_is_refused_quickly(tmp_path):
    """Nine levels of ten: 10^9 'lol's if anything expanded them."""
    ents = ['<!ENTITY l0 "lol">'] + [f'<!ENTITY l{i} "{("&l%d;" % (i - 1)) * 10}">' for i in range(1, 10)]
    kb = _xxe_base(tmp_path, None, "\n  ".join(ents), "&l9;")
    t0 = time.monotonic()
    res = robutt_gen("check", kb, timeout=60)
    assert time.monotonic() - t0 < 30
    assert res.returncode == 2
    assert res.stderr.splitlines() == [f"{kb}/robot_input.xml:2: error: {LAUGHS}",
                                       "robutt-gen: 1 error; nothing written"]


def test_environment_files_are_parsed_as_safely(tmp_path):
    """`eval` reads the environment with the same parser."""
    secret = tmp_path / "secret.txt"
    secret.write_text("100")
    env = tmp_path / "env.xml"
    env.write_text(f'<?xml version="1.0"?>\n<!DOCTYPE object [\n<!ENTITY d SYSTEM "file://{secret}">\n]>\n'
                   "<object><target><distance>&d;</distance><heading>0</heading></target></object>\n")
    from genlib import SMALL
    res = robutt_gen("eval", SMALL, env)
    assert res.returncode == 2
    assert res.stderr.splitlines() == [f"{env}:2: error: {LAUGHS}"]
    assert res.stdout == ""


def test_oversized_file_is_refused(tmp_path):
    """A knowledge file above 4 MiB is refused before it is parsed."""
    pad = "<!--" + "x" * (4 * 1024 * 1024) + "-->\n"
    kb = variant(tmp_path, "big", subs=[("rules.xml", "<rules>", pad + "<rules>")])
    size = (kb / "rules.xml").stat().st_size
    res = robutt_gen("check", kb)
    assert res.returncode == 2
    assert res.stderr.splitlines()[0] == f"{kb}/rules.xml: error: file is {size} bytes; the limit is 4194304"


def test_doctype_after_comments_is_found_with_its_line(tmp_path):
    """The pre-parse scan walks the whole prolog, not only its first line."""
    kb = variant(tmp_path, "late", subs=[
        ("rules.xml", '<?xml version="1.0"?>\n', '<?xml version="1.0"?>\n<!-- one -->\n<!-- two\n -->\n'
         '<!DOCTYPE rules [<!ENTITY e "x">]>\n')])
    res = robutt_gen("check", kb)
    assert res.returncode == 2
    assert res.stderr.splitlines() == [f"{kb}/rules.xml:5: error: {LAUGHS}", "robutt-gen: 1 error; nothing written"]
