"""Assertions on one guest run of guest/download.sh (knowledge download
over vcan0 while robutt-sim drives; results in $ROBUTT_SC_RESULTS, written
by run-suite.sh with SUITE=download). Every frame checked here went
through the guest kernel's vcan0; the uploads are the canopen package's.

Figures (frames and time of each transfer, from the bus capture) are
printed and written to build/download/figures.json."""
import json
import os
import re
import subprocess
import sys
import tarfile
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE.parent / "replay"))
sys.path.insert(0, str(HERE.parent / "download"))
import canlog  # noqa: E402
import flashfile  # noqa: E402

RES = Path(os.environ.get("ROBUTT_SC_RESULTS", ""))
BUILD = RES.parent.parent if RES.name else ROOT / "build"
DL = BUILD / "download"
NODE = 127
REQ, ANS = 0x600 + NODE, 0x580 + NODE
# the recording the guest replayed: snapshots, seconds between them (the
# control period of marmot.rbk)
_REC = (RES / "recording").read_text().split() if (RES / "recording").exists() else ["0", "0.01"]
STEPS, PERIOD = int(_REC[0]), float(_REC[1])


def text(name):
    return (RES / name).read_text()


def rc(name):
    return int(text(f"upload-{name}.rc").strip())


def fingerprint(path):
    return int.from_bytes(Path(path).read_bytes()[24:28], "little")


