#!/usr/bin/env python3
"""make_seeds.py - (re)write the committed seed corpora of tests/fuzz/corpus/.

The text harnesses (env, scenario, canlog) start from small files of the
host_sim test corpora; the binary harnesses (engine, envlink, master) from a
few hand-built inputs in each harness's record format (see the harness's
comment). Run it by hand after a format change:
    .venv/bin/python tests/fuzz/make_seeds.py
"""
import pathlib
import shutil
import struct

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "fuzz" / "corpus"

ENV = ["good_table1.xml", "recording_mixed.xml", "doctype.xml", "too_many_objects.xml",
       "nan_value.xml", "malformed_unclosed.xml", "no_radius_ok.xml"]
SCENARIO = ["good.xml", "three_errors.xml", "velocity_and_waypoints.xml", "doctype.xml",
            "goal_four_errors.xml"]


def write(harness, name, data):
    d = CORPUS / harness
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data)


def engine_seeds():
    # mode byte, then count, then per object: cls u8, distance u32, heading u32, radius u32
    def obj(cls, d, h, r):
        return struct.pack("<BIII", cls, d & 0xFFFFFFFF, h & 0xFFFFFFFF, r & 0xFFFFFFFF)
    # mode 2: count from one byte, values mapped into range
    table1 = bytes([2, 3]) + obj(0, 999 * 16, 0, 5 * 16) + obj(1, 600 * 16, 30 * 16, 60 * 16) \
        + obj(1, 900 * 16, 330 * 16, 80 * 16)
    write("engine", "table1", table1)
    write("engine", "one_too_many", bytes([1]))
    raw = bytes([4 | 2, 2]) + obj(7, 0xFFFFFFFF, 0x7FFFFFFF, 0x80000000) + obj(1, 5, 5, 5)
    write("engine", "raw_out_of_range", raw)
    write("engine", "empty_then_full", bytes([2, 0, 2, 64]) + obj(1, 100, 100, 100) * 64)


def envlink_seeds():
    # now u32, seq u32, then records: op 3 = encoded snapshot (count, objects), op 2 = time
    snap = bytes([3, 2]) + struct.pack("<BIHH", 0, 999 * 16, 80, 0) + struct.pack("<BIHH", 1, 600 * 16, 960, 480)
    write("envlink", "two_snapshots", struct.pack("<II", 1000, 0) + snap + bytes([2, 10]) + snap)
    write("envlink", "stale", struct.pack("<II", 0, 7) + snap + bytes([0x12, 200]) + snap)
    # a raw link frame: op 0x10 (steered), flags EFF, id, dlc, data
    raw = bytes([0x10, 0x02]) + struct.pack("<I", 0x00FF0000) + bytes([8]) + bytes(8)
    write("envlink", "raw_end_frame", struct.pack("<II", 5, 0) + raw)


def master_seeds():
    write("master", "boot_only", bytes([0]) + bytes([0x03 | (31 << 3)]) * 4)
    write("master", "run_then_emcy", bytes([100, 0x07, 0x10, 0x23, 0x03 | (31 << 3)]))
    # run, then inject a TPDO1 from node 2 with a bad DLC, then time
    tpdo = bytes([0x00, 0x80 | (2 << 3) | 2, 5]) + bytes([0x37, 0x02, 0, 0, 0, 0, 0, 0])
    write("master", "run_bad_tpdo", bytes([100]) + tpdo + bytes([0x03 | (20 << 3)]))
    write("master", "bus_off_and_back", bytes([100, 0x04 | 0x08 | 0x10, 0x03 | (31 << 3), 0x04 | 0x08,
                                               0x03 | (31 << 3)]))


def closedloop_seeds():
    # mode byte (0 run + --can-in, 1 run, 2 replay + --can-in, 3 a device), variant byte,
    # then the XML, "\n@@\n", the candump log (fuzz_closedloop.c)
    sc = (ROOT / "tests/host_sim/golden/short.xml").read_bytes()
    t5 = (ROOT / "host_sim/scenarios/paper-T5.xml").read_bytes()
    drives = (ROOT / "tests/replay/cases/clean-run/drives.log").read_text().splitlines()
    log = ("\n".join(drives[:200]) + "\n").encode()
    rec = (ROOT / "tests/replay/envs/target-near.xml").read_text().splitlines()
    near = ("\n".join(rec[:18]) + "\n</recording>\n").encode()  # every seed within run.sh's -max_len 8192
    jump = (b'<recording>\n<object t="0.1"><target><distance>999</distance><heading>10</heading></target>'
            b'</object>\n<object t="3599"><target><distance>999</distance><heading>10</heading></target>'
            b"</object>\n</recording>\n")
    write("closedloop", "run_can_in", bytes([0, 40]) + sc + b"\n@@\n" + log)
    write("closedloop", "run_drive_models", bytes([1, 60]) + t5)
    # issue 22: a survive task (no goal object), and a follow one
    survive = (ROOT / "host_sim/scenarios/survive-crossing.xml").read_bytes()
    follow = t5.replace(b"  <reach_distance>50</reach_distance>\n",
                        b'  <goal object="T1" task="follow" min="0" max="900" settle="1"/>\n')
    assert follow != t5
    write("closedloop", "run_survive", bytes([1, 60]) + survive)
    write("closedloop", "run_follow", bytes([1, 60]) + follow)
    write("scenario", "goal_survive.xml", survive)
    write("scenario", "goal_follow.xml", follow)
    write("closedloop", "replay_can_in", bytes([2, 0]) + near + b"\n@@\n" + log[:4000])
    write("closedloop", "replay_time_jump", bytes([2, 0]) + jump + b"\n@@\n" + log)
    write("closedloop", "can_in_dev_zero", bytes([3, 0]) + sc)
    write("closedloop", "scenario_dev_urandom", bytes([3, 3]) + sc)
    write("closedloop", "recording_dev_zero", bytes([3, 6]) + near)


def kbbind_seeds():
    # mode byte (bit 0: recompute the CRC), then the image; the default
    # base's whole image is made by the build (mk/90-reliability.mk)
    head = struct.pack("<4sHHIIIIIHH", b"RBKI", 1, 96, 96, 0, 2, 2, 0, 0, 16) + bytes(32) + b"tiny".ljust(32, b"\0")
    write("kbbind", "header_only", bytes([1]) + head)
    write("kbbind", "bad_magic", bytes([0]) + b"RBKJ" + head[4:])


def main():
    for name in ENV:
        write("env", name, (ROOT / "tests/host_sim/corpus/env" / name).read_bytes())
    for name in SCENARIO:
        write("scenario", name, (ROOT / "tests/host_sim/corpus/scenario" / name).read_bytes())
    log = (ROOT / "tests/host_sim/golden/short.log").read_text().splitlines()
    write("canlog", "golden_head.log", ("\n".join(log[:40]) + "\n").encode())
    write("canlog", "kinds.log", b"(0000000001.000000) can0 123#R\n(0000000001.000100) can0 1E000000#R8\n"
          b"(0000000002.000000) can0 20000004#0000000000000000\n(0000000003.000000) vcan0 7FF#01.02.03\n"
          b"# comment\n\n(bad\n")
    engine_seeds()
    envlink_seeds()
    master_seeds()
    closedloop_seeds()
    kbbind_seeds()


if __name__ == "__main__":
    main()
