"""sim.py - one field through robutt-sim, on whichever machine runs the task.

How workers get the simulator: the client builds robutt-sim for the knowledge
base once (`make host KB=...`), reads the binary and hands its bytes to every
worker (Dask scatter, broadcast); a worker writes them once to its own temp
folder under the binary's SHA-256 and runs that file. A real cluster thus
needs no shared file system, only workers of the same architecture with
libexpat and this package installed (docs/sweep.md).
"""
from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import tempfile
from pathlib import Path

from .families import FAMILIES
from .params import FamilyError

COLUMNS = ("family", "seed", "index", "outcome", "loops", "sim_time_s", "path_length_mm", "straight_mm",
           "min_clearance_mm", "hit", "limited_steps")
OUTCOMES = {0: "reached", 3: "collision", 4: "timeout"}   # robutt-sim's exit statuses (hs_app.h)
REPO = Path(__file__).resolve().parents[3]

_local: dict[str, str] = {}   # sha256 -> path of the simulator on this worker


def sim_blob(path: Path) -> tuple[bytes, str]:
    data = Path(path).read_bytes()
    return data, hashlib.sha256(data).hexdigest()


def build_sim(kb_dir: Path) -> Path:
    """`make host KB=...` in the repository; the path of the binary. The KB
    is passed relative to the repository when it lies inside it, because
    mk/50-host.mk builds `knowledge/marmot` (that exact spelling) into
    build/host and any other KB into build/host-<name>."""
    kb = Path(kb_dir).resolve()
    try:
        arg = kb.relative_to(REPO).as_posix()
    except ValueError:
        arg = str(kb)
    r = subprocess.run(["make", "-s", "--no-print-directory", "-C", str(REPO), "host", f"KB={arg}"],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        last = (r.stderr.strip().splitlines() or ["make host failed"])[-1]
        raise RuntimeError(f"{kb_dir}: error: cannot build robutt-sim: {last}")
    sub = "host" if arg == "knowledge/marmot" else f"host-{kb.name}"
    return REPO / "build" / sub / "robutt-sim"   # make succeeded: it is there


def _materialise(blob: bytes, digest: str) -> str:
    """The simulator as an executable file on this machine (once per worker)."""
    if digest in _local and os.path.exists(_local[digest]):
        return _local[digest]
    folder = Path(tempfile.gettempdir()) / f"robutt-sweep-{os.getuid()}"
    folder.mkdir(mode=0o700, exist_ok=True)
    path = folder / f"robutt-sim-{digest[:32]}"
    if not path.exists() or hashlib.sha256(path.read_bytes()).hexdigest() != digest:
        fd, tmp = tempfile.mkstemp(dir=folder)
        with os.fdopen(fd, "wb") as f:
            f.write(blob)
        os.chmod(tmp, 0o755)
        os.replace(tmp, path)
    _local[digest] = str(path)
    return str(path)


def straight_mm(text: str) -> float:
    """Shortest conceivable path: start to the target's edge less the reach."""
    from lxml import etree
    root = etree.fromstring(text.encode())
    r, t = root.find("robot"), root.find("target")
    reach = float(root.findtext("reach_distance") or 50)
    d = ((float(t.get("x")) - float(r.get("x"))) ** 2 + (float(t.get("y")) - float(r.get("y"))) ** 2) ** 0.5
    return max(0.0, d - float(t.get("radius")) - reach)


def _f(v, digits: int) -> str:
    return "" if v is None else f"{float(v):.{digits}f}"


def _error(row: dict, message: str, folder: str) -> dict:
    row.update(outcome="error", hit=message.replace(folder, "FIELD").replace("\n", " ")[:300])
    return row


def _row(family: str, seed: int, index: int) -> dict:
    row = dict.fromkeys(COLUMNS, "")
    row.update(family=family, seed=str(seed), index=str(index), limited_steps="0")
    return row


def run_field(blob: bytes, digest: str, family: str, seed: int, index: int, params: dict,
              planners: tuple[str, ...], time_limit: float) -> list[tuple[str, dict]]:
    """One field: draw it once, run it with every planner; (planner, row)
    pairs, each row a results.csv row (strings) plus `scenario` (the
    file's text) when that planner did not reach the target."""
    try:
        text = FAMILIES[family].generate(seed, index, params)
    except FamilyError as e:       # e.g. too dense to draw a free path: that field only
        return [(p, _error(_row(family, seed, index), str(e), "\0")) for p in planners]
    straight = _f(straight_mm(text), 1)
    sim = _materialise(blob, digest)
    out = []
    for planner in planners:
        row = _row(family, seed, index)
        row["straight_mm"] = straight
        out.append((planner, _run_one(sim, text, planner, time_limit, row)))
    return out


def _run_one(sim: str, text: str, planner: str, time_limit: float, row: dict) -> dict:
    with tempfile.TemporaryDirectory(prefix="robutt-field-") as folder:
        scen, res = os.path.join(folder, "field.xml"), os.path.join(folder, "result.json")
        Path(scen).write_text(text)
        cmd = [sim, "run", scen, "--result", res, "--quiet"] + (["--planner", "vfh"] if planner == "vfh" else [])
        # its own session, so that a time-out kills the simulator and anything it started
        with subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd=folder,
                              start_new_session=True) as p:
            try:
                _, err = p.communicate(timeout=time_limit)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.communicate()
                return {**_error(row, f"robutt-sim exceeded the time limit of {time_limit:g} s", folder),
                        "scenario": text}
        if p.returncode < 0:
            name = signal.Signals(-p.returncode).name
            return {**_error(row, f"robutt-sim was killed by {name}", folder), "scenario": text}
        if p.returncode not in OUTCOMES or not os.path.exists(res):
            last = (err.strip().splitlines() or ["no message"])[-1]
            return {**_error(row, f"robutt-sim exited with status {p.returncode}: {last}", folder),
                    "scenario": text}
        try:
            d = json.loads(Path(res).read_text())
        except (OSError, ValueError) as e:
            return {**_error(row, f"robutt-sim wrote an unreadable result: {e}", folder), "scenario": text}
    row.update(outcome=str(d.get("outcome")), loops=str(d.get("loops")), sim_time_s=_f(d.get("sim_time_s"), 3),
               path_length_mm=_f(d.get("path_length_mm"), 3), min_clearance_mm=_f(d.get("min_clearance_mm"), 3),
               hit=d.get("hit") or "", limited_steps=str(int(d.get("limited_steps", 0))))
    if row["outcome"] != OUTCOMES[p.returncode]:
        return {**_error(row, f"robutt-sim exited with status {p.returncode} but wrote {row['outcome']}", folder),
                "scenario": text}
    if row["outcome"] != "reached":
        row["scenario"] = text
    return row


def run_batch(blob: bytes, digest: str, jobs: list[tuple], planners: tuple[str, ...],
              time_limit: float) -> list[tuple[str, dict]]:
    """Several fields in one task (fewer, longer tasks: less scheduler work)."""
    return [pr for fam, seed, index, params in jobs
            for pr in run_field(blob, digest, fam, seed, index, params, planners, time_limit)]
