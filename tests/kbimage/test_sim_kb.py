"""robutt-sim --kb FILE.rbk|KB_DIR (issue 18 part 2).

- the compiled-in default, its packed image and its folder give the same
  run, CAN frame for CAN frame;
- a base of another shape (knowledge/marmot_paper, the paper's MARMOT:
  fewer sets, cells, rules, behaviours) given with --kb drives the robot differently,
  and exactly as a robutt-sim built with that base does (make host
  KB=...): binding at run time is the compiled path, whatever base
  robutt-sim was compiled with (its maxima, mk/50-host.mk HOST_MAXIMA);
- replay takes --kb too;
- a bad image, a missing file, a folder that does not compile, a base
  above one of robutt-sim's maxima: `FILE: error: ...`, exit 2, and no CAN frame at all (the
  --can-log file is never even created: the robot never moves).
"""
from __future__ import annotations

import json
import os
import shutil
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

from conftest import ROOT, run

SCENARIO = ROOT / "host_sim" / "scenarios" / "clutter-01.xml"
MARMOT = ROOT / "knowledge" / "marmot"
PAPER = ROOT / "knowledge" / "marmot_paper"


def pack(kb_dir, out: Path) -> bytes:
    res = subprocess.run([sys.executable, "-m", "robutt_gen", "pack", str(kb_dir), "-o", str(out)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    return out.read_bytes()


def sim_run(sim, tmp: Path, tag: str, *extra):
    log, result = tmp / f"{tag}.log", tmp / f"{tag}.json"
    res = run([sim, "run", SCENARIO, "--quiet", "--can-log", log, "--result", result, *extra])
    return res, log, result


def outcome(result: Path) -> dict:
    r = json.loads(result.read_text())
    r.pop("time_us", None)
    return r


def retuned(tmp: Path, name: str, old='<behaviour name="reach_target" weight="0.6">',
            new='<behaviour name="reach_target" weight="0.3">') -> Path:
    """The paper's MARMOT with one behaviour weight changed: the same shape
    as it (counts), other tables."""
    d = tmp / name
    shutil.copytree(PAPER, d)
    rules = d / "rules.xml"
    text = rules.read_text()
    assert old in text
    rules.write_text(text.replace(old, new))
    return d


def test_default_image_and_folder_agree(sim, tmp_path):
    img = tmp_path / "marmot.rbk"
    pack(MARMOT, img)
    base, base_log, base_res = sim_run(sim, tmp_path, "default")
    assert base.returncode == 0, base.stderr
    for tag, kb in (("image", img), ("folder", MARMOT)):
        res, log, result = sim_run(sim, tmp_path, tag, "--kb", kb)
        assert res.returncode == 0, res.stderr
        assert log.read_bytes() == base_log.read_bytes()
        assert outcome(result) == outcome(base_res)


def test_other_shape_as_if_built_with_it(sim, tmp_path):
    kb = PAPER
    res, log, result = sim_run(sim, tmp_path, "paper", "--kb", kb)
    assert res.returncode == 0, res.stderr
    _, base_log, base_res = sim_run(sim, tmp_path, "default")
    assert outcome(result)["kb"] == "marmot_paper" and outcome(base_res)["kb"] == "marmot"
    assert outcome(result)["path_length_mm"] != outcome(base_res)["path_length_mm"]
    assert log.read_bytes() != base_log.read_bytes()
    # a robutt-sim compiled with that base, as before this issue
    mk = subprocess.run(["make", "--no-print-directory", "host", f"KB={kb}"], cwd=ROOT, capture_output=True,
                        text=True, timeout=600)
    assert mk.returncode == 0, mk.stderr
    built = ROOT / "build" / "host-marmot_paper" / "robutt-sim"
    res2, log2, result2 = sim_run(built, tmp_path, "built")
    assert res2.returncode == 0, res2.stderr
    assert log2.read_bytes() == log.read_bytes()
    assert outcome(result2) == outcome(result)


def test_replay_takes_kb(sim, tmp_path):
    kb = retuned(tmp_path, "bold", '<behaviour name="avoid_obstacles" weight="1.0">',
                 '<behaviour name="avoid_obstacles" weight="0.5">')
    env = ROOT / "tests" / "host_sim" / "replay" / "table1.xml"
    a = run([sim, "replay", env, "--out", "-", "--quiet"])
    b = run([sim, "replay", env, "--out", "-", "--quiet", "--kb", kb])
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    assert a.stdout != b.stdout


def _bad_images(tmp: Path) -> dict:
    good = pack(MARMOT, tmp / "good.rbk")
    cases = {}

    def put(name, data):
        p = tmp / name
        p.write_bytes(data)
        cases[name] = p

    put("truncated.rbk", good[:5000])
    flipped = bytearray(good)
    flipped[3000] ^= 0x55
    put("corrupted.rbk", bytes(flipped))
    put("not_an_image.rbk", b"hello, robot\n" * 20)
    put("empty.rbk", b"")
    # max_objects (the params section, the first, at its byte 10) above
    # robutt-sim's RB_CFG_MAX_OBJECTS (254), the CRC made good again
    params = struct.unpack_from("<I", good, 96 + 4)[0]
    big = bytearray(good)
    struct.pack_into("<H", big, params + 10, 255)
    struct.pack_into("<I", big, 12, zlib.crc32(bytes(big[16:])) & 0xFFFFFFFF)
    put("too_many_objects.rbk", bytes(big))
    return cases


MESSAGES = {
    "truncated.rbk": "not a usable knowledge image: truncated: fewer bytes than the image header says",
    "corrupted.rbk": "not a usable knowledge image: CRC-32 mismatch: the image is corrupted",
    "not_an_image.rbk": "not a usable knowledge image: not a knowledge image (bad magic)",
    "empty.rbk": "not a usable knowledge image: truncated: fewer bytes than the image header says",
    "too_many_objects.rbk": "not a usable knowledge image: more objects per snapshot than this runtime's "
                            "maximum, RB_CFG_MAX_OBJECTS (254 in this robutt-sim)",
}


def test_bad_images_never_move_the_robot(sim, tmp_path):
    for name, path in _bad_images(tmp_path).items():
        res, log, result = sim_run(sim, tmp_path, name, "--kb", path)
        assert res.returncode == 2, (name, res.stderr)
        assert res.stderr.strip() == f"{path}: error: {MESSAGES[name]}", name
        assert not log.exists() and not result.exists(), name


def test_missing_and_broken_folders(sim, tmp_path):
    res, log, _ = sim_run(sim, tmp_path, "missing", "--kb", tmp_path / "nowhere.rbk")
    assert res.returncode == 2 and not log.exists()
    assert res.stderr.strip() == f"{tmp_path / 'nowhere.rbk'}: error: cannot open: No such file or directory"
    broken = tmp_path / "broken"
    shutil.copytree(MARMOT, broken)
    (broken / "rules.xml").write_text((broken / "rules.xml").read_text().replace("<rule", "<rulez", 1))
    res, log, _ = sim_run(sim, tmp_path, "broken", "--kb", broken)
    assert res.returncode == 2 and not log.exists()
    lines = res.stderr.splitlines()
    assert lines[-1] == f"{broken}: error: robutt-gen pack failed (exit 2): the knowledge base does not compile"
    assert any(": error: " in ln and "rules.xml" in ln for ln in lines[:-1])  # the generator's own message


def test_generator_not_found(sim, tmp_path):
    env = dict(os.environ, ROBUTT_GEN=str(tmp_path / "no-such-robutt-gen"))
    res = subprocess.run([str(sim), "run", str(SCENARIO), "--quiet", "--kb", str(MARMOT)], capture_output=True,
                         text=True, env=env, cwd=ROOT)
    assert res.returncode == 2
    assert res.stderr.strip() == (f"{MARMOT}: error: cannot run the generator '{tmp_path / 'no-such-robutt-gen'}' "
                                  "to pack the knowledge base (set ROBUTT_GEN)")


def test_html_needs_the_compiled_in_base(sim, tmp_path):
    kb = retuned(tmp_path, "timid")
    res = run([sim, "run", SCENARIO, "--quiet", "--kb", kb, "--html", tmp_path / "page.html"])
    assert res.returncode == 1
    assert "--html describes the compiled-in knowledge base only" in res.stderr
    assert not (tmp_path / "page.html").exists()


def test_an_output_may_not_overwrite_the_image(sim, tmp_path):
    img = tmp_path / "marmot.rbk"
    good = pack(MARMOT, img)
    res = run([sim, "run", SCENARIO, "--quiet", "--kb", img, "--can-log", img])
    assert res.returncode == 1
    assert res.stderr.strip() == f"{img}: error: --can-log would overwrite the input {img}; choose another file"
    assert img.read_bytes() == good
