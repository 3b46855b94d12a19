"""The simulated CiA 402 drives, in log mode (no kernel): master frames in,
drive frames out, every expected frame computed by hand from CiA 301/402."""
import os
import struct
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "replay"))
import canlog  # noqa: E402
import sim_drives  # noqa: E402


def run(tmp_path, master_lines, *args):
    mlog = tmp_path / "master.log"
    mlog.write_text("".join(f"({t:.6f}) can0 {f}\n" for t, f in master_lines))
    dlog = tmp_path / "drives.log"
    sp = tmp_path / "sp.jsonl"
    rc = sim_drives.main(["--log-in", str(mlog), "--log-out", str(dlog),
                          "--setpoints", str(sp), "--latency-us", "300", *args])
    assert rc == 0
    return [(round(f.t, 6), canlog.format_line(f).split(" ", 2)[2]) for f in canlog.read_log(str(dlog))]


def frames_of(out, cob):
    return [(t, f) for t, f in out if f.startswith(f"{cob:03X}#")]


START = [(10.000, "000#8200")]          # reset communication, all nodes


def test_boot_up_at_power_on_and_after_reset_communication(tmp_path):
    out = run(tmp_path, START + [(10.500, "080#")], "--nodes", "1,2", "--heartbeat-ms", "0")
    # power-on at the first master frame (t=10.0), then again 20 ms after the reset
    assert out == [(10.0, "701#00"), (10.0, "702#00"), (10.02, "701#00"), (10.02, "702#00")]


def test_late_node_boots_later(tmp_path):
    out = run(tmp_path, [(10.0, "080#"), (11.0, "080#")], "--nodes", "1,2", "--late", "2@250",
              "--heartbeat-ms", "0")
    assert out == [(10.0, "701#00"), (10.25, "702#00")]


def test_sdo_confirm_abort_unknown_readonly_and_upload(tmp_path):
    m = START + [(10.1, "601#2F60600003000000"),     # 0x6060 = 3, 1 byte
                 (10.2, "601#2B17100064000000"),     # 0x1017 = 100 ms
                 (10.3, "601#2300200000000000"),     # 0x2000: no such object
                 (10.4, "601#2300100092010200"),     # 0x1000 is read-only
                 (10.5, "601#4000100000000000"),     # upload 0x1000
                 (10.6, "601#2383600000010000"),     # 0x6083: configured to abort
                 (10.7, "601#2B60600003000000")]     # 0x6060 with 2 bytes: wrong size
    out = run(tmp_path, m, "--nodes", "1", "--abort", "1:6083:00:08000022", "--heartbeat-ms", "0")
    sdo = frames_of(out, 0x581)
    lat = 0.0003 + 0.00002
    assert sdo == [(round(10.1 + lat, 6), "581#6060600000000000"),
                   (round(10.2 + lat, 6), "581#6017100000000000"),
                   (round(10.3 + lat, 6), "581#8000200000000206"),
                   (round(10.4 + lat, 6), "581#8000100002000106"),
                   (round(10.5 + lat, 6), "581#4300100092010200"),
                   (round(10.6 + lat, 6), "581#8083600022000008"),
                   (round(10.7 + lat, 6), "581#8060600010000706")]
    # heartbeat 100 ms after 0x1017 was written (t=10.2), pre-operational 0x7F
    assert frames_of(out, 0x701)[2:4] == [(10.3, "701#7F"), (10.4, "701#7F")]


def enable_sequence(t0, node, target, mode=3):
    """SDO mode, NMT start, then SYNC + RPDO1 per 10 ms: 0x06, 0x07, 0x0F, 0x0F."""
    m = START + [(t0, f"60{node}#2F606000{mode:02X}000000"), (t0 + 0.01, "000#0100")]
    for k, cw in enumerate((0x06, 0x07, 0x0F, 0x0F, 0x0F)):
        t = t0 + 0.02 + 0.01 * k
        m += [(t, "080#"), (t + 0.001, f"20{node}#" + struct.pack("<Hi", cw, target).hex().upper())]
    m += [(t0 + 0.08, "080#")]
    return m


