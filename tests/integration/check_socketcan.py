"""Assertions on one guest run of guest/suite.sh (results in
$ROBUTT_SC_RESULTS, written by run-suite.sh). Not collected on its own:
run-suite.sh runs it right after the guest powers off, so every check here
looks at frames that really went through the kernel's vcan0.

Figures (boot and total time, frames captured per second, SYNC period
jitter) are printed and written to build/socketcan/figures.json."""
import json
import os
import statistics
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "replay"))
import canlog  # noqa: E402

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
    assert t["total_s"] < 180, "the whole guest run must stay under 3 minutes"


def test_kernel_path_candump_sees_cansend():
    assert phases()["smoke"] == "0"
    fr = load("smoke.log")
    assert [(f.iface, f.id, f.data) for f in fr] == [("vcan0", 0x123, bytes.fromhex("DEADBEEF"))]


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

    def test_one_tpdo_per_node_per_sync_in_steady_state(self):
        win = per_sync_windows(load("selftest.log"))
        assert len(win) >= 50
        for w in win[-20:]:
            assert sorted(f.id for f in w if 0x181 <= f.id <= 0x183) == [0x181, 0x182, 0x183]
            assert sorted(f.id for f in w if 0x201 <= f.id <= 0x203) == [0x201, 0x202, 0x203]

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
    out = os.path.join(os.path.dirname(RES), "figures.json")
    with open(out, "w") as f:
        json.dump(figs, f, indent=1, sort_keys=True)
    print("\nsocketcan figures:", json.dumps(figs, sort_keys=True))
    assert figs["selftest_frames"] > 0


# ---- Robutt's master (build/host/robutt-sim) ------------------------------------

KILLED = 1
KILL_DETECT_PERIODS = int(os.environ.get("ROBUTT_SC_DETECT_PERIODS", "3"))


def rpdo(f):
    import struct
    return struct.unpack("<Hi", f.data[:6])


class TestRobuttMaster:
    def test_robutt_sim_ran(self):
        ph = phases()
        assert "robutt-run" in ph, "guest/robutt.sh did not run"
        if ph["robutt-run"] == "127":
            pytest.fail("build/host/robutt-sim is not built (make host): the Robutt checks cannot run")
        with open(res("robutt-sim.err")) as f:
            err = f.read()
        assert ph["robutt-run"] == "0", f"robutt-run phase rc {ph['robutt-run']}; robutt-sim stderr:\n{err}"

    def frames(self):
        if phases().get("robutt-run") != "0":
            pytest.fail("robutt-run phase failed (see test_robutt_sim_ran)")
        return load("robutt.log")

    def test_boot_sequence_completes_for_every_drive(self):
        fr = self.frames()
        for n in NODES:
            i = next((k for k, f in enumerate(fr) if f.id == 0 and len(f.data) == 2
                      and f.data[0] in (0x81, 0x82) and f.data[1] in (0, n)), None)
            assert i is not None, f"no NMT reset of node {n}"
            b = next((k for k in range(i, len(fr)) if fr[k].id == 0x700 + n and fr[k].data == b"\0"), None)
            assert b is not None, f"node {n} never booted after its reset"
            start = next((k for k in range(b, len(fr)) if fr[k].id == 0 and fr[k].data[0] == 0x01
                          and fr[k].data[1] in (0, n)), None)
            assert start is not None, f"node {n} was never started"
            reqs = [f for f in fr[b:start] if f.id == 0x600 + n]
            answers = [f for f in fr[b:start] if f.id == 0x580 + n]
            assert reqs, f"node {n}: no start-up SDO"
            assert [a.data[0] for a in answers] == [0x60] * len(reqs), f"node {n}: SDO not all confirmed"
            assert [r.data[1:4] for r in reqs] == [a.data[1:4] for a in answers]
            enabled = [f for f in fr[start:] if f.id == 0x180 + n and f.data[0] & 0x6F == 0x27]
            assert enabled, f"node {n} never reached operation enabled"

    def run_windows(self):
        fr = self.frames()
        last1 = max(f.t for f in fr if canlog.is_drive_frame(f, {KILLED}))
        first_all = max(min(f.t for f in fr if f.id == 0x180 + n and f.data[0] & 0x6F == 0x27)
                        for n in NODES)
        return [w for w in per_sync_windows([f for f in fr if first_all < f.t <= last1])]

    def test_one_sync_and_three_rpdos_per_period_in_run(self):
        win = self.run_windows()
        assert len(win) >= 20
        for w in win[1:-1]:
            assert sorted(f.id for f in w if 0x200 < f.id < 0x280) == [0x201, 0x202, 0x203], \
                [canlog.describe(f) for f in w]

    def test_steady_state_setpoints_are_constant_and_moving(self):
        win = self.run_windows()[-12:-2]
        per = {n: {rpdo(f) for w in win for f in w if f.id == 0x200 + n} for n in NODES}
        for n in NODES:
            assert len(per[n]) == 1, f"node {n}: setpoints not steady: {sorted(per[n])}"
            cw, v = next(iter(per[n]))
            assert cw == 0x000F
        assert any(next(iter(per[n]))[1] != 0 for n in NODES), "the robot does not move"

    def test_killing_one_drive_stops_the_other_two_within_two_periods(self):
        fr = self.frames()
        st = sync_stats(fr)
        period = st["mean_ms"] * 1e-3
        t_kill = max(f.t for f in fr if canlog.is_drive_frame(f, {KILLED}))
        bound = t_kill + (KILL_DETECT_PERIODS + 2) * period
        for n in set(NODES) - {KILLED}:
            zero = next((f for f in fr if f.t > t_kill and f.id == 0x200 + n and rpdo(f)[1] == 0), None)
            assert zero is not None, f"node {n} never got velocity 0 after node {KILLED} died"
            assert zero.t <= bound, (f"node {n}: velocity 0 only {(zero.t - t_kill) * 1e3:.1f} ms after "
                                     f"node {KILLED}'s last frame (bound {(bound - t_kill) * 1e3:.1f} ms)")
            later = [rpdo(f) for f in fr if f.t > zero.t and f.id == 0x200 + n]
            assert all(v == 0 for _, v in later), f"node {n} was set moving again"

    def test_canplayer_replay_decodes_the_same_setpoints(self):
        assert phases().get("robutt-replay") == "0"

        def seq(path, node):
            with open(path) as f:
                return [(s["controlword"], s["target"]) for s in map(json.loads, f) if s["node"] == node]
        for n in NODES:
            live = seq(res(f"robutt-n{n}-setpoints.jsonl"), n)
            again = seq(res("robutt-replay-setpoints.jsonl"), n)
            assert live, f"node {n} decoded nothing live"
            if n == KILLED:
                assert again[:len(live)] == live
            else:
                assert again == live, f"node {n}: replayed setpoints differ from the live ones"
