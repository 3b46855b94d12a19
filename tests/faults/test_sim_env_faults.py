"""Environment faults end to end through robutt-sim replay (host_sim + the
firmware core + the CANopen master with three simulated drives), checked on
the CAN log the master writes.

A recording runs good snapshots, then a non-finite value (NaN), then an
absurd one (1e30 mm), then good snapshots again, then a jump of 4.6 s in
time. Each bad snapshot must give a `file:line: error:` and a safe-stop
step (KB defaults, wheels 0); the master must quick-stop every drive within
the environment timeout (100 ms) plus two control periods of the first bad
step, and never move again (the fault is latched) - not even when good
snapshots come back after the jump. A DOCTYPE in an environment file is
refused the same way.

ROBUTT_SIM (set by `make test-faults`) is the ASan + UBSan build.
"""
from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ENV_TIMEOUT_MS = 100   # knowledge/marmot/robot.xml <environment_timeout>
PERIOD_MS = 10         # <control_period>
RPDO = {0x201, 0x202, 0x203}

RECORDING = """<?xml version="1.0"?>
<recording>
  <object t="0.0"><target><distance>999</distance><heading>10</heading></target></object>
  <object t="0.1"><target><distance>999</distance><heading>10</heading></target></object>
  <object t="0.2"><target><distance>999</distance><heading>NaN</heading></target></object>
  <object t="0.3"><target><distance>1e30</distance><heading>10</heading></target></object>
  <object t="0.4"><target><distance>999</distance><heading>10</heading></target></object>
  <object t="5.0"><target><distance>999</distance><heading>10</heading></target></object>
  <object t="5.1"><target><distance>999</distance><heading>10</heading></target></object>
</recording>
"""


@pytest.fixture(scope="module")
def sim() -> Path:
    p = Path(os.environ.get("ROBUTT_SIM", ROOT / "build" / "host" / "robutt-sim"))
    p = p if p.is_absolute() else ROOT / p
    if not p.exists():
        pytest.fail(f"{p} is not built: run `make host`")
    return p


def run(args):
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1", UBSAN_OPTIONS="halt_on_error=1")
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, cwd=ROOT, env=env,
                          timeout=120)


def read_log(path: Path):
    """(t_ms, id, data bytes) of every frame in a candump -L log."""
    out = []
    for line in path.read_text().splitlines():
        m = re.match(r"\((\d+)\.(\d{6})\) \S+ ([0-9A-F]{3})#([0-9A-F]*)$", line)
        if m:
            t_ms = int(m.group(1)) * 1000 + int(m.group(2)) // 1000
            out.append((t_ms, int(m.group(3), 16), bytes.fromhex(m.group(4))))
    return out


def test_non_finite_and_absurd_values_stop_the_robot(sim, tmp_path):
    rec = tmp_path / "rec.xml"
    rec.write_text(RECORDING)
    out = tmp_path / "out"
    log = tmp_path / "can.log"
    r = run([sim, "replay", rec, "--out", out, "--can-log", log])
    assert r.returncode == 2, r.stderr
    assert f"{rec}:5: error: <heading>: 'NaN' is not a finite number" in r.stderr
    assert f"{rec}:6: error: <distance>: 1e30 is out of range [0, 100000] mm" in r.stderr
    steps = sorted(out.glob("step-*.xml"))
    assert len(steps) == 7
    for i, s in enumerate(steps):
        text = s.read_text()
        status = re.search(r"<status>(\w+)</status>", text).group(1)
        if i in (2, 3):
            assert status == "stop" and "<reason>input error</reason>" in text
            assert re.findall(r"<wheel [^>]*>(-?\d+)</wheel>", text) == ["0", "0", "0"]
            assert "<speed>0.0000</speed>" in text
        elif i < 2:
            assert status == "ok" and "<master>RUN</master>" in text
        else:
            # the good snapshots after the latched ENV_STALE: the report shows
            # what the bus carries (quick stop, velocity 0), not the engine's wish
            # (issue 21: it printed <status>ok</status> with the wheels turning)
            assert status == "stop", text
            assert re.search(r"<reason>CANopen stop at \d+ ms: environment stale</reason>", text), text
            assert "<master>STOP (fault 13 " in text
            assert re.findall(r"<wheel [^>]*>(-?\d+)</wheel>", text) == ["0", "0", "0"]
    m = re.search(r"start-up (\d+) ms", r.stdout)
    assert m, r.stdout
    startup = int(m.group(1))
    first_bad = startup + 200
    frames = read_log(log)
    rpdos = [(t, i, d) for t, i, d in frames if i in RPDO]
    moving = [(t, d) for t, _, d in rpdos if int.from_bytes(d[2:6], "little", signed=True) != 0]
    assert moving and moving[0][0] < first_bad            # it was moving before
    qs = [t for t, _, d in rpdos if d[0:2] == b"\x02\x00"]
    assert qs, "no quick stop in the CAN log"
    t_qs = qs[0]
    assert t_qs - first_bad <= ENV_TIMEOUT_MS + 2 * PERIOD_MS, (t_qs, first_bad)
    # after the first quick stop: every RPDO is quick stop, velocity 0, to the end
    # (also after the good snapshots and the 4.6 s jump in time)
    after = [(t, d) for t, _, d in rpdos if t >= t_qs + PERIOD_MS]
    assert after and after[-1][0] >= startup + 5000
    for t, d in after:
        assert d[0:2] == b"\x02\x00" and d[2:6] == b"\x00\x00\x00\x00", (t, d.hex())
    # no NMT start or enable after the fault
    assert not [f for f in frames if f[0] > t_qs and f[1] == 0 and f[2][:1] == b"\x01"]
    print(f"# fault environment NaN / 1e30 (robutt-sim): quick stop {t_qs - first_bad} ms after the first bad step")


def test_doctype_in_environment_is_a_safe_stop(sim, tmp_path):
    f = tmp_path / "dtd.xml"
    f.write_text('<?xml version="1.0"?>\n<!DOCTYPE object [<!ENTITY x "999">]>\n'
                 "<object><target><distance>&x;</distance><heading>0</heading></target></object>\n")
    r = run([sim, "replay", f, "--out", "-"])
    assert r.returncode == 2
    assert f"{f}:2: error: DOCTYPE is not allowed" in r.stderr
    assert "<status>stop</status>" in r.stdout
    assert "<speed>0.0000</speed>" in r.stdout and "<reason>input error</reason>" in r.stdout