@pytest.fixture(scope="module")
def steps():
    """(speed, wheels, master) of every step robutt-sim wrote, in order."""
    out = []
    with tarfile.open(RES / "out.tar") as tar:
        members = sorted((m for m in tar.getmembers() if m.name.endswith(".xml")), key=lambda m: m.name)
        texts = [tar.extractfile(m).read().decode() for m in members]
    for t in texts:
        speed = re.search(r"<speed>([^<]*)</speed>", t).group(1)
        wheels = tuple(re.findall(r'<wheel index="\d" node="\d">(-?\d+)</wheel>', t))
        master = re.search(r"<master>([^<]*)</master>", t).group(1)
        out.append((speed, wheels, master))
    return out


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The speed each knowledge gives on the recording, without a bus:
    robutt-sim on the host with --kb marmot.rbk, the flash empty and holding
    kb-slow."""
    tmp = tmp_path_factory.mktemp("ref")
    rec = tmp / "ahead.xml"
    row = ('<object t="%.2f"><target><name>T1</name><distance>2000</distance><heading>0</heading>'
           '<radius>5</radius></target></object>')
    rec.write_text('<?xml version="1.0"?>\n<recording>\n' + "\n".join(row % (i * PERIOD) for i in range(20))
                   + "\n</recording>\n")
    speeds = {}
    for name, slots in (("default", {}), ("slow", {0: (1, (DL / "kb-slow.rbk").read_bytes())})):
        flash = tmp / f"{name}.bin"
        flashfile.write(flash, slots)
        out = tmp / name
        subprocess.run([str(BUILD / "host" / "robutt-sim"), "replay", str(rec), "--out", str(out), "--quiet",
                        "--kb", str(DL / "marmot.rbk"), "--flash", str(flash)], check=True, timeout=120)
        vals = {re.search(r"<speed>([^<]*)</speed>", p.read_text()).group(1) for p in out.glob("step-*.xml")}
        assert len(vals) == 1, vals
        speeds[name] = vals.pop()
    assert speeds["default"] != speeds["slow"]
    return speeds


def test_guest_ran():
    phases = dict(line.split() for line in text("phases").splitlines() if line.strip())
    assert phases.get("download") == "0", (phases, text("sim.err")[-2000:])
    assert text("sim.rc").strip() == "0", text("sim.err")[-2000:]


def test_uploads_answered_as_they_should():
    slow, default = fingerprint(DL / "kb-slow.rbk"), fingerprint(DL / "marmot.rbk")
    assert rc("slow") == 0, text("upload-slow.out")
    assert "by block transfer" in text("upload-slow.out")
    assert f"0x1F56 = 0x{slow:08X}" in text("upload-slow.out")
    assert rc("corrupt") == 2, text("upload-corrupt.out")
    assert "refused the image: SDO abort 0x08000020 (not a valid knowledge image)" in text("upload-corrupt.out")
    assert rc("default") == 0, text("upload-default.out")
    assert "by block transfer" in text("upload-default.out")
    # 0x1F56 read back on its own: the corrupted image changed nothing
    assert text("readback-slow.out").split()[0] == f"0x{slow:08X}"
    assert text("readback-corrupt.out").split()[0] == f"0x{slow:08X}"
    assert text("readback-default.out").split()[0] == f"0x{default:08X}"
    # 0x1F57 after the refusal: code 3 (data format), bind's RB_ERR_IMG_CRC (55)
    fs = int(text("readback-corrupt.out").split()[1], 16)
    assert (fs >> 1) & 0x7F == 3 and (fs >> 8) & 0xFF == 55


def test_behaviour_changes_at_step_boundaries(steps, reference):
    d, s = reference["default"], reference["slow"]
    assert len(steps) == STEPS
    runs = []
    for speed, wheels, _ in steps:
        if not runs or runs[-1][0] != speed:
            runs.append([speed, 0, set()])
        runs[-1][1] += 1
        runs[-1][2].add(wheels)
    # default, then kb-slow from one step on, then the default again: each
    # step wholly one knowledge's, nothing in between, and the corrupted
    # upload in the middle changes nothing
    assert [r[0] for r in runs] == [d, s, d], [(r[0], r[1]) for r in runs]
    assert all(r[1] > 100 for r in runs)
    assert all(master == "RUN" for _, _, master in steps)


def test_robot_kept_driving():
    frames = canlog.read_log(str(RES / "bus.log"))
    stops = [f for f in frames if 0x201 <= f.id <= 0x203 and f.data[:2] == b"\x02\x00"]
    assert not stops, f"quick stop sent: {stops[:3]}"
    # SYNC (one a control period) never paused for more than 3 periods
    # while the uploads ran
    syncs = [f.t for f in frames if f.id == 0x080]
    gaps = [b - a for a, b in zip(syncs, syncs[1:])]
    assert max(gaps) < PERIOD * 3 + 0.05, max(gaps)


def _transfers(frames):
    """The block and the segmented downloads of 0x1F50 on the bus: SDO
    frames and seconds from the initiate request to the last answer."""
    out = {}
    start = kind = last_req = None
    for i, f in enumerate(frames):
        if f.id == REQ and len(f.data) == 8:
            if f.data[1:3] == b"\x50\x1f" and f.data[0] in (0x21, 0xC6, 0xC4, 0xC2, 0xC0) and start is None:
                start, kind = i, "block" if f.data[0] & 0xE0 == 0xC0 else "segmented"
            last_req = f
            continue
        if start is None or f.id != ANS:
            continue
        end = f.data[0] == 0x80 or (kind == "block" and f.data[0] == 0xA1) or (
            kind == "segmented" and f.data[0] in (0x20, 0x30) and last_req.data[0] & 0xE1 == 0x01)
        if end:
            sdo = [g for g in frames[start:i + 1] if g.id in (REQ, ANS)]
            out.setdefault(kind, []).append({"frames": len(sdo), "seconds": round(f.t - frames[start].t, 3),
                                             "aborted": f.data[0] == 0x80})
            start = None
    return out


def test_figures():
    frames = canlog.read_log(str(RES / "bus.log"))
    tr = _transfers(frames)
    assert len(tr["block"]) == 3 and "segmented" not in tr, tr
    size = (DL / "marmot.rbk").stat().st_size
    segs = -(-size // 7)
    # initiate, the segments, an ack a sub-block of 127, end: each way (at
    # least: a segment the server missed is sent again from its ack on)
    blocks = -(-segs // 127)
    for b in (tr["block"][0], tr["block"][2]):
        assert not b["aborted"] and b["frames"] >= 2 + segs + blocks + 2, (b, segs, blocks)
        b["sent_again"] = b["frames"] - (2 + segs + blocks + 2)
    fig = {"image_bytes": size, "segments": segs, "transfers": tr,
           "upload_tool": {n: text(f"upload-{n}.out").strip() for n in ("slow", "corrupt", "default")}}
    (BUILD / "download").mkdir(parents=True, exist_ok=True)
    (BUILD / "download" / "figures.json").write_text(json.dumps(fig, indent=1))
    print(json.dumps(fig, indent=1))
