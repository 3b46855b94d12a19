"""Assertions on one guest run of guest/suite.sh (results in
$ROBUTT_SC_RESULTS, written by run-suite.sh). Not collected on its own:
run-suite.sh runs it right after the guest powers off, so every check here
looks at frames that really went through the kernel's vcan0.

Figures (boot and total time, frames captured per second, SYNC period
jitter) are printed and written to build/socketcan/figures.json."""
import json
import os
import statistics
import struct
import sys
import xml.etree.ElementTree as ET

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "replay"))
import canlog  # noqa: E402
import robot_xml  # noqa: E402

RES = os.environ.get("ROBUTT_SC_RESULTS", "")
NODES = (1, 2, 3)


def res(name):
    return os.path.join(RES, name)


def phases():
    with open(res("phases")) as f:
        return dict(line.split() for line in f if line.strip())


def load(name):
    return canlog.read_log(res(name))


def sync_stats(frames):
    """SYNC intervals (ms): mean, stdev, min, max."""
    ts = [f.t for f in frames if f.id == 0x080 and not f.rtr]
    iv = [(b - a) * 1e3 for a, b in zip(ts, ts[1:])]
    if len(iv) < 2:
        return None
    return {"syncs": len(ts), "mean_ms": round(statistics.mean(iv), 3),
            "stdev_ms": round(statistics.stdev(iv), 3),
            "min_ms": round(min(iv), 3), "max_ms": round(max(iv), 3)}


def per_sync_windows(frames):
    """Frames between consecutive SYNCs: list of lists (the last, open one dropped)."""
    win, cur = [], None
    for f in frames:
        if f.id == 0x080:
            if cur is not None:
                win.append(cur)
            cur = []
        elif cur is not None:
            cur.append(f)
    return win


@pytest.fixture(scope="module", autouse=True)
def results_present():
    assert RES, "ROBUTT_SC_RESULTS is not set: run `make test-socketcan` (tests/integration/run-suite.sh)"
    assert os.path.exists(res("rc")), f"{RES}: the guest wrote no exit code"


def test_guest_booted_and_powered_off():
    with open(res("vm-times.json")) as f:
        t = json.load(f)
    assert t["boot_s"] is not None and t["qemu_exit"] == 0


def test_kernel_path_candump_sees_cansend():
    assert phases()["smoke"] == "0"
    fr = load("smoke.log")
    assert [(f.iface, f.id, f.data) for f in fr] == [("vcan0", 0x123, bytes.fromhex("DEADBEEF"))]


def test_ksoftirqd_runs_above_the_suites_real_time_processes():
    """prelude.sh: frames reach the sockets in softirqs, which this kernel
    hands to ksoftirqd whenever it is runnable (docs/socketcan.md)."""
    with open(res("ksoftirqd")) as f:
        lines = [ln for ln in f.read().splitlines() if ln.strip()]
    assert lines, "prelude.sh found no ksoftirqd"
    for ln in lines:
        assert "SCHED_FIFO" in ln and ln.rstrip().endswith("priority: 80"), ln


def test_frames_reach_a_real_time_reader_while_a_lower_task_computes():
    """fixtures/delivery_probe.py: 300 frames 10 ms apart from FIFO 50 to a
    reader at FIFO 40 (the drives' priority) while a task at FIFO 30 sends
    a burst and computes for 300 ms. With ksoftirqd an ordinary task they
    reached it about 340 ms late and some not at all, when the burst had
    woken ksoftirqd (2 of 8 runs without the remedy; the CI failure it
    explains needed the same); prelude.sh raises it."""
    with open(res("delivery.out")) as f:
        out = f.read()
    assert phases()["delivery"] == "0", out
    fields = out.split()
    assert fields[0] == "frames" and fields[2] == "worst_ms", out
    assert int(fields[1]) == 300, f"frames lost: {out}"
    # a control period is 10 ms; the master's TPDO1 limit is 30 ms
    assert float(fields[3]) < 5.0, f"a frame reached the reader late: {out}"


