"""robutt-sim and its files (issue 21, items 3 to 6 and 9): bounded run
times, outputs that never destroy an input, write failures that are
reported, no empty or partial file after a failure, and the candump reader's
line rules. Run by `make test-host` on the ASan+UBSan build."""
from __future__ import annotations

import os
import shutil
import subprocess
import time

import pytest

from conftest import HERE, ROOT, run

TABLE1 = HERE / "replay" / "table1.xml"
SHORT = HERE / "golden" / "short.xml"
FULL_DEVICE = "/dev/full: error: cannot write: No space left on device"


def timed(args, limit_s):
    t0 = time.monotonic()
    try:
        r = run(args, timeout=limit_s)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{args}: still running after {limit_s} s")
    took = time.monotonic() - t0
    assert took < limit_s, f"{args}: {took:.1f} s"
    return r


# ---- item 3: hangs within the documented bounds -------------------------

def test_a_jump_to_t_1000000_is_refused_not_simulated(sim, tmp_path):
    rec = tmp_path / "rec.xml"
    rec.write_text('<recording>\n<object t="0.1"><target><distance>999</distance><heading>10</heading></target>'
                   '</object>\n<object t="1000000"><target><distance>999</distance><heading>10</heading>'
                   "</target></object>\n</recording>\n")
    r = timed([sim, "replay", rec, "--quiet"], 20)      # was about 100 s
    assert r.returncode == 2
    assert (f"{rec}:3: error: step 1 at 1000000.000 s is past the replay limit of 3600 s of simulated time"
            in r.stderr)


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_can_in_device_is_refused(sim, device):
    r = timed([sim, "replay", TABLE1, "--can-in", device, "--quiet"], 20)   # never ended
    assert r.returncode == 1
    assert f"{device}: error: is not a regular file (a device, FIFO or socket cannot be read to its end)" in r.stderr


