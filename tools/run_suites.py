#!/usr/bin/env python3
"""run_suites.py - run test suites and say how each went.

`make test` and `make check` call it with the suites' make targets. Each
suite runs as `make --no-print-directory SUITE` with its whole output in
LOG_DIR/SUITE.log; the console gets one line per suite as it ends, then a
table (tests passed, failed and skipped, and wall time per suite) and the
closing line `N passed, N failed[, N skipped]`. A failing suite is named
with the command that reruns it alone, and its errors are shown whole.

Counting, from the log (a suite may mix kinds):
- pytest's summary lines (`3 passed, 1 skipped in 2.1s`);
- CMocka's `[  PASSED  ] N test(s).`, `[  FAILED  ] N test(s)` and
  `[  SKIPPED ] N test(s)`;
- `check passed: NAME` / `check failed: NAME`, printed by tools/check.sh
  for the steps that are one check each (a lint pass, a fuzz run, a QEMU
  comparison);
- a plain `N passed, N failed` line of our own scripts.
A suite whose make fails with no failure counted gets one failure, so a
build error can never pass as a green suite.

Parallel builds: under `make -jN test` this process inherits make's
jobserver (the recipe line starts with `+`), and hands its file
descriptors on, so each suite's own build runs in parallel.

Two lanes: the suites run one at a time, except those named by --beside,
which run one at a time in a second lane beside the others. They are
suites that load does not disturb: the QEMU guest suites, whose clock
comes from their instruction count (run_vm.py --icount), so a busy host
makes them take longer but cannot change what they see, and suites that
build only into their own folders and time nothing (Makefile,
BESIDE_TARGETS). Several suites build the same files
(robutt-sim, the knowledge images), and two makes building one file at
once would corrupt it: so --prep names a make target that builds every
prerequisite of the --beside suites, and it is built first, alone; their
own makes then find everything up to date. Should it fail, the --beside
suites run in the first lane after the others (and fail there, saying why).
"""
from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

PYTEST_SUMMARY = re.compile(r"^=*\s*((?:\d+ \w+(?:, )?)+) in [\d.]+s\b")
PYTEST_PART = re.compile(r"(\d+) (passed|failed|skipped|errors?|xfailed|xpassed|deselected|warnings?)")
CMOCKA = re.compile(r"^\[  (PASSED|FAILED|SKIPPED) ? ?\] (\d+) test\(s\)")
CHECK = re.compile(r"^check (passed|failed): ")
PLAIN = re.compile(r"^(?:\w+: )?(\d+) passed, (\d+) failed(?:, (\d+) skipped)?$")
SHOWN = re.compile(r"(: (error|warning): |^E   |^FAILED |\[  FAILED  \]|^check failed: |Traceback|Error:)")


@dataclass
class Result:
    suite: str
    passed: int = 0
    failed: int = 0
    skipped: int = 0
    seconds: float = 0.0
    rc: int = 0
    shown: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.rc == 0 and self.failed == 0


def count(lines: list[str], r: Result) -> None:
    for line in lines:
        s = line.rstrip("\n")
        m = PYTEST_SUMMARY.match(s)
        if m:
            for n, kind in PYTEST_PART.findall(m.group(1)):
                if kind in ("passed", "xpassed"):
                    r.passed += int(n)
                elif kind in ("failed", "error", "errors"):
                    r.failed += int(n)
                elif kind in ("skipped", "xfailed"):
                    r.skipped += int(n)
            continue
        m = CMOCKA.match(s)
        if m:
            kind, n = m.group(1), int(m.group(2))
            if kind == "PASSED":
                r.passed += n
            elif kind == "FAILED":
                r.failed += n
            else:
                r.skipped += n
            continue
        m = CHECK.match(s)
        if m:
            if m.group(1) == "passed":
                r.passed += 1
            else:
                r.failed += 1
            continue
        m = PLAIN.match(s)
        if m:
            r.passed += int(m.group(1))
            r.failed += int(m.group(2))
            r.skipped += int(m.group(3) or 0)


def jobserver_fds() -> tuple[int, ...]:
    """The jobserver pipe of the make that started us (GNU make 4.3: R,W)."""
    m = re.search(r"--jobserver-auth=(\d+),(\d+)", os.environ.get("MAKEFLAGS", ""))
    if not m:
        return ()
    fds = []
    for fd in (int(m.group(1)), int(m.group(2))):
        try:
            os.fstat(fd)
            fds.append(fd)
        except OSError:
            return ()
    return tuple(fds)


