"""sweep.py - run the fields of a sweep on Dask (or a plain process pool, for
comparison figures) and collect their rows, checked by index.

Every field is one (planner, family, index); tasks carry a few fields each
(`batch`) so that the scheduler's work per field stays small. A task whose
worker dies is retried by Dask on another worker; the rows are then checked:
each expected field exactly once, none missing, none twice.
"""
from __future__ import annotations

import csv
import hashlib
import json
import logging
import os
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path

from .progress import Progress
from .sim import COLUMNS, run_batch

PLANNERS = ("kb", "vfh")
CONNECT_S = 10   # seconds to reach a --scheduler


@dataclass
class Plan:
    families: list[tuple[str, int, dict]]   # (name, count, params)
    seed: int
    planners: tuple[str, ...] = PLANNERS
    time_limit: float = 30.0
    batch: int = 8

    def total(self) -> int:
        """Fields (each run by every planner)."""
        return sum(n for _, n, _ in self.families)

    def tasks(self, tag: str = "") -> list[tuple[str, list[tuple]]]:
        """(key, jobs) for every task, each field's planners in the same task
        (the field is drawn once); keys are deterministic for (tag, plan)."""
        out = []
        pl = "+".join(self.planners)
        for fam, count, params in self.families:
            ph = hashlib.sha256(json.dumps([tag, params], sort_keys=True).encode()).hexdigest()[:12]
            for start in range(0, count, self.batch):
                idx = range(start, min(count, start + self.batch))
                jobs = [(fam, self.seed, i, params) for i in idx]
                out.append((f"robutt-{pl}-{fam}-{ph}-{self.seed}-{idx.start}-{idx.stop}", jobs))
        return out


@dataclass
class Outcome:
    rows: dict[tuple[str, str, int], dict] = field(default_factory=dict)   # (planner, family, index)

    def fields_done(self) -> int:
        return len({(f, i) for _, f, i in self.rows})
    interrupted: bool = False
    elapsed_s: float = 0.0
    workers: int = 0


class SweepError(RuntimeError):
    pass


def _accept(out: Outcome, rows: list[tuple[str, dict]], partial) -> None:
    for planner, r in rows:
        k = (planner, r["family"], int(r["index"]))
        if k in out.rows:
            raise SweepError(f"field {k} came back twice")
        out.rows[k] = r
        if partial is not None:
            partial.writerow([planner] + [r[c] for c in COLUMNS])


def _failed_rows(jobs: list[tuple], planners, exc: BaseException) -> list[tuple[str, dict]]:
    msg = f"task failed: {type(exc).__name__}: {exc}".replace("\n", " ")[:300]
    return [(p, {**dict.fromkeys(COLUMNS, ""), "family": f, "seed": str(s), "index": str(i), "outcome": "error",
                 "hit": msg, "limited_steps": "0"}) for f, s, i, _ in jobs for p in planners]


def check_complete(plan: Plan, out: Outcome) -> None:
    want = {(p, f, i) for p in plan.planners for f, n, _ in plan.families for i in range(n)}
    missing, extra = want - set(out.rows), set(out.rows) - want
    if missing or extra:
        raise SweepError(f"rows do not match the fields: {len(missing)} missing, {len(extra)} unexpected")


def _dask_client(workers: int | None, scheduler: str | None):
    from dask.distributed import Client, LocalCluster
    if scheduler:
        try:
            return Client(scheduler, timeout=f"{CONNECT_S}s"), None
        except (OSError, ValueError, TypeError) as e:   # unreachable, or not an address
            raise SweepError(f"cannot reach the Dask scheduler at {scheduler}: {str(e).splitlines()[0]}") from None
    # Ctrl-C on a terminal reaches the whole process group: the worker
    # processes inherit SIGINT ignored (Python keeps an inherited SIG_IGN),
    # so only this process reacts, cancels the tasks and closes the cluster.
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.CRITICAL, host="127.0.0.1")
    finally:
        signal.signal(signal.SIGINT, previous)
    return Client(cluster), cluster


def run_dask(plan: Plan, blob: bytes, digest: str, workers: int | None, scheduler: str | None,
             partial_path: Path | None = None, quiet: bool = False) -> Outcome:
    from dask.distributed import as_completed
    out = Outcome()
    client, cluster = _dask_client(workers, scheduler)
    futures = []
    pf = open(partial_path, "w", newline="") if partial_path else None
    partial = csv.writer(pf) if pf else None
    try:
        out.workers = len(client.scheduler_info().get("workers", {}))
        bar = None if quiet else Progress(plan.total())
        t0 = time.monotonic()
        blob_f = client.scatter(blob, broadcast=True, hash=False)
        jobs_of = {}
        for key, jobs in plan.tasks(digest):
            f = client.submit(run_batch, blob_f, digest, jobs, plan.planners, plan.time_limit, key=key,
                              retries=3, pure=False)
            jobs_of[f.key] = jobs
            futures.append(f)
        try:
            for f in as_completed(futures):
                jobs = jobs_of[f.key]
                try:
                    rows = f.result()
                except Exception as e:   # noqa: BLE001 - any task failure is that task's fields' error rows
                    rows = _failed_rows(jobs, plan.planners, e)
                _accept(out, rows, partial)
                if pf:
                    pf.flush()
                if bar:
                    bar.update(len(jobs))
        except KeyboardInterrupt:
            out.interrupted = True
        out.elapsed_s = time.monotonic() - t0
        if bar:
            bar.close()
    finally:
        if pf:
            pf.close()
        try:
            client.cancel(futures)
        except Exception:   # noqa: BLE001 - the cluster may already be gone
            pass
        client.close()
        if cluster is not None:
            cluster.close()
    return out


def run_pool(plan: Plan, blob: bytes, digest: str, workers: int | None, quiet: bool = False) -> Outcome:
    """The same tasks on concurrent.futures.ProcessPoolExecutor: only to
    measure what Dask costs (docs/sweep.md)."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    out = Outcome(workers=workers or os.cpu_count() or 1)
    bar = None if quiet else Progress(plan.total())
    t0 = time.monotonic()
    with ProcessPoolExecutor(max_workers=out.workers) as ex:
        futs = {ex.submit(run_batch, blob, digest, jobs, plan.planners, plan.time_limit): jobs
                for _, jobs in plan.tasks(digest)}
        try:
            for f in as_completed(futs):
                jobs = futs[f]
                try:
                    rows = f.result()
                except Exception as e:   # noqa: BLE001
                    rows = _failed_rows(jobs, plan.planners, e)
                _accept(out, rows, None)
                if bar:
                    bar.update(len(jobs))
        except KeyboardInterrupt:
            out.interrupted = True
            for f in futs:
                f.cancel()
    out.elapsed_s = time.monotonic() - t0
    if bar:
        bar.close()
    return out
