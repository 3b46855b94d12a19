"""The host stops like the board, and every report shows what the bus
carries (issue 21, items 1 and 2), on robutt-sim end to end.

On the board (firmware/app/rb_app.c) a snapshot is fresh from its arrival
for robot.xml's <environment_timeout> (100 ms): the first control period at
which it is older sends velocity 0 and no rb_co_master_env_fresh, so the
master latches ENV_STALE in that period and sends quick stop (0x0002) from
the next one. With the snapshot arriving at A (a period boundary, 10 ms
periods): RPDOs at A+10 .. A+100 carry the ramped command, A+110 carries
controlword 0x000F with velocity 0, A+120 onwards quick stop and velocity 0,
for good: the fault is latched. Those are the figures checked below.

ROBUTT_SIM (set by `make test-faults`) is the ASan + UBSan build.
"""
from __future__ import annotations

import json
import csv
import re
from pathlib import Path

from test_sim_env_faults import ENV_TIMEOUT_MS, PERIOD_MS, RPDO, ROOT, read_log, run, sim  # noqa: F401

TWO_SNAPSHOTS = """<?xml version="1.0"?>
<recording>
  <object t="0.1"><target><distance>999</distance><heading>10</heading></target></object>
  <object t="3.0"><target><distance>999</distance><heading>10</heading></target></object>
</recording>
"""


def startup_ms(stdout: str) -> int:
    m = re.search(r"start-up (\d+) ms", stdout)
    assert m, stdout
    return int(m.group(1))


def rpdos(log: Path):
    """(t_ms, node, controlword, velocity) of every RPDO1 in the log."""
    out = []
    for t, i, d in read_log(log):
        if i in RPDO:
            out.append((t, i - 0x200, int.from_bytes(d[0:2], "little"),
                        int.from_bytes(d[2:6], "little", signed=True)))
    return out


def check_stops_after(frames, arrival: int, until: int):
    """The board's figures above, for a snapshot that arrived at `arrival`."""
    by_t = {}
    for t, node, cw, vel in frames:
        by_t.setdefault(t, []).append((cw, vel))
    assert any(v != 0 for _, v in by_t[arrival + ENV_TIMEOUT_MS]), "it was moving on the fresh snapshot"
    assert by_t[arrival + ENV_TIMEOUT_MS + PERIOD_MS] == [(0x000F, 0)] * 3
    late = [(t, cw, v) for t, node, cw, v in frames if t >= arrival + ENV_TIMEOUT_MS + 2 * PERIOD_MS]
    assert late and late[-1][0] >= until
    assert all(cw == 0x0002 and v == 0 for _, cw, v in late), [x for x in late if x[1] != 2 or x[2]][:3]


def test_two_snapshots_three_seconds_apart_stop_like_the_board(sim, tmp_path):
    """Issue 21: RPDOs kept controlword 0x0F and a velocity from 1.0 s to
    3.0 s, the master stayed RUN and replay exited 0."""
    rec = tmp_path / "rec.xml"
    rec.write_text(TWO_SNAPSHOTS)
    log, out = tmp_path / "can.log", tmp_path / "out"
    r = run([sim, "replay", rec, "--can-log", log, "--out", out])
    assert r.returncode == 5, r.stderr                     # the master ended in a stop
    s = startup_ms(r.stdout)
    check_stops_after(rpdos(log), s + 100, s + 3000)
    assert "master STOP (fault 13 " in r.stdout            # RB_CO_FAULT_ENV_STALE
    assert re.search(rf"canopen: error: the master stopped the robot at {s + 210} ms: STOP \(fault 13 ", r.stderr)
    for step in ("step-000000.xml", "step-000001.xml"):
        text = (out / step).read_text()
        assert "<status>stop</status>" in text
        assert f"<reason>CANopen stop at {s + 210} ms: environment stale</reason>" in text
        assert re.findall(r"<wheel [^>]*>(-?\d+)</wheel>", text) == ["0", "0", "0"]


