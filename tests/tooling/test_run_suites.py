"""tools/run_suites.py, the runner behind `make test` and `make check`,
on a throw-away Makefile whose suites print what pytest, CMocka,
tools/check.sh and a build error print: the counts, the table, the closing
line, the logs, the exit status and the rerun hint must all follow."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RUNNER = ROOT / "tools" / "run_suites.py"
CHECK = ROOT / "tools" / "check.sh"

MAKEFILE = f"""
suite-py:
\t@echo "....s.F"
\t@echo "FAILED tests/x.py::test_b - assert 1 == 2"
\t@echo "1 failed, 5 passed, 1 skipped in 0.42s"
\t@exit 1
suite-cm:
\t@echo "[==========] 4 test(s) run."
\t@echo "[  PASSED  ] 4 test(s)."
\t@echo "=================== 2 passed in 1.00s ==================="
suite-check:
\t@sh {CHECK} lint-a true
\t@sh {CHECK} lint-b true
\t@echo "x.c:3:1: warning: something odd"
suite-broken:
\t@echo "x.c:1:1: error: expected ';'" >&2
\t@exit 2
suite-plain:
\t@echo "crosscheck: 7 passed, 0 failed, 2 skipped"
"""


def run(tmp_path, *suites):
    (tmp_path / "Makefile").write_text(MAKEFILE)
    logs = tmp_path / "logs"
    p = subprocess.run([sys.executable, str(RUNNER), "--log-dir", str(logs), "--title", "t", *suites],
                       cwd=tmp_path, capture_output=True, text=True, timeout=60,
                       env={"PATH": "/usr/bin:/bin", "MAKEFLAGS": ""})
    return p, logs


def row(out, suite):
    m = re.search(rf"^{suite}\s+(\S+)\s+(\d+)\s+(\d+)\s+(\d+)\s+[\d.]+s$", out, re.M)
    assert m, f"no table row for {suite} in:\n{out}"
    return m.group(1), int(m.group(2)), int(m.group(3)), int(m.group(4))


def test_counts_every_kind_and_closes_with_the_plain_line(tmp_path):
    p, logs = run(tmp_path, "suite-cm", "suite-check", "suite-plain")
    assert p.returncode == 0, p.stdout + p.stderr
    assert row(p.stdout, "suite-cm") == ("ok", 6, 0, 0)          # CMocka 4 + pytest banner 2
    assert row(p.stdout, "suite-check") == ("ok", 2, 0, 0)
    assert row(p.stdout, "suite-plain") == ("ok", 7, 0, 2)
    assert p.stdout.rstrip("\n").splitlines()[-1] == "15 passed, 0 failed, 2 skipped"
    # warnings are shown even for a suite that passes, whole
    assert "| x.c:3:1: warning: something odd" in p.stdout
    assert (logs / "suite-check.log").read_text().count("check passed: ") == 2


def test_a_failing_suite_is_named_with_its_rerun_command(tmp_path):
    p, logs = run(tmp_path, "suite-py", "suite-cm")
    assert p.returncode == 1
    assert row(p.stdout, "suite-py") == ("FAILED", 5, 1, 1)
    assert "t: suite-py failed; rerun it alone: make suite-py" in p.stdout
    assert "| FAILED tests/x.py::test_b - assert 1 == 2" in p.stdout
    assert p.stdout.rstrip("\n").splitlines()[-1] == "11 passed, 1 failed, 1 skipped"
    assert "1 failed, 5 passed" in (logs / "suite-py.log").read_text()


def test_a_build_error_is_a_failure_even_with_nothing_counted(tmp_path):
    p, _ = run(tmp_path, "suite-broken")
    assert p.returncode == 1
    assert row(p.stdout, "suite-broken") == ("FAILED", 0, 1, 0)
    assert "| x.c:1:1: error: expected ';'" in p.stdout
    assert p.stdout.rstrip("\n").splitlines()[-1] == "0 passed, 1 failed"


def test_check_sh_passes_the_exit_status_on(tmp_path):
    ok = subprocess.run(["sh", str(CHECK), "a", "true"], capture_output=True, text=True)
    bad = subprocess.run(["sh", str(CHECK), "b", "sh", "-c", "exit 3"], capture_output=True, text=True)
    assert (ok.returncode, ok.stdout) == (0, "check passed: a\n")
    assert (bad.returncode, bad.stdout) == (3, "check failed: b (exit 3)\n")


# Two lanes: each suite waits (bounded) for the other to have started, so
# they pass only if they run at once; the --beside one also needs --prep's
# file, and prep must not overlap either.
LANES = """
prep:
\t@test ! -e a.started && test ! -e b.started && touch prep.done
prep-broken:
\t@echo "prep.mk:1: error: no kernel" >&2; exit 2
suite-a:
\t@touch a.started; n=0; while [ ! -e b.started ] && [ $$n -lt 100 ]; do sleep 0.1; n=$$((n+1)); done; \\
\t  test -e b.started && echo "1 passed in 0.1s"
suite-b:
\t@test -e prep.done && touch b.started; n=0; while [ ! -e a.started ] && [ $$n -lt 100 ]; do sleep 0.1; n=$$((n+1)); done; \\
\t  test -e a.started && echo "2 passed in 0.1s"
suite-c:
\t@echo "3 passed in 0.1s"
"""


def run_lanes(tmp_path, *args):
    (tmp_path / "Makefile").write_text(LANES)
    p = subprocess.run([sys.executable, str(RUNNER), "--log-dir", str(tmp_path / "logs"), "--title", "t", *args],
                       cwd=tmp_path, capture_output=True, text=True, timeout=60,
                       env={"PATH": "/usr/bin:/bin", "MAKEFLAGS": ""})
    return p


def test_a_beside_suite_runs_at_once_with_the_others_after_the_prep(tmp_path):
    p = run_lanes(tmp_path, "--prep", "prep", "--beside", "suite-b", "suite-b", "suite-a", "suite-c")
    assert p.returncode == 0, p.stdout + p.stderr
    assert (row(p.stdout, "suite-a"), row(p.stdout, "suite-b")) == (("ok", 1, 0, 0), ("ok", 2, 0, 0))
    # the table keeps the order given, whichever lane ended first
    names = re.findall(r"^(suite-\w|prep)\s+(?:ok|FAILED)\s", p.stdout, re.M)
    assert names == ["suite-b", "suite-a", "suite-c"]
    assert p.stdout.rstrip("\n").splitlines()[-1] == "6 passed, 0 failed"


def test_a_failed_prep_is_reported_and_the_beside_suites_run_after_the_others(tmp_path):
    (tmp_path / "prep.done").touch()  # suite-b would pass its own check; it must now run alone
    p = run_lanes(tmp_path, "--prep", "prep-broken", "--beside", "suite-b", "suite-b", "suite-c")
    assert p.returncode == 1
    assert row(p.stdout, "prep-broken") == ("FAILED", 0, 1, 0)
    assert "| prep.mk:1: error: no kernel" in p.stdout
    assert row(p.stdout, "suite-c") == ("ok", 3, 0, 0)
    # alone, suite-b waits for a suite-a that never starts, and fails
    assert row(p.stdout, "suite-b") == ("FAILED", 0, 1, 0)
    assert p.stdout.index("suite-c ") < p.stdout.index("suite-b ")