class TestSimulatedDrivesAgainstStandInMaster:
    """tests/integration/fixtures/mini_master.py drives sim_drives.py on vcan0."""

    def test_stand_in_master_passed(self):
        with open(res("selftest-master.out")) as f:
            out = f.read()
        assert phases()["selftest"] == "0", out

    def test_every_drive_booted_after_the_reset(self):
        fr = load("selftest.log")
        reset = next(i for i, f in enumerate(fr) if f.id == 0 and f.data == b"\x82\x00")
        boots = {f.id - 0x700 for f in fr[reset:] if 0x701 <= f.id <= 0x703 and f.data == b"\x00"}
        assert boots == set(NODES)

    def test_sdo_abort_only_where_configured(self):
        fr = load("selftest.log")
        aborts = [f for f in fr if 0x581 <= f.id <= 0x583 and f.data[0] == 0x80]
        assert [(f.id, f.data.hex()) for f in aborts] == [(0x582, "8083600030000906")]
        confirms = [f for f in fr if 0x581 <= f.id <= 0x583 and f.data[0] == 0x60]
        assert len(confirms) == 3 * 3 - 1

    def test_one_tpdo_and_one_rpdo_per_node_per_sync(self):
        # counted, not timed: under TCG an answer may land after the next SYNC
        fr = load("selftest.log")
        start = max(i for i, f in enumerate(fr) if f.id == 0 and f.data[:1] == b"\x01")
        syncs = sum(1 for f in fr[start:] if f.id == 0x080)
        assert syncs >= 50
        for n in NODES:
            assert sum(1 for f in fr[start:] if f.id == 0x180 + n) == syncs, f"node {n}: TPDO1 count"
            assert sum(1 for f in fr[start:] if f.id == 0x200 + n) == syncs, f"node {n}: RPDO1 count"

    def test_drives_decoded_the_targets(self):
        with open(res("selftest-setpoints.jsonl")) as f:
            sp = [json.loads(line) for line in f]
        want = {1: 100, 2: -200, 3: 300}
        for n in NODES:
            last = [s for s in sp if s["node"] == n][-20:]
            assert len(last) == 20
            assert all(s["target"] == want[n] and s["controlword"] == 0x0F
                       and s["state"] == "operation enabled" for s in last)


def test_figures():
    with open(res("vm-times.json")) as f:
        t = json.load(f)
    figs = {"guest_boot_s": t["boot_s"], "guest_total_s": t["total_s"]}
    for name in ("selftest", "robutt"):
        if not os.path.exists(res(name + ".log")):
            continue
        fr = load(name + ".log")
        if len(fr) > 1:
            span = fr[-1].t - fr[0].t
            figs[name + "_frames"] = len(fr)
            figs[name + "_frames_per_s"] = round(len(fr) / span, 1) if span > 0 else None
        figs[name + "_sync_period"] = sync_stats(fr)
    if os.path.exists(res("robutt-attempts")):
        with open(res("robutt-attempts")) as f:
            figs["robutt_attempts"] = [line.strip() for line in f if line.strip()]
    out = os.path.join(os.path.dirname(RES), "figures.json")
    with open(out, "w") as f:
        json.dump(figs, f, indent=1, sort_keys=True)
    print("\nsocketcan figures:", json.dumps(figs, sort_keys=True))
    assert figs["selftest_frames"] > 0


# ---- Robutt's master (build/host/robutt-sim) ------------------------------------

ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
ROBOT = robot_xml.load_robot(os.path.join(ROOT, os.environ.get("KB", "knowledge/marmot"), "robot.xml"))
PERIOD_MS = ROBOT.timing["control_period"]
KILLED = ROBOT.node_ids[0]
OTHERS = ROBOT.node_ids[1:]
CMD = {1: 0x2F, 2: 0x2B, 4: 0x23}          # expedited download of 1 / 2 / 4 bytes
QUICK_STOP, ENABLE_OP = 0x0002, 0x000F
STEADY_PERIODS = 20                        # the last periods before the kill


def rpdo(f):
    return struct.unpack("<Hi", f.data[:6])


def crisp_outputs():
    """(speed, phy, jog) of every step robutt-sim wrote with --out."""
    out = []
    d = res("robutt-out")
    for name in sorted(os.listdir(d)):
        root = ET.parse(os.path.join(d, name)).getroot()
        out.append(tuple(float(root.findtext(k)) for k in ("speed", "phy", "jog")))
    return out


