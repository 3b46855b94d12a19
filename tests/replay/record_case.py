#!/usr/bin/env python3
"""record_case.py - turn a CAN bus recording into a replay case.

  record_case.py --name NAME --log BUS.log [--env ENV.xml] [--nodes 1,2,3]
      BUS.log is `candump -L` of a real bus (or of the vcan0 run in the
      QEMU guest). The drives' frames (EMCY, TPDOs, SDO answers,
      heartbeats of NODES) become the case's drives.log; robutt-sim replays
      them (`robutt-sim replay ENV --can-in drives.log`) and its frames
      become expected.log. If BUS.log also holds a master's frames, the
      first difference to the replayed master is printed (information: a
      live master and a replayed one may differ in timing).

  record_case.py --name NAME --simulate "SIM_DRIVES_ARGS" [--env ENV.xml]
      No recording: tests/integration/sim_drives.py (log mode) answers the
      master. The master's log and the drives' log are iterated until they
      agree (a fixed point: the drives' answers to the master's log produce
      the same master log again), at most --max-iter rounds.

The case goes to tests/replay/cases/NAME/: case.json, env file, drives.log,
expected.log and expected.txt (expected.log decoded in words, to check by
hand). case.json has "reviewed": "" until a person has read expected.txt
and written who checked it and when; test_replay.py fails unreviewed cases
(tests/replay/README.md says what to check).
"""
import argparse
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import canlog  # noqa: E402
import compare  # noqa: E402

ME = "tests/replay/record_case.py"
SIM_DRIVES = os.path.join(HERE, "..", "integration", "sim_drives.py")
DEFAULT_ENV = os.path.join(HERE, "envs", "target-near.xml")


def die(msg, code=2):
    print(f"{ME}: error: {msg}", file=sys.stderr)
    sys.exit(code)


def replay_command(sim, env, drives_log, master_log, out_dir, period_ms, extra):
    cmd = [sim, "replay", env, "--out", out_dir, "--can-in", drives_log, "--can-log", master_log]
    if period_ms:
        cmd += ["--period-ms", str(period_ms)]
    return cmd + list(extra)


def run_replay(sim, env, drives_log, master_log, out_dir, period_ms, extra):
    os.makedirs(out_dir, exist_ok=True)
    cmd = replay_command(sim, env, drives_log, master_log, out_dir, period_ms, extra)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    if not os.path.exists(master_log):
        die(f"robutt-sim wrote no CAN log (exit {r.returncode}): {' '.join(cmd)}\n{r.stderr}")
    return r


def master_only(path, nodes):
    return [f for f in canlog.read_log(path) if not canlog.is_drive_frame(f, nodes)]


def simulate(sim, env, nodes, drive_args, period_ms, extra, work, max_iter):
    """Iterate master <-> simulated drives (log mode) to a fixed point."""
    drives = os.path.join(work, "drives.log")
    master = os.path.join(work, "master.log")
    open(drives, "w").close()
    prev = None
    for k in range(1, max_iter + 1):
        run_replay(sim, env, drives, master, os.path.join(work, "out"), period_ms, extra)
        frames = master_only(master, nodes)
        key = [canlog.format_line(f, "can0") for f in frames]
        if key == prev:
            print(f"record_case: fixed point after {k} rounds ({len(frames)} master frames)")
            return drives
        prev = key
        mlog = os.path.join(work, "master-only.log")
        canlog.write_log(mlog, frames, "can0")
        start = ["--start", f"{frames[0].t:.6f}"] if frames else []
        cmd = [sys.executable, SIM_DRIVES, "--log-in", mlog, "--log-out", drives,
               "--nodes", ",".join(map(str, nodes)), "--powered", *start, *drive_args]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        if r.returncode:
            die(f"sim_drives failed: {' '.join(map(shlex.quote, cmd))}\n{r.stderr}")
    die(f"no fixed point after {max_iter} rounds: the master's log keeps changing", 1)


