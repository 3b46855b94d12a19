"""CAN frame replay: the log format and the comparison tool (hand-made
logs), then every case in tests/replay/cases/ replayed through robutt-sim
and compared frame for frame (id, DLC, data, time within one period) with
its hand-checked expected.log."""
import json
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import canlog  # noqa: E402
import compare  # noqa: E402

ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "integration"))
import robot_xml  # noqa: E402

PERIOD_MS = robot_xml.load_robot(os.path.join(ROOT, "knowledge", "marmot", "robot.xml")).timing["control_period"]
BUILD = os.path.join(ROOT, os.environ.get("ROBUTT_BUILD", "build"))
SIM = os.path.join(BUILD, "host", "robutt-sim")
CASES = os.path.join(HERE, "cases")
REQUIRED = ["clean-run", "late-boot", "sdo-abort", "heartbeat-loss", "emcy", "fault-reset"]


# ---- the log format ---------------------------------------------------------

def test_parse_and_format_round_trip():
    for line in ["(1.000000) can0 000#8200", "(12.345678) vcan0 201#0F00E8030000",
                 "(0.000001) can0 7FF#R", "(0.000001) can0 123#R8", "(2.500000) can0 1FFFFFFF#01",
                 "(3.000000) can0 080#"]:
        assert canlog.format_line(canlog.parse_line(line)) == line


def test_parse_rejects_fd_odd_hex_and_big_ids():
    for bad in ["(1.0) can0 123##0112", "(1.0) can0 123#ABC", "(1.0) can0 800#00",
                "(1.0) can0 123#001122334455667788", "can0 123#00"]:
        with pytest.raises(canlog.LogError, match=r"^x\.log:7: error: "):
            canlog.parse_line(bad, "x.log:7")


@pytest.mark.parametrize("frame,words", [
    ("000#0102", "NMT start: node 2"),
    ("000#8101", "NMT reset node: node 1"),
    ("000#8200", "NMT reset communication: all nodes"),
    ("080#", "SYNC"),
    ("083#1023010000000000", "EMCY node 3: error 0x2310 (continuous over-current), register 0x01, vendor 0000000000"),
    ("182#2706F4FFFFFF", "TPDO1 node 2: statusword 0x0627 (operation enabled), velocity actual -12"),
    ("201#0200E8030000", "RPDO1 node 1: controlword 0x0002 (quick stop), target velocity 1000"),
    ("602#2F60600003000000", "SDO download request to node 2: 0x6060:00 = 3 (0x03, 1 byte)"),
    ("582#6060600000000000", "SDO download confirmed by node 2: 0x6060:00"),
    ("581#8017100011000906", "SDO abort answer from node 1: 0x1017:00 code 0x06090011 (sub-index does not exist)"),
    ("703#00", "boot-up node 3"),
    ("701#05", "heartbeat node 1: operational"),
    ("201#0F00", "RPDO1 node 1 [2] 0F00 (expected 6 bytes)"),
])
def test_frames_in_words(frame, words):
    assert canlog.describe(canlog.parse_line(f"(1.000000) can0 {frame}")) == words


def test_master_and_drive_frames_are_told_apart():
    nodes = {1, 2, 3}
    drive = ["081#0000000000000000", "181#000000000000", "581#6000000000000000", "701#05"]
    master = ["000#0100", "080#", "201#000000000000", "601#4000100000000000", "77F#05", "704#05"]
    for f in drive:
        assert canlog.is_drive_frame(canlog.parse_line(f"(1.0) can0 {f}"), nodes), f
    for f in master:
        assert not canlog.is_drive_frame(canlog.parse_line(f"(1.0) can0 {f}"), nodes), f


# ---- the comparison tool ------------------------------------------------------

LOG = ["(10.000000) can0 000#8200", "(10.100000) can0 080#",
       "(10.100200) can0 201#0F0064000000", "(10.120000) can0 080#"]


def write(tmp_path, name, lines):
    p = tmp_path / name
    p.write_text("".join(line + "\n" for line in lines))
    return str(p)


def test_identical_logs_match(tmp_path, capsys):
    e = write(tmp_path, "e.log", LOG)
    assert compare.main([e, e]) == 0
    assert "4 frames match" in capsys.readouterr().out