def sync_indices(fr):
    """Each frame's period: the index of the next SYNC (for a SYNC, its own).
    The master sends a period's three RPDOs right before that period's SYNC,
    and reads what the drives sent at the next SYNC."""
    idx, k = [], 0
    for f in fr:
        idx.append(k)
        if f.id == 0x080:
            k += 1
    return idx


def squeeze(seq):
    """Drop immediate repeats (an SDO request retried after a timeout)."""
    return [x for i, x in enumerate(seq) if i == 0 or x != seq[i - 1]]


def bus_setpoints(fr, nodes):
    """What a CiA 402 drive on this bus decodes, from the frames alone (the
    reference for the simulated drives): per node, the (controlword, target)
    of the last RPDO1 before each SYNC while it is operational (NMT start
    makes it so; stop, pre-operational and the resets end it)."""
    op, pend = set(), {}
    out = {n: [] for n in nodes}
    for f in fr:
        if f.id == 0x000 and len(f.data) == 2:
            for n in (nodes if f.data[1] == 0 else [f.data[1]]):
                if n not in out:
                    continue
                if f.data[0] == 0x01:
                    op.add(n)
                elif f.data[0] in (0x02, 0x80, 0x81, 0x82):
                    op.discard(n)
                    pend.pop(n, None)
        elif f.id == 0x080:
            for n in nodes:
                if n in op and n in pend:
                    out[n].append(pend.pop(n))
        elif 0x201 <= f.id <= 0x27F and f.id - 0x200 in op and len(f.data) >= 6:
            pend[f.id - 0x200] = rpdo(f)
    return out


def first_difference(a, b):
    """Index of the first element where a and b differ (None if equal)."""
    for i, (x, y) in enumerate(zip(a, b)):
        if x != y:
            return i
    return None if len(a) == len(b) else min(len(a), len(b))


def kernel_drops():
    """What the guest's kernel says it dropped, for the messages: each drive
    process's socket (sim_drives' summary) and the receive backlog (the
    second column of /proc/net/softnet_stat, per CPU)."""
    out = []
    for name in ("robutt-drives.err", "robutt-replay-drives.err"):
        if os.path.exists(res(name)):
            with open(res(name)) as f:
                out += [line.strip() for line in f if line.startswith("sim_drives: ")]
    if os.path.exists(res("softnet_stat")):
        with open(res("softnet_stat")) as f:
            out.append("softnet backlog drops: " + " ".join(str(int(line.split()[1], 16)) for line in f))
    return "; ".join(out)


def master_frames(fr):
    return [(f.id, f.data) for f in fr if not canlog.is_drive_frame(f, set(NODES))]