def test_cia402_enable_and_velocity_follow_the_rpdo_on_the_next_sync(tmp_path):
    out = run(tmp_path, enable_sequence(10.1, 1, -500), "--nodes", "1", "--heartbeat-ms", "0")
    tp = [f for _, f in frames_of(out, 0x181)]
    # statusword | 0x0200 remote | 0x0010 voltage (not in switch on disabled);
    # the RPDO sent after SYNC k is actuated at SYNC k+1 and reported then.
    assert tp == ["181#400200000000",    # SYNC 1: switch on disabled
                  "181#310200000000",    # SYNC 2: shutdown -> ready to switch on
                  "181#330200000000",    # SYNC 3: switch on -> switched on
                  "181#37060CFEFFFF",    # SYNC 4: enable -> operation enabled, -500, target reached
                  "181#37060CFEFFFF",
                  "181#37060CFEFFFF"]
    assert struct.unpack("<i", bytes.fromhex("0CFEFFFF"))[0] == -500


def test_no_velocity_outside_profile_velocity_mode(tmp_path):
    out = run(tmp_path, enable_sequence(10.1, 1, 700, mode=0), "--nodes", "1", "--heartbeat-ms", "0")
    tp = [f for _, f in frames_of(out, 0x181)]
    assert tp[-1] == "181#370200000000"  # 0x0237: operation enabled, velocity 0, no bit 10 (target not reached)


def test_fault_emcy_and_fault_reset(tmp_path):
    m = enable_sequence(10.1, 1, 100)
    m += [(10.2, "080#"), (10.201, "201#0F0064000000"),
          (10.21, "080#"), (10.211, "201#800000000000"),   # fault reset (rising edge of bit 7)
          (10.22, "080#"), (10.23, "080#")]
    out = run(tmp_path, m, "--nodes", "1", "--heartbeat-ms", "0", "--fault", "1@195:7300")
    emcy = frames_of(out, 0x081)
    assert emcy == [(10.195, "081#0073010000000000"), (round(10.22 + 0.00032, 6), "081#0000000000000000")]
    tp = [f for t, f in frames_of(out, 0x181) if t > 10.19]
    assert tp == ["181#080200000000",  # 10.2: fault
                  "181#080200000000",  # 10.21: fault (reset not yet actuated)
                  "181#400200000000",  # 10.22: reset actuated: switch on disabled
                  "181#400200000000"]


def test_dead_drive_falls_silent(tmp_path):
    m = enable_sequence(10.1, 1, 100)
    out = run(tmp_path, m, "--nodes", "1,2", "--heartbeat-ms", "10", "--die", "2@150")
    assert [t for t, f in out if f.startswith("702#")][-1] <= 10.15
    assert not [f for t, f in out if t > 10.15 and f[:3] in ("182", "702", "582", "082")]
    assert [t for t, f in out if f.startswith("701#")][-1] >= 10.17


def test_heartbeat_consumer_loss_faults_the_drive(tmp_path):
    # consumer: watch node 0x7F, 30 ms; master heartbeats at 10.11, 10.12, then silence
    m = START + [(10.1, "601#23161001" + struct.pack("<I", 0x7F << 16 | 30).hex().upper()),
                 (10.11, "77F#05"), (10.12, "77F#05"), (10.2, "080#")]
    out = run(tmp_path, m, "--nodes", "1", "--heartbeat-ms", "0")
    emcy = frames_of(out, 0x081)
    assert len(emcy) == 1 and emcy[0][1] == "081#3081010000000000"
    assert 10.15 <= emcy[0][0] <= 10.151


