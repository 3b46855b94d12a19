"""Shared helpers of the sweep tests: the simulator, running the CLI, and a
real Dask cluster (`dask scheduler` + `dask worker` processes on 127.0.0.1,
bounded in time, always torn down)."""
from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
VENV_BIN = Path(sys.executable).parent
# The fields every sweep test runs: two families, small, fast.
PLAN = ["--family", "clutter:16", "--family", "gap:6", "--seed", "5"]


@pytest.fixture(scope="session")
def sim() -> Path:
    p = Path(os.environ.get("ROBUTT_SIM", ROOT / "build" / "host" / "robutt-sim"))
    if not p.is_absolute():
        p = ROOT / p
    if not p.exists():
        subprocess.run(["make", "-s", "-C", str(ROOT), "host"], check=True)
    return p


def sweep(*args, timeout=150, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "robutt_sweep.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, **kw)


def wrapper(tmp: Path, sim: Path, body: str) -> Path:
    """A robutt-sim stand-in: a shell script that does `body` and then runs
    the real simulator ($2 is the scenario file)."""
    w = tmp / "fake-sim"
    w.write_text(f"#!/bin/sh\n{body}\nexec {sim} \"$@\"\n")
    w.chmod(0o755)
    return w


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
    deadline = time.monotonic() + 10
    for p in procs:
        try:
            p.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


@contextlib.contextmanager
def dask_cluster(tmp: Path, workers: int = 2, nanny: bool = False):
    """Yields (address, worker processes). Loopback only; 60 s to come up."""
    from dask.distributed import Client
    sched_file = tmp / "scheduler.json"
    log = open(tmp / "cluster.log", "w")
    procs = [subprocess.Popen([VENV_BIN / "dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", sched_file], stdout=log, stderr=log, cwd=tmp)]
    try:
        for _ in range(600):
            if sched_file.exists() and sched_file.stat().st_size > 0:
                break
            time.sleep(0.1)
        else:
            raise RuntimeError("dask scheduler did not start")
        wprocs = [subprocess.Popen([VENV_BIN / "dask", "worker", "--scheduler-file", sched_file, "--host", "127.0.0.1",
                                    "--nthreads", "1", "--no-dashboard", "--nanny" if nanny else "--no-nanny",
                                    "--death-timeout", "60"], stdout=log, stderr=log, cwd=tmp)
                  for _ in range(workers)]
        procs += wprocs
        with Client(scheduler_file=str(sched_file), timeout="30s") as c:
            c.wait_for_workers(workers, timeout=60)
            address = c.scheduler.address
        yield address, wprocs
    finally:
        _stop(list(reversed(procs)))
        log.close()


N_FIELDS = 22


@pytest.fixture(scope="session")
def reference(tmp_path_factory, sim):
    """One worker, the simulator built from KB_DIR by `make host` (the default path)."""
    out = tmp_path_factory.mktemp("ref")
    r = sweep("run", ROOT / "knowledge" / "marmot", *PLAN, "--workers", 1, "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"sweep: {N_FIELDS} fields in ")
    return out