class TestRobuttMaster:
    def test_robutt_sim_ran(self):
        ph = phases()
        assert "robutt-run" in ph, "guest/robutt.sh did not run"
        if ph["robutt-run"] == "127":
            pytest.fail("build/host/robutt-sim is not built (make host): the Robutt checks cannot run")
        with open(res("robutt-sim.err")) as f:
            err = f.read()
        with open(res("robutt-attempts")) as f:
            attempts = f.read()
        assert ph["robutt-run"] == "0", (f"robutt-run phase rc {ph['robutt-run']}; attempts (k ok simrc ...):\n"
                                         f"{attempts}robutt-sim stderr:\n{err}")

    def frames(self):
        if phases().get("robutt-run") != "0":
            pytest.fail("robutt-run phase failed (see test_robutt_sim_ran)")
        return load("robutt.log")

    def test_boot_sequence_completes_for_every_drive(self):
        """NMT reset node, boot-up, robot.xml's start-up SDO list in order
        (each confirmed), NMT start, then the CiA 402 enable sequence
        0x0006, 0x0007, 0x000F up to operation enabled."""
        fr = self.frames()
        for n in ROBOT.node_ids:
            i = next((k for k, f in enumerate(fr) if f.id == 0 and f.data == bytes([0x81, n])), None)
            assert i is not None, f"no NMT reset node {n}"
            b = next((k for k in range(i, len(fr)) if fr[k].id == 0x700 + n and fr[k].data == b"\0"), None)
            assert b is not None, f"node {n} never booted after its reset"
            start = next((k for k in range(b, len(fr)) if fr[k].id == 0 and fr[k].data == bytes([0x01, n])), None)
            assert start is not None, f"node {n} was never started"
            reqs = squeeze([f.data for f in fr[b:start] if f.id == 0x600 + n])
            want = [bytes([CMD[e.size], e.index & 0xFF, e.index >> 8, e.sub]) + struct.pack("<I", e.value)
                    for e in ROBOT.startup_sdos(n)]
            assert [r.hex() for r in reqs] == [w.hex() for w in want], f"node {n}: start-up SDOs"
            answers = squeeze([f.data for f in fr[b:start + 1] if f.id == 0x580 + n])
            assert [a.hex() for a in answers] == [(b"\x60" + w[1:4] + bytes(4)).hex() for w in want]
            cws = []
            for f in fr[start:]:
                if f.id == 0x200 + n and (not cws or cws[-1] != rpdo(f)[0]):
                    cws.append(rpdo(f)[0])
                if f.id == 0x180 + n and f.data[0] & 0x6F == 0x27:
                    break
            else:
                pytest.fail(f"node {n} never reached operation enabled")
            assert cws == [0x0000, 0x0006, 0x0007, 0x000F] or cws == [0x0006, 0x0007, 0x000F], \
                f"node {n}: controlwords {[hex(c) for c in cws]}"

    def run_frames(self):
        """From the first SYNC after all three report operation enabled to
        node 1's last frame (the kill)."""
        fr = self.frames()
        last1 = max(f.t for f in fr if canlog.is_drive_frame(f, {KILLED}))
        first_all = max(min(f.t for f in fr if f.id == 0x180 + n and f.data[0] & 0x6F == 0x27)
                        for n in ROBOT.node_ids)
        return [f for f in fr if first_all < f.t <= last1]

    def test_one_sync_and_three_rpdos_per_control_period(self):
        win = per_sync_windows(self.run_frames())
        assert len(win) >= 100
        for w in win:
            assert sorted(f.id for f in w if 0x200 < f.id < 0x280) == [0x200 + n for n in ROBOT.node_ids], \
                [canlog.describe(f) for f in w]
        st = sync_stats([f for f in self.run_frames() if f.id == 0x080])
        assert abs(st["mean_ms"] - PERIOD_MS) < 0.05 * PERIOD_MS, f"SYNC period {st} vs {PERIOD_MS} ms"

    def test_steady_state_setpoints_match_the_kinematics_of_the_crisp_outputs(self):
        fr = self.run_frames()
        steady = per_sync_windows(fr)[-STEADY_PERIODS:]
        per = {n: {rpdo(f) for w in steady for f in w if f.id == 0x200 + n} for n in ROBOT.node_ids}
        for n in ROBOT.node_ids:
            assert len(per[n]) == 1, f"node {n}: setpoints not steady: {sorted(per[n])}"
            assert next(iter(per[n]))[0] == ENABLE_OP
        crisp = set(crisp_outputs())
        assert len(crisp) == 1, f"the recording's crisp outputs are not constant: {sorted(crisp)}"
        speed, phy, jog = next(iter(crisp))
        want = robot_xml.wheel_velocities(ROBOT, speed, phy, jog)
        got = [next(iter(per[n]))[1] for n in ROBOT.node_ids]
        assert any(v != 0 for v in got), "the robot does not move"
        for n, g, w in zip(ROBOT.node_ids, got, want):
            assert abs(g - w) <= 1.0, (f"node {n}: RPDO target velocity {g}, kinematics of speed {speed} "
                                       f"phy {phy} jog {jog} give {w:.2f}")

    def test_killing_one_drive_stops_the_other_two_within_two_periods(self):
        """Detection, on the master's clock: it reads the bus once per period,
        right before it sends the SYNC, so node 1's last TPDO1 (heartbeat) is
        seen at the next SYNC, and the loss is detected at the first SYNC
        more than pdo_timeout (heartbeat drive_timeout) after that. By then
        plus two periods both other drives must have velocity 0, with quick
        stop (0x0002) from the next period on, and never move again."""
        fr = self.frames()
        with open(res("robutt-attempts")) as f:
            last = [line.split() for line in f if line.strip()][-1]
        with open(res("robutt-sim.err")) as f:
            err = f.read()
        # robutt-sim ends with exit 5 when its master stops the robot; 0
        # would mean the recording ran out before the loss was detected
        assert last[2] == "5" and f"node {KILLED}" in err, \
            f"robutt-sim exit {last[2]}, not 5 for node {KILLED}'s loss; stderr:\n{err}"
        idx = sync_indices(fr)
        sync_at = [k for k, f in enumerate(fr) if f.id == 0x080]

        def seen(cob):
            last = max(k for k, f in enumerate(fr) if f.id == cob)
            return idx[last]            # index of the first SYNC after it

        tp, hb = ROBOT.canopen["pdo_timeout"], ROBOT.canopen["drive_timeout"]
        detect = min(seen(0x180 + KILLED) + tp // PERIOD_MS + 1, seen(0x700 + KILLED) + hb // PERIOD_MS + 1)
        assert detect < len(sync_at), "the capture ends before the loss could be detected"
        for n in OTHERS:
            zero = next((k for k, f in enumerate(fr) if f.id == 0x200 + n and idx[k] > seen(0x180 + KILLED)
                         and rpdo(f)[1] == 0), None)
            assert zero is not None, f"node {n} never got velocity 0 after node {KILLED} died"
            late = idx[zero] - detect
            assert late <= 2, (f"node {n}: velocity 0 in period {idx[zero]}, {late} periods after detection "
                               f"(period {detect}: pdo_timeout {tp} ms, drive_timeout {hb} ms)")
            later = [rpdo(f) for k, f in enumerate(fr) if k > zero and f.id == 0x200 + n]
            assert later and all(v == 0 for _, v in later), f"node {n} was set moving again"
            assert all(cw == QUICK_STOP for cw, _ in later[1:]), f"node {n}: no quick stop after the zero"

    def test_canplayer_replay_decodes_the_same_setpoints(self):
        assert phases().get("robutt-replay") == "0"

        def seq(path, node):
            with open(path) as f:
                return [(s["controlword"], s["target"]) for s in map(json.loads, f) if s["node"] == node]
        live = {KILLED: seq(res("robutt-n1-setpoints.jsonl"), KILLED)}
        for n in OTHERS:
            live[n] = seq(res("robutt-n23-setpoints.jsonl"), n)
        # where a difference comes from, stream by stream: what the master
        # sent (its own --can-log) against the capture canplayer played,
        # that against what canplayer put on the bus, and each set of drives
        # against the reference decode of its own bus
        live_bus, replay_bus = load("robutt.log"), load("robutt-replay.log")
        sent, cap, played = master_frames(load("robutt-master.log")), master_frames(live_bus), \
            master_frames(replay_bus)
        i = first_difference(sent, cap)
        assert i is None, (f"the live capture differs from what robutt-sim sent at its master frame {i} "
                           f"(sent {len(sent)}, captured {len(cap)}): candump lost or added frames ({kernel_drops()})")
        i = first_difference(cap, played)
        assert i is None, (f"canplayer's replay differs from the capture it played at master frame {i} "
                           f"(captured {len(cap)}, replayed {len(played)}; {kernel_drops()})")
        ref_live = bus_setpoints(live_bus, ROBOT.node_ids)
        ref_replay = bus_setpoints(replay_bus, ROBOT.node_ids)
        replayed = {n: seq(res("robutt-replay-setpoints.jsonl"), n) for n in ROBOT.node_ids}
        for n in ROBOT.node_ids:
            again = replayed[n]
            i = first_difference(again, ref_replay[n])
            assert i is None, (f"node {n}: the replay's drives decoded {again[i:i + 3]} at setpoint {i} where "
                               f"their bus carried {ref_replay[n][i:i + 3]} ({len(again)} of "
                               f"{len(ref_replay[n])} decoded): the drive process missed frames ({kernel_drops()})")
            i = first_difference(live[n], ref_live[n])
            assert i is None or (n == KILLED and i == len(live[n])), (
                f"node {n}: the live drives decoded {live[n][i:i + 3]} at setpoint {i} where the bus "
                f"carried {ref_live[n][i:i + 3]} ({len(live[n])} of {len(ref_live[n])} decoded; {kernel_drops()})")
        for n in ROBOT.node_ids:
            again = replayed[n]
            assert len(live[n]) >= 100, f"node {n} decoded only {len(live[n])} setpoints live"
            assert any(v != 0 for _, v in live[n])
            if n == KILLED:     # killed: its last lines may not have reached the file
                assert again[:len(live[n])] == live[n]
            else:
                assert again == live[n], f"node {n}: replayed setpoints differ from the live ones"