def main(argv=None):
    p = argparse.ArgumentParser(description="make a CAN replay case")
    p.add_argument("--name", required=True)
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--log", help="candump -L of a bus (drives' frames are kept)")
    src.add_argument("--simulate", help="sim_drives.py options (quoted), e.g. \"--late 2@300\"")
    p.add_argument("--env", default=DEFAULT_ENV, help="environment recording or scenario for robutt-sim")
    p.add_argument("--nodes", default="1,2,3")
    p.add_argument("--master-id", type=int, default=127, help="the master's node id (its boot-up starts the clock)")
    p.add_argument("--period-ms", type=int, default=0, help="robutt-sim --period-ms (0: robot.xml's)")
    p.add_argument("--sim-arg", action="append", default=[], help="extra robutt-sim argument")
    p.add_argument("--kb", default="", help="knowledge base for robutt-sim --kb, relative to the repository "
                   "(kept in case.json; empty: robutt-sim's compiled-in default)")
    p.add_argument("--description", default="")
    p.add_argument("--sim", default="build/host/robutt-sim")
    p.add_argument("--cases", default=os.path.join(HERE, "cases"))
    p.add_argument("--max-iter", type=int, default=400)
    p.add_argument("--force", action="store_true", help="overwrite an existing case")
    a = p.parse_args(argv)
    root = os.path.dirname(os.path.dirname(HERE))
    sim_args = a.sim_arg + (["--kb", os.path.join(root, a.kb)] if a.kb else [])
    if not a.name.replace("-", "").replace("_", "").isalnum():
        die(f"--name {a.name!r}: letters, digits, - and _ only")
    nodes = [int(x) for x in a.nodes.split(",")]
    if not os.access(a.sim, os.X_OK):
        die(f"{a.sim} is not built (make host)")
    if not os.path.exists(a.env):
        die(f"{a.env}: no such environment file")
    case = os.path.join(a.cases, a.name)
    if os.path.exists(case) and not a.force:
        die(f"{case} exists (use --force to replace it)")
    with tempfile.TemporaryDirectory() as work:
        if a.log:
            try:
                bus = canlog.read_log(a.log)
            except (OSError, canlog.LogError) as e:
                die(str(e))
            # robutt-sim's clock starts at its power-on: rebase the recording
            # to the master's boot-up (else the first frame) and leave out
            # what came before it (drives that were on already)
            boot = next((f.t for f in bus if f.id == 0x700 + a.master_id and f.data == b"\0"), None)
            t0 = boot if boot is not None else (bus[0].t if bus else 0.0)
            bus = [f._replace(t=round(f.t - t0, 6)) for f in bus if f.t >= t0]
            drives = os.path.join(work, "drives.log")
            canlog.write_log(drives, [f for f in bus if canlog.is_drive_frame(f, nodes)], "can0")
            drive_args = []
        else:
            drive_args = shlex.split(a.simulate)
            drives = simulate(a.sim, a.env, nodes, drive_args, a.period_ms, sim_args, work, a.max_iter)
        master = os.path.join(work, "expected.log")
        run_replay(a.sim, a.env, drives, master, os.path.join(work, "out"), a.period_ms, sim_args)
        exp = master_only(master, nodes)
        tmp_case = case + ".tmp"
        shutil.rmtree(tmp_case, ignore_errors=True)
        os.makedirs(tmp_case)
        env_name = os.path.basename(a.env)
        shutil.copyfile(a.env, os.path.join(tmp_case, env_name))
        shutil.copyfile(drives, os.path.join(tmp_case, "drives.log"))
        canlog.write_log(os.path.join(tmp_case, "expected.log"), exp, "can0")
        # equal time stamps: the drive's frame first (the master answers a
        # frame in the millisecond it reads it; a drive never does)
        merged = sorted(exp + canlog.read_log(drives),
                        key=lambda f: (f.t, 0 if canlog.is_drive_frame(f, nodes) else 1))
        with open(os.path.join(tmp_case, "expected.txt"), "w") as f:
            f.write(f"# {a.name}: master (M) and drives (D) in time order, decoded\n")
            t0 = merged[0].t if merged else 0.0
            for fr in merged:
                side = "D" if canlog.is_drive_frame(fr, nodes) else "M"
                f.write(f"{side} {compare.show(fr, t0)}\n")
        meta = {"name": a.name, "description": a.description, "env": env_name,
                "drives": "drives.log", "expected": "expected.log", "nodes": nodes,
                "period_ms": a.period_ms, "sim_args": a.sim_arg, "kb": a.kb,
                "source": {"log": os.path.basename(a.log)} if a.log else {"simulate": drive_args},
                "reviewed": ""}
        with open(os.path.join(tmp_case, "case.json"), "w") as f:
            json.dump(meta, f, indent=1)
            f.write("\n")
        shutil.rmtree(case, ignore_errors=True)
        os.replace(tmp_case, case)
        if a.log:
            live = [f for f in bus if not canlog.is_drive_frame(f, nodes)]
            if live:
                d = compare.first_difference(live, exp, (a.period_ms or 20) * 1e-3)
                print("record_case: the recorded master and the replayed one "
                      + ("agree" if d is None else "differ:\n" + compare.report(live, exp, d, a.log, "replay")))
    print(f"record_case: wrote {case} ({len(exp)} master frames). Check expected.txt by hand, "
          f"then fill \"reviewed\" in case.json (tests/replay/README.md).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
