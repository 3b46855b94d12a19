"""Inputs a hostile or careless user can give robutt-gen that once gave a
traceback, hung, or gave C that does not compile (issue 21, items 10 and
11). Each must be a clean `file: error: ...` (or, where the input is
legal, correct output), never a Python traceback or a hang."""
from __future__ import annotations

import os
import subprocess

import pytest

from genlib import HERE, MARMOT, ROOT, SMALL, env_xml, robutt_gen, variant
from test_gen_ccompile import RUNTIME, WARN, _includes, _run

NOT_REGULAR = "error: cannot read file: not a regular file (a device, FIFO or socket)"


def _no_traceback(res):
    assert "Traceback" not in res.stderr, res.stderr


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_eval_on_an_endless_device_is_refused(device):
    """/dev/zero once grew until MemoryError."""
    res = robutt_gen("eval", SMALL, device, timeout=30)
    _no_traceback(res)
    assert res.returncode == 2
    assert res.stderr.splitlines() == [f"{device}: {NOT_REGULAR}"]


def test_eval_on_a_fifo_does_not_wait_for_a_writer(tmp_path):
    """A FIFO once blocked the read forever (no writer ever comes)."""
    fifo = tmp_path / "env.xml"
    os.mkfifo(fifo)
    res = robutt_gen("eval", SMALL, fifo, timeout=30)
    _no_traceback(res)
    assert res.returncode == 2
    assert res.stderr.splitlines() == [f"{fifo}: {NOT_REGULAR}"]


def test_eval_on_a_folder(tmp_path):
    res = robutt_gen("eval", SMALL, tmp_path)
    assert res.returncode == 2
    assert res.stderr.splitlines() == [f"{tmp_path}: error: cannot read file: Is a directory"]


def test_a_knowledge_file_that_is_a_fifo(tmp_path):
    kb = variant(tmp_path, "fifo")
    (kb / "rules.xml").unlink()
    os.mkfifo(kb / "rules.xml")
    res = robutt_gen("check", kb, timeout=30)
    _no_traceback(res)
    assert res.returncode == 2
    assert res.stderr.splitlines()[0] == f"{kb}/rules.xml: {NOT_REGULAR}"


def _min_act_zero(tmp_path):
    return variant(tmp_path, "minact0", subs=[("kb.xml", 'max_objects="8"', 'max_objects="8" min_activation="0"')])


def test_min_activation_zero_with_no_rule_firing_defaults(tmp_path):
    """With min_activation="0" an output whose every set is at 0 once went
    on to the centroid and raised ZeroDivisionError. It defaults, as
    rb_defuzz.c does (a total weight of 0 is "no rule fired")."""
    kb = _min_act_zero(tmp_path)
    env = tmp_path / "empty.xml"
    env.write_text(env_xml([]))
    res = robutt_gen("eval", kb, env)
    _no_traceback(res)
    assert res.returncode == 0, res.stderr
    assert "<speed>0.0000</speed>" in res.stdout and "<status>defaulted</status>" in res.stdout
    for out in ("speed", "phy", "jog"):
        assert f'<default output="{out}"/>' in res.stdout
    # and an obstacle far away (seek's rules need a target): still nothing fires
    env.write_text(env_xml([("obstacle", 900, 0, 0)]))
    res = robutt_gen("eval", kb, env)
    assert res.returncode == 0 and "<status>defaulted</status>" in res.stdout, res.stderr


def test_min_activation_zero_c_engine_defaults_too(tmp_path):
    """The same base compiled: the C engine gives the defaults (Q4 0) on an
    empty scene, so reference and engine agree."""
    kb = _min_act_zero(tmp_path)
    gen = tmp_path / "gen"
    assert robutt_gen("build", kb, "-o", gen).returncode == 0
    exe = tmp_path / "smoke"
    _run(["gcc", *WARN, "-O2", *_includes(gen), *RUNTIME, *sorted(gen.glob("*.c")),
          HERE / "c" / "kb_smoke.c", "-o", exe])
    assert _run([exe, "0", "0", "0"]).stdout == "ok\n"


UNIT = 'mm/"s\\ ??= */ µm'  # a quote, a backslash, a trigraph, a comment end, non-ASCII


def test_units_reach_c_strings_unchanged(tmp_path):
    """A unit with a quote or a backslash once ended the C literal or made
    an escape; it must compile with -Werror (trigraphs included) and read
    back byte for byte."""
    xml_unit = UNIT.replace("&", "&amp;").replace('"', "&quot;")
    kb = variant(tmp_path, "units", subs=[("kb.xml", 'unit="mm/s"', f'unit="{xml_unit}"')])
    gen = tmp_path / "gen"
    res = robutt_gen("build", kb, "-o", gen)
    assert res.returncode == 0, res.stderr
    exe = tmp_path / "strings"
    _run(["gcc", *WARN, "-Wtrigraphs", "-O0", *_includes(gen), HERE / "c" / "kb_strings.c", "-o", exe])
    out = subprocess.run([str(exe)], capture_output=True).stdout.decode("utf-8")
    assert out.splitlines() == [f"unit speed={UNIT}", "unit phy=deg", "unit jog=deg/s",
                                "name small", "rules rules.xml"]


def test_robot_texts_cannot_end_a_c_comment(tmp_path):
    """A start-up SDO's <name> (free text) lands in a C comment: '*/' in it
    once ended the comment early."""
    name = "modes of operation: profile velocity"
    kb = variant(tmp_path, "marmot", base=MARMOT, subs=[
        ("robot.xml", f"<name>{name}</name>", "<name>mode */ int x; /* velocity</name>")])
    gen = tmp_path / "gen"
    res = robutt_gen("build", kb, "-o", gen)
    assert res.returncode == 0, res.stderr
    _run(["gcc", *WARN, "-c", *_includes(gen), gen / "robutt_robot.c", "-o", tmp_path / "robot.o"])
    assert "/* mode * / int x; / * velocity */" in (gen / "robutt_robot.c").read_text()


def test_wheel_names_equal_after_upper_casing(tmp_path):
    kb = variant(tmp_path, "marmot", base=MARMOT, subs=[("robot.xml", "<name>rear_left</name>", "<name>FRONT</name>")])
    res = robutt_gen("check", kb)
    assert res.returncode == 2
    assert [x for x in res.stderr.splitlines() if ": error: " in x] == [
        f"{kb}/robot.xml:26: error: wheel 'FRONT' and 'front' are one name in C (RB_ROBOT_WHEEL_FRONT): "
        "names must differ in more than case"]


def test_max_objects_254_builds_for_the_firmware(tmp_path):
    """254 is the largest base the CAN link carries: it passes check and
    compiles with rb_envlink.h (255 is refused: broken/max_objects_255)."""
    kb = variant(tmp_path, "mo254", subs=[("kb.xml", 'max_objects="8"', 'max_objects="254"')])
    gen = tmp_path / "gen"
    assert robutt_gen("build", kb, "-o", gen).returncode == 0
    src = tmp_path / "link.c"
    src.write_text('#include "robutt_kb.h"\n#include "rb_envlink.h"\nint link_max = RB_KB_MAX_OBJECTS;\n')
    _run(["gcc", *WARN, "-c", *_includes(gen), src, "-o", tmp_path / "link.o"])
    assert ROOT  # the include paths above are the repository's own