def test_period_ms_60000_does_not_drive_for_a_minute(sim, tmp_path):
    """Issue 21: `--period-ms 60000` drove for 60 s on one snapshot."""
    t1 = ROOT / "tests" / "host_sim" / "replay" / "table1.xml"
    log = tmp_path / "can.log"
    r = run([sim, "replay", t1, t1, "--period-ms", "60000", "--can-log", log])
    assert r.returncode == 5, r.stderr
    s = startup_ms(r.stdout)
    check_stops_after(rpdos(log), s, s + 60000)


def test_a_fresh_stream_never_stops(sim, tmp_path):
    """The counter-case: one snapshot every 100 ms (the timeout itself) is
    fresh at every period and drives to the end."""
    objs = "\n".join(f'<object t="{i / 10:.1f}"><target><distance>999</distance><heading>10</heading></target>'
                     "</object>" for i in range(20))
    rec = tmp_path / "rec.xml"
    rec.write_text(f"<recording>\n{objs}\n</recording>\n")
    log = tmp_path / "can.log"
    r = run([sim, "replay", rec, "--can-log", log])
    assert r.returncode == 0, r.stderr
    assert "master RUN" in r.stdout
    frames = rpdos(log)
    assert not [f for f in frames if f[2] == 0x0002]
    assert frames[-1][3] != 0 or frames[-2][3] != 0


def truncated_log(sim, tmp_path, keep_ms: int) -> Path:
    """A full bus log of paper-T5 (--can-log-rx), cut at keep_ms."""
    full, cut = tmp_path / "full.log", tmp_path / "cut.log"
    sc = ROOT / "host_sim" / "scenarios" / "paper-T5.xml"
    r = run([sim, "run", sc, "--can-log", full, "--can-log-rx", "--quiet", "--timeout-loops", "60"])
    assert r.returncode == 4, r.stderr
    lines = [l for l in full.read_text().splitlines()
             if int(l[1:11]) * 1000 + int(l[12:18]) // 1000 < keep_ms]
    cut.write_text("\n".join(lines) + "\n")
    return cut


def test_truncated_can_in_log_shows_the_stop_in_every_report(sim, tmp_path):
    """Issue 21: after a latched stop the trace's wheel columns kept their
    last values and the result said nothing; now trace, result, step XML and
    exit code all show quick stop, velocity 0 and why."""
    cut = truncated_log(sim, tmp_path, 400)
    sc = ROOT / "host_sim" / "scenarios" / "paper-T5.xml"
    trace, res, out = tmp_path / "trace.csv", tmp_path / "result.json", tmp_path / "out"
    r = run([sim, "run", sc, "--can-in", cut, "--quiet", "--timeout-loops", "60", "--trace", trace,
             "--result", res, "--out", out])
    assert r.returncode == 5, r.stderr
    assert "canopen: error: the master stopped the robot at " in r.stderr
    j = json.loads(res.read_text())
    assert j["stopped"] is True and j["wheels_sent"] == [0, 0, 0]
    assert j["master"].startswith("STOP (fault 10 ")           # RB_CO_FAULT_PDO_TIMEOUT
    assert j["stop_reason"].endswith(": PDO timeout")
    rows = list(csv.DictReader(trace.open()))
    moving = [row for row in rows if any(int(row[f"wheel{i}"]) for i in range(3))]
    assert moving, "it moved before the log ran out"
    stopped = [row for row in rows if row["canopen"] == "STOP"]
    assert stopped and rows[-1]["canopen"] == "STOP"
    first = rows.index(stopped[0])
    for row in rows[first:]:
        assert row["canopen"] == "STOP" and row["status"] == "stop"
        assert [row[f"wheel{i}"] for i in range(3)] == ["0", "0", "0"]
    last = sorted(out.glob("step-*.xml"))[-1].read_text()
    assert "<status>stop</status>" in last and "PDO timeout</reason>" in last
    assert "<master>STOP (fault 10 " in last
