"""robutt-sweep's guarantees: the same results.csv byte for byte with 1 and 2
local workers, a plain pool and a real Dask cluster; no field lost or
duplicated when a worker dies; a crashing or hanging simulator gives an
`error` row; Ctrl-C keeps the rows done; bad input exits 2 in one line."""
from __future__ import annotations

import csv
import json
import re
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import N_FIELDS, PLAN, ROOT, dask_cluster, sweep, wrapper
from robutt_sweep.cli import main



def rows(folder):
    with open(folder / "results.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_reference_is_complete_and_ordered(reference):
    got = rows(reference)
    assert [(r["family"], int(r["index"])) for r in got] == \
        [("clutter", i) for i in range(16)] + [("gap", i) for i in range(6)]
    assert len(rows(reference / "baseline")) == N_FIELDS
    outcomes = {r["outcome"] for r in got}
    assert outcomes <= {"reached", "collision", "timeout"} and "reached" in outcomes
    # every field not reached is saved and reproduces its row
    failed = [r for r in got if r["outcome"] != "reached"]
    assert sorted(p.name for p in (reference / "fields").iterdir()) == \
        sorted(f"{r['family']}-5-{r['index']}.xml" for r in failed)
    # header exactly as issue 16 gives it; limited_steps from the result JSON
    # (MARMOT's robot.xml has the safety envelope on, and these fields make it cap)
    assert (reference / "results.csv").read_text().splitlines()[0] == \
        "family,seed,index,outcome,loops,sim_time_s,path_length_mm,straight_mm,min_clearance_mm,hit,limited_steps"
    assert all(int(r["limited_steps"]) >= 0 for r in got)
    assert any(int(r["limited_steps"]) > 0 for r in got)
    for name in ("report.md", "report.html", "clearance.png", "sweep.json"):
        assert (reference / name).is_file()
    report = (reference / "report.md").read_text()
    assert "VFH baseline" in report
    # the "static" column: collisions whose obstacle has no velocity in the saved field
    static = 0
    for r in got:
        if r["outcome"] == "collision":
            text = (reference / "fields" / f"{r['family']}-5-{r['index']}.xml").read_text()
            line = next(l for l in text.splitlines() if f'name="{r["hit"]}"' in l)
            static += "vx=" not in line
    row = next(l for l in report.splitlines() if l.startswith("| all: knowledge base |"))
    assert row.split("|")[5].strip() == str(static)


def test_report_links_a_workbench_page_per_worst_field(reference):
    """Issue 17: the sweep report links the page of each worst field, and
    the page is that field's run (its scenario name in the embedded JSON)."""
    html = (reference / "report.html").read_text()
    links = re.findall(r'<a href="(worst/[^"]+\.html)">', html)
    pngs = re.findall(r'<img src="(worst/[^"]+\.png)"', html)
    assert links and len(links) == len(pngs)
    for link in links:
        page = (reference / link).read_text()
        data = page[page.index('id="robutt-run">') + len('id="robutt-run">'):]
        data = json.loads(data[:data.index("</script>")])
        assert data["scenario"]["name"] == Path(link).stem
        assert f"]({link})" in (reference / "report.md").read_text()


def test_reproduced_field(reference, sim, tmp_path):
    """The first field not reached, run again from its saved scenario: the
    same outcome (robutt-sim's exit status: 3 a contact, 4 a time-out),
    loops and limited steps."""
    r = next(r for r in rows(reference) if r["outcome"] != "reached")
    res = tmp_path / "r.json"
    p = subprocess.run([sim, "run", reference / "fields" / f"{r['family']}-5-{r['index']}.xml", "--quiet",
                        "--result", res])
    assert p.returncode == {"collision": 3, "timeout": 4}[r["outcome"]]
    assert f'"loops": {r["loops"]},' in res.read_text()
    assert json.loads(res.read_text())["limited_steps"] == int(r["limited_steps"])


@pytest.mark.parametrize("how", [["--workers", 2], ["--pool", "--workers", 2]])
def test_same_csv_with_two_workers_and_a_pool(reference, sim, tmp_path, how):
    r = sweep("run", "-", *PLAN, *how, "--sim", sim, "--out", tmp_path, "--quiet", "--no-report")
    assert r.returncode == 0, r.stderr
    for sub in ("results.csv", "baseline/results.csv"):
        assert (tmp_path / sub).read_bytes() == (reference / sub).read_bytes()


def test_same_csv_through_a_real_cluster(reference, sim, tmp_path):
    with dask_cluster(tmp_path) as (address, _):
        assert address.startswith("tcp://127.0.0.1:")
        r = sweep("run", "-", *PLAN, "--scheduler", address, "--sim", sim, "--out", tmp_path / "o", "--quiet",
                  "--no-report")
    assert r.returncode == 0, r.stderr
    for sub in ("results.csv", "baseline/results.csv"):
        assert (tmp_path / "o" / sub).read_bytes() == (reference / sub).read_bytes()


def test_worker_killed_mid_sweep_loses_and_duplicates_nothing(reference, sim, tmp_path):
    slow = wrapper(tmp_path, sim, "sleep 0.1")   # about 4 s of work per worker
    out = tmp_path / "o"
    with dask_cluster(tmp_path, workers=2) as (address, workers):
        p = subprocess.Popen([sys.executable, "-m", "robutt_sweep.cli", "run", "-", *PLAN, "--scheduler", address,
                              "--sim", str(slow), "--out", str(out), "--quiet", "--no-report", "--batch", "2"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        partial = out / ".partial.csv"
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if partial.exists() and len(partial.read_text().splitlines()) >= 8:
                break
            time.sleep(0.05)
        done_before = len(partial.read_text().splitlines())
        workers[0].send_signal(signal.SIGKILL)
        so, se = p.communicate(timeout=120)
    assert p.returncode == 0, se
    assert 8 <= done_before < 2 * N_FIELDS, "the worker was not killed in the middle of the sweep"
    for sub in ("results.csv", "baseline/results.csv"):
        assert (out / sub).read_bytes() == (reference / sub).read_bytes()


def test_crash_and_hang_give_error_rows(reference, sim, tmp_path):
    body = ('grep -q \'name="clutter-5-3"\' "$2" && kill -SEGV $$\n'
            'grep -q \'name="clutter-5-7"\' "$2" && exec sleep 60')
    bad = wrapper(tmp_path, sim, body)
    t0 = time.monotonic()
    r = sweep("run", "-", *PLAN, "--workers", 2, "--sim", bad, "--out", tmp_path / "o", "--quiet",
              "--time-limit", 3, "--no-report")
    assert r.returncode == 0, r.stderr
    assert time.monotonic() - t0 < 60
    got, ref = rows(tmp_path / "o"), rows(reference)
    for g, want in zip(got, ref):
        if (g["family"], g["index"]) == ("clutter", "3"):
            assert (g["outcome"], g["hit"]) == ("error", "robutt-sim was killed by SIGSEGV")
        elif (g["family"], g["index"]) == ("clutter", "7"):
            assert (g["outcome"], g["hit"]) == ("error", "robutt-sim exceeded the time limit of 3 s")
        else:
            assert g == want
    assert len(got) == len(ref)
    assert (tmp_path / "o" / "fields" / "clutter-5-3.xml").is_file()


def test_ctrl_c_keeps_the_rows_done(sim, tmp_path):
    slow = wrapper(tmp_path, sim, "sleep 0.2")
    out = tmp_path / "o"
    p = subprocess.Popen([sys.executable, "-m", "robutt_sweep.cli", "run", "-", "--family", "clutter", "--count",
                          "200", "--seed", "5", "--workers", "1", "--sim", str(slow), "--out", str(out), "--quiet", "--batch", "2",
                          "--no-report"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                         # a terminal's foreground job takes Ctrl-C; one started by a shell's `&` (as a
                         # CI runner may be) inherits SIGINT ignored, and Python keeps it ignored
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    partial = out / ".partial.csv"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (partial.exists() and len(partial.read_text().splitlines()) >= 6):
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGINT)   # as a terminal's Ctrl-C: the whole process group
    so, se = p.communicate(timeout=60)
    assert p.returncode == 130, se
    assert "Traceback" not in se
    got = rows(out)
    assert 3 <= len(got) < 200
    assert "robutt-sweep: interrupted: kept the" in se
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["interrupted"] and meta["rows_done"] == len(got) and meta["rows_planned"] == 200
    assert len({r["index"] for r in got}) == len(got)


@pytest.mark.parametrize("args, msg", [
    (["--family", "clutter", "-p", "band=-1"], "robutt-sweep: error: family clutter: parameter band = -1 is "
                                               "outside [0, 20000]"),
    (["--family", "mud"], "robutt-sweep: error: unknown family 'mud' (known: paper, sparse, clutter, corridor, "
                          "gap, crossing)"),
    (["--family", "clutter:x"], "robutt-sweep: error: --family 'clutter:x': the count after ':' must be a whole "
                                "number >= 1"),
    (["--family", "clutter", "-p", "gap.gap_min=1"], "robutt-sweep: error: parameter 'gap.gap_min': gap is not "
                                                     "one of the families given"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, msg):
    rc = main(["run", str(ROOT / "knowledge" / "marmot"), *args, "--seed", "1", "--out", str(tmp_path)])
    err, out = capsys.readouterr()[::-1]
    assert (rc, err, out) == (2, msg + "\n", "")
    assert not (tmp_path / "results.csv").exists()


def test_not_a_kb_folder(tmp_path, capsys):
    rc = main(["run", str(tmp_path), "--family", "clutter", "--seed", "1", "--out", str(tmp_path / "o")])
    assert (rc, capsys.readouterr().err) == (2, f"{tmp_path}: error: not a knowledge base folder (no kb.xml)\n")


def test_compare_is_paired(reference, tmp_path):
    """The KB against the VFH baseline of the same sweep: counts by hand from
    the two CSVs, and the exact McNemar p of the discordant pairs."""
    from robutt_sweep.stats import mcnemar_exact
    kb = {(r["family"], r["index"]): r["outcome"] == "reached" for r in rows(reference)}
    vfh = {(r["family"], r["index"]): r["outcome"] == "reached" for r in rows(reference / "baseline")}
    a_only = sum(kb[k] and not vfh[k] for k in kb)
    b_only = sum(vfh[k] and not kb[k] for k in kb)
    both = sum(kb[k] and vfh[k] for k in kb)
    r = sweep("compare", reference, reference / "baseline", "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    line = next(l for l in r.stdout.splitlines() if l.startswith("| all |"))
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[1] == str(N_FIELDS)
    assert cells[2] == f"{100 * sum(kb.values()) / N_FIELDS:.1f} %"
    assert cells[3] == f"{100 * sum(vfh.values()) / N_FIELDS:.1f} %"
    assert cells[4:7] == [str(both), str(a_only), str(b_only)]
    assert cells[7] == f"{mcnemar_exact(a_only, b_only):.3g}"
    assert (tmp_path / "compare.png").stat().st_size > 1000
    assert (tmp_path / "compare.md").read_text() == r.stdout