def run_suite(make: str, suite: str, log_dir: Path, fds: tuple[int, ...]) -> Result:
    r = Result(suite)
    log = log_dir / f"{suite}.log"
    t0 = time.monotonic()
    with open(log, "w", encoding="utf-8", errors="replace") as f:
        f.write(f"# {make} --no-print-directory {suite}\n")
        f.flush()
        p = subprocess.Popen([make, "--no-print-directory", suite], stdout=f, stderr=subprocess.STDOUT,
                             stdin=subprocess.DEVNULL, pass_fds=fds)
        try:
            r.rc = p.wait()
        except KeyboardInterrupt:
            p.send_signal(signal.SIGINT)
            p.wait()
            raise
    r.seconds = time.monotonic() - t0
    lines = log.read_text(encoding="utf-8", errors="replace").splitlines()
    count(lines, r)
    if r.rc != 0 and r.failed == 0:
        r.failed = 1
    # Warnings are shown for every suite, errors for the failing ones, whole.
    r.shown = [l for l in lines if (": warning: " in l) or (not r.ok and SHOWN.search(l))]
    if not r.ok:  # and how the log ends, where it does not repeat the lines above
        tail = [l for l in lines[-15:] if l not in r.shown]
        if tail:
            r.shown += ["...", *tail]
    return r


def table(results: list[Result], wall: float) -> str:
    w = max([len("suite")] + [len(r.suite) for r in results])
    rows = [f"{'suite':<{w}}  {'verdict':<7}  {'passed':>6}  {'failed':>6}  {'skipped':>7}  {'time':>8}",
            f"{'-' * w}  -------  ------  ------  -------  --------"]
    for r in results:
        rows.append(f"{r.suite:<{w}}  {'ok' if r.ok else 'FAILED':<7}  {r.passed:>6}  {r.failed:>6}  "
                    f"{r.skipped:>7}  {r.seconds:>7.1f}s")
    tp, tf, ts = (sum(getattr(r, k) for r in results) for k in ("passed", "failed", "skipped"))
    rows.append(f"{'-' * w}  -------  ------  ------  -------  --------")
    rows.append(f"{'all':<{w}}  {'ok' if all(r.ok for r in results) else 'FAILED':<7}  {tp:>6}  {tf:>6}  "
                f"{ts:>7}  {wall:>7.1f}s")
    return "\n".join(rows)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--log-dir", type=Path, required=True, help="where SUITE.log goes")
    ap.add_argument("--make", default=os.environ.get("MAKE", "make"), help="the make to run the suites with")
    ap.add_argument("--title", default="make test", help="the name in the closing lines")
    ap.add_argument("--beside", action="append", default=[], metavar="SUITE",
                    help="a suite of the list that runs in the second lane (repeat for more)")
    ap.add_argument("--prep", metavar="TARGET", help="built first, alone, when there are --beside suites")
    ap.add_argument("suites", nargs="+", help="make targets, one per suite")
    a = ap.parse_args()
    a.log_dir.mkdir(parents=True, exist_ok=True)
    fds = jobserver_fds()
    done: dict[str, Result] = {}
    lock = threading.Lock()
    t0 = time.monotonic()
    beside = [s for s in a.suites if s in a.beside]
    first = [s for s in a.suites if s not in beside]
    print(f"{a.title}: {len(a.suites)} suites, logs in {a.log_dir}/"
          + (f"; beside the others: {', '.join(beside)}" if beside else ""), flush=True)

    def report(r: Result) -> None:
        with lock:
            done[r.suite] = r
            verdict = "ok" if r.ok else "FAILED"
            print(f"  {verdict:<6} {r.suite:<18} {r.passed:>5} passed, {r.failed} failed, {r.skipped} skipped  "
                  f"({r.seconds:.1f} s)", flush=True)
            for line in r.shown[:80]:
                print(f"         | {line}", flush=True)

    if beside and a.prep:
        r = run_suite(a.make, a.prep, a.log_dir, fds)
        if not r.ok:  # reported, and a row of the table
            report(r)
            first, beside = first + beside, []
    stop = threading.Event()

    def second_lane() -> None:
        for suite in beside:
            if stop.is_set():
                return
            report(run_suite(a.make, suite, a.log_dir, fds))

    lane = threading.Thread(target=second_lane, daemon=True)
    lane.start()
    interrupted = False
    try:
        for suite in first:
            report(run_suite(a.make, suite, a.log_dir, fds))
        lane.join()
    except KeyboardInterrupt:
        # the suites' makes got the same SIGINT from the terminal
        interrupted = True
        stop.set()
        print(f"{a.title}: interrupted; the suites done so far:", flush=True)
    wall = time.monotonic() - t0
    with lock:
        results = [done[s] for s in [a.prep, *a.suites] if s in done]
    print()
    print(table(results, wall))
    bad = [r for r in results if not r.ok]
    for r in bad:
        print(f"{a.title}: {r.suite} failed; rerun it alone: make {r.suite}  (log: {a.log_dir}/{r.suite}.log)")
    tp, tf, ts = (sum(getattr(r, k) for r in results) for k in ("passed", "failed", "skipped"))
    print(f"{tp} passed, {tf} failed" + (f", {ts} skipped" if ts else ""))
    if interrupted:
        return 130
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
