"""robutt-sim --flash at boot: the newest slot whose record is whole and
whose image binds for this robot drives; otherwise the compiled-in
knowledge. Judged on the crisp speed of the target-ahead recording (2 m
ahead: reach_target's t_far rules), which the variant kb-slow makes slow."""
import os
import subprocess
from pathlib import Path

import pytest

import flashfile

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / os.environ.get("ROBUTT_BUILD", "build")
SIM = BUILD / "host" / "robutt-sim"
ENV = ROOT / "tests" / "replay" / "envs" / "target-ahead.xml"
DL = BUILD / "download"


def speeds(tmp_path, flash):
    out = tmp_path / "out"
    r = subprocess.run([str(SIM), "replay", str(ENV), "--out", str(out), "--quiet", "--flash", str(flash)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    vals = set()
    for p in sorted(out.glob("step-*.xml")):
        text = p.read_text()
        vals.add(text.split("<speed>")[1].split("</speed>")[0])
    return vals


@pytest.fixture(scope="module")
def images():
    need = [SIM, DL / "kb-slow.rbk", DL / "kb-robot2.rbk", DL / "marmot.rbk"]
    missing = [str(p) for p in need if not p.exists()]
    assert not missing, f"build these first (make test-download): {missing}"
    return {n: (DL / f"{n}.rbk").read_bytes() for n in ("kb-slow", "kb-robot2", "marmot")}


# the compiled-in MARMOT (knowledge/marmot, also packed as marmot.rbk) on
# target-ahead.xml; kb-slow (its "fast" rules made "slow") goes under half
DEFAULT = {"492.6250"}


def test_empty_flash_runs_default(tmp_path, images):
    f = tmp_path / "flash.bin"
    assert speeds(tmp_path, f) == DEFAULT
    assert f.stat().st_size == flashfile.SIZE  # created erased
    assert f.read_bytes() == b"\xff" * flashfile.SIZE


def test_slot_runs_its_knowledge(tmp_path, images):
    f = tmp_path / "flash.bin"
    flashfile.write(f, {0: (1, images["kb-slow"])})
    slow = speeds(tmp_path, f)
    assert len(slow) == 1 and float(next(iter(slow))) < 492.625 / 2
    # the newer slot wins, whichever it is
    flashfile.write(f, {0: (1, images["kb-slow"]), 1: (2, images["marmot"])})
    assert speeds(tmp_path, f) == DEFAULT
    flashfile.write(f, {0: (3, images["kb-slow"]), 1: (2, images["marmot"])})
    assert speeds(tmp_path, f) == slow
    # wrap-safe: 0 is newer than 0xFFFFFFFF
    flashfile.write(f, {0: (0xFFFFFFFF, images["marmot"]), 1: (0, images["kb-slow"])})
    assert speeds(tmp_path, f) == slow


def test_broken_slots_fall_back(tmp_path, images):
    f = tmp_path / "flash.bin"
    slow = images["kb-slow"]
    # a record cut short (power cut while it was programmed): the older slot drives
    flashfile.write(f, {0: (1, slow), 1: (2, images["marmot"])})
    mem = bytearray(f.read_bytes())
    mem[flashfile.SECTOR + 12:flashfile.SECTOR + 16] = b"\xff\xff\xff\xff"
    f.write_bytes(mem)
    assert float(next(iter(speeds(tmp_path, f)))) < 492.625 / 2
    # a corrupted image under a whole record: the default
    bad = bytearray(slow)
    bad[len(bad) // 2] ^= 0x40
    flashfile.write(f, {0: (5, bytes(bad))})
    assert speeds(tmp_path, f) == DEFAULT
    # another robot's image: the default
    flashfile.write(f, {0: (5, images["kb-robot2"])})
    assert speeds(tmp_path, f) == DEFAULT


def test_bad_flash_file(tmp_path):
    f = tmp_path / "flash.bin"
    f.write_bytes(b"\x00" * 100)
    r = subprocess.run([str(SIM), "replay", str(ENV), "--out", str(tmp_path / "o"), "--quiet", "--flash", str(f)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1
    assert r.stderr.strip() == f"{f}: error: not a flash file: 100 bytes, a flash file has {flashfile.SIZE}"


def test_flash_never_over_an_input_or_output(tmp_path):
    # the flash file is written (erases, programs): an input or an output named
    # as --flash is refused before anything is opened
    r = subprocess.run([str(SIM), "replay", str(ENV), "--quiet", "--flash", str(ENV)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1
    assert r.stderr.strip() == f"{ENV}: error: --flash would overwrite the input {ENV}; choose another file"
    log = tmp_path / "bus.log"
    r = subprocess.run([str(SIM), "replay", str(ENV), "--quiet", "--can-log", str(log), "--flash", str(log)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1
    assert r.stderr.strip() == f"{log}: error: --can-log and --flash name the same file; choose two"
    assert not log.exists()
