"""Knowledge images (issue 18): robutt-gen pack, and the engine through a
bound image against the compiled-in tables.

- pack is deterministic byte for byte: twice, and from a copy of the base
  in another folder (no absolute path, no clock in the image);
- the header and section table read back as docs/knowledge-image.md says
  (a reader written from the spec, here, in Python);
- on several bases the engine gives bit for bit the same outputs through
  the bound image as through the compiled-in tables (engine_cli --image),
  over random environments, stateful (hysteresis) and not;
- any base within the engine's maxima binds, whatever base the engine was
  compiled with: a marmot driver with the host's maxima (mk/50-host.mk
  HOST_MAXIMA) runs every base's image bit for bit as that base's own
  driver does, and one with the board's (marmot's counts) runs the
  follower's (other tables, the same state sizes), and refuses the stages
  base (more cells) naming the maximum;
- pack's errors: gathered, exit 2, nothing written.
"""
from __future__ import annotations

import dataclasses
import random
import shutil
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "engine"))
import enginelib  # noqa: E402

GEN = [sys.executable, "-m", "robutt_gen"]
BASES = ["knowledge/marmot", "knowledge/marmot_paper", "tests/engine/bases/stages",
         "tests/engine/bases/lukasiewicz", "tests/engine/bases/product", "tests/engine/bases/wide"]
N_ENVS = 1500


