"""The STM32F4 image runs CAN1 at robot.xml's bit rate (issue 22).

main.c is compiled for the Cortex-M4 with the image's own flags (-Werror
-pedantic; FW_CFLAGS from mk/70-target.mk, passed in by `make
target-bitrate`): with no board override, the rate it hands to bxCAN is
canopen/bitrate of the generated robot header; an override that differs
still builds, with a compiler warning naming both; an equal one is silent.
"""
from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "generator"))
from robutt_gen import robot  # noqa: E402
from robutt_gen.diag import Diagnostics  # noqa: E402

CC = os.environ.get("ARM_CC", "arm-none-eabi-gcc")
CFLAGS = shlex.split(os.environ.get("FW_CFLAGS_NOBOARD", ""))
GEN = Path(os.environ.get("FW_GEN", ROOT / "build" / "gen"))
WARNING = "RB_BOARD_CAN_BITRATE 500000u differs from robot.xml's canopen/bitrate 1000000u"


def kb_bitrate() -> int:
    d = Diagnostics()
    rb = robot.load_robot(ROOT / "knowledge" / "marmot", d)
    assert rb is not None, d.items
    return rb.bitrate


PROBE = """#include "board_can.h"
uint32_t probe(void);
uint32_t probe(void)
{
    _Static_assert(RB_BOARD_CAN_BITRATE == EXPECT, "CAN1 bit rate");
    return rb_board_can_bitrate();
}
"""


def compile_c(tmp_path, src: Path, *defines):
    if not CFLAGS:
        pytest.fail("run through `make target-bitrate` (FW_CFLAGS_NOBOARD is not set)")
    return subprocess.run([CC, *CFLAGS, *defines, "-c", "-o", str(tmp_path / (src.stem + ".o")), str(src)],
                          capture_output=True, text=True, cwd=ROOT)


def board(tmp_path, expect: int, *defines):
    """main.c (the rate handed to bxCAN comes from rb_board_can_bitrate())
    and a probe asserting, at compile time, the rate the board uses."""
    probe = tmp_path / "probe.c"
    probe.write_text(PROBE)
    r = compile_c(tmp_path, probe, f"-DEXPECT={expect}u", *defines)
    assert r.returncode == 0, r.stderr
    return compile_c(tmp_path, ROOT / "firmware/port/stm32f4/main.c", *defines)


def test_generated_header_carries_the_description_bit_rate():
    text = (GEN / "robutt_robot.h").read_text()
    assert f"#define RB_ROBOT_CAN_BITRATE {kb_bitrate()}u" in text


def test_no_override_runs_at_the_description_bit_rate(tmp_path):
    assert kb_bitrate() == 1000000
    r = board(tmp_path, 1000000)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert "rb_board_can_bitrate()" in (ROOT / "firmware/port/stm32f4/main.c").read_text()


def test_differing_override_is_a_warning_not_an_error(tmp_path):
    r = board(tmp_path, 500000, "-DRB_BOARD_CAN_BITRATE=500000u")
    assert r.returncode == 0, r.stderr
    assert re.search(r"main\.c:\d+:\d+: warning: .*" + re.escape(WARNING), r.stderr), r.stderr


def test_equal_override_is_silent(tmp_path):
    r = board(tmp_path, 1000000, "-DRB_BOARD_CAN_BITRATE=1000000u")
    assert r.returncode == 0 and r.stderr == "", r.stderr