def test_bad_log_line_is_a_file_line_error(tmp_path):
    mlog = tmp_path / "m.log"
    mlog.write_text("(1.000000) can0 080#\n(1.1) can0 80#1\n")
    r = subprocess.run([sys.executable, os.path.join(HERE, "sim_drives.py"), "--log-in", str(mlog),
                        "--log-out", str(tmp_path / "d.log")], capture_output=True, text=True)
    assert r.returncode == 2
    assert f"{mlog}:2: error:" in r.stderr
    assert not (tmp_path / "d.log").exists()


def quick_stop_run(tmp_path, option=None):
    """Enabled at 100 (ramping 40 per SYNC), then quick stop (0x0002) after
    the SYNC of 10.18; TPDO1s of the SYNCs from 10.19 on. `option` is
    written to 0x605A by SDO first (None: the default, 2)."""
    m = enable_sequence(10.1, 1, 100)
    if option is not None:
        m.insert(1, (10.095, "601#2B5A6000" + struct.pack("<H", option).hex().upper() + "0000"))
    m += [(10.181, "201#020000000000")]
    m += [(round(10.19 + 0.01 * k, 3), "080#") for k in range(4)]
    m += [(10.231, "201#0F0000000000"), (10.24, "080#")]    # enable operation again
    out = run(tmp_path, m, "--nodes", "1", "--heartbeat-ms", "0", "--max-step", "40")
    return [f for t, f in frames_of(out, 0x181) if t > 10.185]


def test_quick_stop_option_2_ramps_down_then_switch_on_disabled(tmp_path):
    # CiA 402 0x605A = 2 (what robot.xml writes, and the default): slow
    # down on the quick stop ramp, then transition 12 to switch on
    # disabled; enable operation does not bring it back (no transition 16)
    tp = quick_stop_run(tmp_path)
    assert tp == ["181#17023C000000",   # 10.19: quick stop active (0x0217), 100 -> 60
                  "181#170214000000",   # 10.20: 20
                  "181#400200000000",   # 10.21: at 0: switch on disabled (0x0240)
                  "181#400200000000",   # 10.22
                  "181#400200000000"]   # 10.24: 0x000F from switch on disabled: nothing
    assert tp == quick_stop_run(tmp_path, 2)


def test_quick_stop_option_6_stays_in_quick_stop_active(tmp_path):
    tp = quick_stop_run(tmp_path, 6)
    assert tp == ["181#17023C000000", "181#170214000000",
                  "181#170200000000",   # 10.21: stopped, still quick stop active
                  "181#170200000000",
                  "181#370600000000"]   # 10.24: transition 16, operation enabled (target 0 reached)


def test_quick_stop_option_0_switches_the_power_stage_off(tmp_path):
    tp = quick_stop_run(tmp_path, 0)
    assert tp[0] == "181#400200000000"  # at once: switch on disabled, velocity 0


def test_a_late_read_still_sees_the_bus_as_it_was():
    """The socketcan loop can read its socket late (a starved process under
    TCG); it hands each frame over at the bus time the kernel stamped it
    with (DriveSet.on_frame_at). A reset and the SDO request the master
    sent 25 ms after it, once the drive had booted (20 ms), read together:
    the request is answered. Handed over at the read time instead, the
    request met a drive still in its reset and went unanswered."""
    cfg = sim_drives.parse_config(["--log-in", "unused", "--log-out", "unused", "--nodes", "1",
                                   "--heartbeat-ms", "0", "--latency-us", "300"])
    reset = canlog.Frame(10.0, 0x000, bytes([0x81, 1]))
    sdo = canlog.Frame(10.025, 0x601, bytes.fromhex("2F60600003000000"))

    def answers(out):
        return [canlog.format_line(f).split(" ", 2)[2] for _, f in out if f.id == 0x581]
    ds = sim_drives.DriveSet(cfg, 10.0)
    ds.on_time(10.0)
    assert answers(ds.on_frame_at(10.0, reset) + ds.on_frame_at(10.025, sdo)) == ["581#6060600000000000"]
    late = sim_drives.DriveSet(cfg, 10.0)
    late.on_time(10.0)
    assert answers(late.on_frame(10.03, reset) + late.on_frame(10.03, sdo)) == []