def test_fifo_inputs_are_refused_without_blocking(sim, tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for args in (["replay", fifo], ["run", fifo], ["replay", TABLE1, "--can-in", fifo]):
        r = timed([sim, *args, "--quiet"], 20)
        assert r.returncode in (1, 2), args
        assert f"{fifo}: error: is not a regular file" in r.stderr


def test_a_run_of_a_million_one_second_loops_is_refused(sim, tmp_path):
    sc = tmp_path / "long.xml"
    sc.write_text(SHORT.read_text().replace("<timeout_loops>3</timeout_loops>", "")
                  .replace("</scenario>", "<timeout_loops>1000000</timeout_loops></scenario>")
                  .replace("<time_slice>0.01</time_slice>", "<time_slice>1</time_slice>"))
    r = timed([sim, "run", sc, "--quiet"], 20)           # took about 160 s
    assert r.returncode == 2, r.stderr
    assert (f"{sc}: error: 1000000 loops of 1000 ms are 1000000 s of simulated time, above the limit of 3600 s"
            in r.stderr)
    r = timed([sim, "run", SHORT, "--quiet", "--time-slice", "1", "--timeout-loops", "3601"], 20)
    assert r.returncode == 2 and "3601 s of simulated time, above the limit of 3600 s" in r.stderr


# ---- item 4: outputs that would destroy inputs ---------------------------

def test_outputs_never_overwrite_inputs(sim, tmp_path):
    sc, rec, log = tmp_path / "sc.xml", tmp_path / "rec.xml", tmp_path / "in.log"
    shutil.copy(SHORT, sc)
    shutil.copy(TABLE1, rec)
    log.write_text("(0000000000.000000) can0 701#00\n")
    cases = [
        (["run", sc, "--trace", sc], sc, "--trace"),
        (["run", sc, "--result", sc], sc, "--result"),
        (["run", sc, "--can-log", sc], sc, "--can-log"),
        (["replay", rec, "--can-log", rec], rec, "--can-log"),
        (["replay", rec, "--can-in", log, "--can-log", log], log, "--can-log"),
        (["replay", rec, "--emit-env", str(rec)], rec, "--emit-env"),
    ]
    for args, victim, opt in cases:
        before = victim.read_bytes()
        r = run([sim, *args, "--quiet"])
        assert r.returncode == 1, args
        assert f"{victim}: error: {opt} would overwrite the input {victim}; choose another file" in r.stderr
        assert victim.read_bytes() == before, args
    r = run([sim, "run", sc, "--trace", tmp_path / "x", "--result", tmp_path / "x", "--quiet"])
    assert r.returncode == 1
    assert f"{tmp_path / 'x'}: error: --trace and --result name the same file; choose two" in r.stderr


# ---- item 5: write failures ----------------------------------------------

@pytest.mark.parametrize("opt", ["--result", "--trace", "--can-log"])
def test_full_device_is_a_write_error(sim, opt):
    r = run([sim, "run", SHORT, "--quiet", opt, "/dev/full"])
    assert r.returncode == 1                          # was 1 with no message
    assert r.stderr.count(FULL_DEVICE) == 1, r.stderr


def test_out_dash_to_a_full_stdout_is_a_write_error(sim):
    with open("/dev/full", "w") as full:
        r = subprocess.run([str(sim), "replay", str(TABLE1), "--out", "-", "--quiet"], stdout=full,
                           stderr=subprocess.PIPE, text=True, cwd=ROOT)
    assert r.returncode == 1                          # was 0
    assert "stdout: error: cannot write: No space left on device" in r.stderr


def test_result_table_to_a_full_stdout_is_a_write_error(sim):
    with open("/dev/full", "w") as full:
        r = subprocess.run([str(sim), "run", str(SHORT)], stdout=full, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    assert r.returncode == 1                          # was 4 (the run's timeout), the table lost
    assert r.stderr.count("stdout: error: cannot write: No space left on device") == 1


def test_env_out_on_a_file_is_one_error(sim, tmp_path):
    f = tmp_path / "file"
    f.write_text("keep")
    r = run([sim, "run", SHORT, "--quiet", "--env-out", f])
    assert r.returncode == 1                          # was 304 errors and exit 0
    assert r.stderr.splitlines() == [f"{f}: error: --env-out needs a folder, and this is a file"]
    assert f.read_text() == "keep"


# ---- item 6: nothing left behind by a failed start-up ---------------------

def test_failed_start_up_leaves_no_file_and_keeps_old_ones(sim, tmp_path):
    trace, res = tmp_path / "trace.csv", tmp_path / "result.json"
    for can in (["--can-in", tmp_path / "missing.log"], ["--can", "vcan0"]):
        r = run([sim, "run", SHORT, "--quiet", "--trace", trace, "--result", res, "--can-log", tmp_path / "c.log",
                 *can])
        assert r.returncode == 1, r.stderr
        assert sorted(p.name for p in tmp_path.iterdir()) == [], can   # was a 0-byte trace
    trace.write_text("old trace\n")
    r = run([sim, "run", SHORT, "--quiet", "--trace", trace, "--can-in", tmp_path / "missing.log"])
    assert r.returncode == 1
    assert trace.read_text() == "old trace\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trace.csv"]   # no temporary left


def test_outputs_are_complete_after_a_good_run(sim, tmp_path):
    trace, res = tmp_path / "trace.csv", tmp_path / "result.json"
    r = run([sim, "run", SHORT, "--quiet", "--trace", trace, "--result", res])
    assert r.returncode == 4
    assert len(trace.read_text().splitlines()) == 1 + 1 + 3       # header, start row, 3 loops
    assert res.read_text().rstrip().endswith("}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json", "trace.csv"]


# ---- item 9: reading candump logs -----------------------------------------

def frame_line(width):
    line = "(0000000000.000000) can0 701#05"
    return line + " " * (width - len(line))


def test_candump_line_limits(sim, tmp_path):
    log = tmp_path / "in.log"
    log.write_text(frame_line(511) + "\n" + frame_line(512) + "\n" + "x" * 2_500_000 + "\n"
                   + "(0000000000.000000) can0 701#05\0tail\n" + "bad\n")
    r = run([sim, "replay", TABLE1, "--can-in", log, "--quiet"])
    errors = [l for l in r.stderr.splitlines() if l.startswith(str(log))]
    assert errors == [                                 # 511 is taken; one message a line; right numbers
        f"{log}:2: error: line is too long (more than 511 characters)",
        f"{log}:3: error: line is too long (more than 511 characters)",
        f"{log}:4: error: line holds a NUL byte (not a text log)",
        f"{log}:5: error: expected '(seconds.microseconds)' at the start of the line",
    ]


def test_a_directory_is_not_a_log_or_a_scenario(sim, tmp_path):
    r = run([sim, "replay", TABLE1, "--can-in", tmp_path, "--quiet"])
    assert r.returncode == 1 and f"{tmp_path}: error: is a directory, not a file" in r.stderr
    r = run([sim, "run", tmp_path, "--quiet"])
    assert r.returncode == 2 and f"{tmp_path}: error: is a directory, not a file" in r.stderr