def test_first_data_difference_is_decoded(tmp_path, capsys):
    e = write(tmp_path, "e.log", LOG)
    a = write(tmp_path, "a.log", LOG[:2] + ["(10.100200) can0 201#0F0000000000"] + LOG[3:])
    assert compare.main([e, a]) == 1
    out = capsys.readouterr().out
    assert "frame 3 differs in data" in out
    assert "expected: +   0.1002 s  201#0F0064000000" in out
    assert "RPDO1 node 1: controlword 0x000F (enable operation), target velocity 100" in out
    assert "RPDO1 node 1: controlword 0x000F (enable operation), target velocity 0" in out


def test_time_is_checked_within_one_period(tmp_path, capsys):
    e = write(tmp_path, "e.log", LOG)
    late = write(tmp_path, "late.log", LOG[:3] + ["(10.140001) can0 080#"])   # +20.001 ms
    ok = write(tmp_path, "ok.log", LOG[:3] + ["(10.139000) can0 080#"])       # +19 ms
    assert compare.main([e, ok, "--period-ms", "20"]) == 0
    assert compare.main([e, late, "--period-ms", "20"]) == 1
    assert "frame 4 differs in time (+20.0 ms, tolerance 20.0 ms)" in capsys.readouterr().out


def test_missing_extra_and_dlc(tmp_path, capsys):
    e = write(tmp_path, "e.log", LOG)
    short = write(tmp_path, "s.log", LOG[:3])
    assert compare.main([e, short]) == 1
    assert "frame 4 actual log ends early (4 expected, 3 actual)" in capsys.readouterr().out
    dlc = write(tmp_path, "d.log", LOG[:2] + ["(10.100200) can0 201#0F00640000"] + LOG[3:])
    assert compare.main([e, dlc]) == 1
    assert "frame 3 differs in DLC (6 expected, 5 actual)" in capsys.readouterr().out


def test_bad_input_is_a_file_line_error(tmp_path, capsys):
    e = write(tmp_path, "e.log", LOG)
    bad = write(tmp_path, "bad.log", LOG[:1] + ["(10.1) can0 80#"])
    assert compare.main([e, bad]) == 2
    assert f"{bad}:2: error:" in capsys.readouterr().err


# ---- the replay cases ---------------------------------------------------------

def case_dirs():
    if not os.path.isdir(CASES):
        return []
    return sorted(d for d in os.listdir(CASES) if os.path.isfile(os.path.join(CASES, d, "case.json")))


def test_every_required_case_exists():
    missing = [c for c in REQUIRED if c not in case_dirs()]
    assert not missing, f"replay cases missing from {CASES}: {missing} (tests/replay/README.md)"


@pytest.mark.parametrize("name", case_dirs() or ["(no cases)"])
def test_case_replays_frame_for_frame(name, tmp_path):
    assert os.access(SIM, os.X_OK), f"{SIM} is not built (make host)"
    d = os.path.join(CASES, name)
    with open(os.path.join(d, "case.json")) as f:
        case = json.load(f)
    assert case.get("reviewed"), f"{name}: expected.log not checked by hand yet (tests/replay/README.md)"
    out = os.path.join(BUILD, "replay", name)
    os.makedirs(out, exist_ok=True)
    master = os.path.join(out, "master.log")
    if os.path.exists(master):
        os.unlink(master)
    cmd = [SIM, "replay", os.path.join(d, case["env"]), "--out", out,
           "--can-in", os.path.join(d, case["drives"]), "--can-log", master]
    if case.get("period_ms"):
        cmd += ["--period-ms", str(case["period_ms"])]
    cmd += case.get("sim_args", [])
    if case.get("kb"):  # the base the case was recorded with (bound by --kb)
        cmd += ["--kb", os.path.join(ROOT, case["kb"])]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert os.path.exists(master), f"robutt-sim wrote no CAN log (exit {r.returncode}): {r.stderr}"
    nodes = ",".join(map(str, case["nodes"]))
    period = PERIOD_MS          # time within one control period (robot.xml)
    rc = compare.main([os.path.join(d, case["expected"]), master, "--only", f"master:{nodes}",
                       "--period-ms", str(period)])
    assert rc == 0, f"{name}: replayed master differs from expected.log (see above)"