def pack(kb_dir, out: Path) -> bytes:
    res = subprocess.run([*GEN, "pack", str(kb_dir), "-o", str(out)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    return out.read_bytes()


def test_deterministic(tmp_path):
    a = pack(ROOT / "knowledge/marmot", tmp_path / "a.rbk")
    b = pack(ROOT / "knowledge/marmot", tmp_path / "b.rbk")
    assert a == b
    copy = tmp_path / "elsewhere" / "marmot"
    shutil.copytree(ROOT / "knowledge/marmot", copy)
    assert pack(copy, tmp_path / "c.rbk") == a
    assert str(ROOT).encode() not in a and str(tmp_path).encode() not in a


def test_build_emits_the_same_image(tmp_path):
    """The flash image of the build (robutt_kb_image.c) is pack's image."""
    img = pack(ROOT / "knowledge/marmot", tmp_path / "m.rbk")
    subprocess.run([*GEN, "build", str(ROOT / "knowledge/marmot"), "-o", str(tmp_path / "gen")], check=True,
                   capture_output=True)
    text = (tmp_path / "gen" / "robutt_kb_image.c").read_text()
    body = text[text.index("= {") + 3:text.index("};")]
    assert bytes(int(x, 16) for x in body.replace("\n", "").split(",") if x.strip()) == img
    assert f"rb_kb_default_image_len = {len(img)}u" in text


def test_header_as_specified(tmp_path):
    """A reader written from docs/knowledge-image.md alone."""
    img = pack(ROOT / "knowledge/marmot", tmp_path / "m.rbk")
    magic, version, hsize, length, crc, kbf, robf, fp32, nsec, esize = struct.unpack_from("<4sHHIIIIIHH", img, 0)
    assert (magic, version, hsize, esize) == (b"RBKI", 1, 96, 16)
    assert length == len(img) and length % 8 == 0
    assert crc == zlib.crc32(img[16:]) & 0xFFFFFFFF
    assert kbf == 4 and robf == 2
    hash32 = img[32:64]
    assert fp32 == int.from_bytes(hash32[:4], "big")  # the first 8 hex digits of the sha256
    assert img[64:96].rstrip(b"\0") == b"marmot"
    ids, prev_end = [], 96 + 16 * nsec
    for i in range(nsec):
        sid, rsize, off, count, res = struct.unpack_from("<HHIII", img, 96 + 16 * i)
        assert res == 0 and off % 8 == 0 and off >= prev_end and off + rsize * count <= length
        prev_end = off + rsize * count
        ids.append(sid)
    assert ids == sorted(ids) and len(set(ids)) == len(ids)
    assert ids[:4] == [1, 2, 3, 4]
    # the padding between sections is zero
    assert img[prev_end:] == b"\0" * (length - prev_end)


@pytest.fixture(scope="module", params=BASES)
def base(request, tmp_path_factory):
    out = tmp_path_factory.mktemp(Path(request.param).name)
    exe = enginelib.build_driver(ROOT / request.param, out, sanitize=True)
    img = out / "kb.rbk"
    pack(ROOT / request.param, img)
    return request.param, exe, img


@pytest.mark.parametrize("stateful", [False, True])
def test_bit_exact(base, stateful):
    name, exe, img = base
    kb = enginelib.load(ROOT / name)
    rng = random.Random(18)
    lines = [enginelib.env_line(enginelib.random_env(rng, kb, rng.randrange(0, min(kb.max_objects, 40))), kb)
             for _ in range(N_ENVS)]
    compiled = enginelib.run_driver(exe, lines, stateful=stateful)
    args = [str(exe), "--image", str(img)] + (["--stateful"] if stateful else [])
    bound = subprocess.run(args, input="\n".join(lines) + "\n", capture_output=True, text=True, check=True)
    assert bound.stdout.splitlines() == compiled
    assert len(compiled) == N_ENVS
    assert len({ln.split()[1] for ln in compiled}) > 10  # the outputs vary: the comparison means something


def host_maxima() -> list[str]:
    """The -D options of robutt-sim's maxima, as mk/50-host.mk has them."""
    text = (ROOT / "mk" / "50-host.mk").read_text()
    body = text[text.index("HOST_MAXIMA :="):].split("\n")
    opts, i = [], 0
    while True:
        line = body[i].removeprefix("HOST_MAXIMA :=")
        opts += [w[2:] for w in line.replace("\\", " ").split() if w.startswith("-DRB_CFG_MAX_")]
        if not body[i].rstrip().endswith("\\"):
            break
        i += 1
    assert len(opts) == 11, opts
    return opts


@pytest.fixture(scope="module")
def marmot_host(tmp_path_factory):
    """marmot compiled in, with robutt-sim's maxima."""
    return enginelib.build_driver(ROOT / "knowledge/marmot", tmp_path_factory.mktemp("marmot_host"), sanitize=True,
                                  defines=host_maxima())


def env_lines(name, seed=20):
    """Random environments; the target is the base's first class (the
    follower's person)."""
    kb = enginelib.load(ROOT / name)
    rng = random.Random(seed)
    lines = []
    for _ in range(N_ENVS // 3):
        objs = enginelib.random_env(rng, kb, rng.randrange(0, min(kb.max_objects, 40)))
        objs = [dataclasses.replace(o, cls=kb.classes[0]) if o.cls == "target" else o for o in objs]
        lines.append(enginelib.env_line(objs, kb))
    return lines


def test_any_shape_within_the_maxima(base, marmot_host):
    """Another base's image through marmot's driver: its own outputs."""
    name, exe, img = base
    lines = env_lines(name)
    own = enginelib.run_driver(exe, lines, stateful=True)
    res = subprocess.run([str(marmot_host), "--image", str(img), "--stateful"], input="\n".join(lines) + "\n",
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines() == own


def test_board_maxima_take_a_base_that_fits(tmp_path):
    """With the board's maxima (the default MARMOT's counts), the follower
    base binds:
    its tables differ in size (knots, region sets, membership points) but
    not the engine's state; it runs as its own driver does."""
    exe = enginelib.build_driver(ROOT / "knowledge/marmot", tmp_path / "m")
    own = enginelib.build_driver(ROOT / "knowledge/follower", tmp_path / "f")
    img = tmp_path / "f.rbk"
    pack(ROOT / "knowledge/follower", img)
    lines = env_lines("knowledge/follower")
    res = subprocess.run([str(exe), "--image", str(img), "--stateful"], input="\n".join(lines) + "\n",
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines() == enginelib.run_driver(own, lines, stateful=True)


def test_base_above_a_maximum_refused(tmp_path):
    """The paper MARMOT's driver, its counts as maxima: the stages base has
    59 cells, 51 fit."""
    exe = enginelib.build_driver(ROOT / "knowledge/marmot_paper", tmp_path / "m")
    img = tmp_path / "s.rbk"
    pack(ROOT / "tests/engine/bases/stages", img)
    res = subprocess.run([str(exe), "--image", str(img)], input="", capture_output=True, text=True)
    assert res.returncode == 2
    assert res.stderr.strip() == (f"{img}: error: more object-map cells than this runtime's maximum, "
                                  "RB_CFG_MAX_CELLS (51)")


def test_pack_errors(tmp_path):
    out = tmp_path / "x.rbk"
    res = subprocess.run([*GEN, "pack", str(tmp_path / "nowhere"), "-o", str(out)], capture_output=True, text=True)
    assert res.returncode == 2 and "error:" in res.stderr and not out.exists()
    broken = tmp_path / "broken"
    shutil.copytree(ROOT / "knowledge/marmot", broken)
    rules = broken / "rules.xml"
    rules.write_text(rules.read_text().replace("<rule", "<rulez", 1))
    res = subprocess.run([*GEN, "pack", str(broken), "-o", str(out)], capture_output=True, text=True)
    assert res.returncode == 2 and "nothing written" in res.stderr and not out.exists()


def test_pack_keeps_the_old_file_on_error(tmp_path):
    out = tmp_path / "x.rbk"
    good = pack(ROOT / "knowledge/marmot", out)
    res = subprocess.run([*GEN, "pack", str(tmp_path / "nowhere"), "-o", str(out)], capture_output=True, text=True)
    assert res.returncode == 2
    assert out.read_bytes() == good
