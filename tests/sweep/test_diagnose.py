"""diagnose.py: each kind from a hand-made trace (figures worked by hand),
and on the reference sweep one diagnosis row per field not reached, its
kind reproduced from a trace of that field."""
from __future__ import annotations

import csv
import subprocess

import pytest

from robutt_sweep.diagnose import KINDS, classify, table, weights

BEH = ["reach_target", "keep_clear"]


def trace(n, status="ok", step=(0.0, 0.0), wheels=(0, 0, 0), cut=0.0, degrees=(0.0, 0.0), dt=0.01):
    """a start row and n steps: the robot moves by step (mm) each loop"""
    rows = [dict(loop="0", t="0.000000", x="0", y="0", wheel0="0", wheel1="0", wheel2="0", status="start",
                 envelope_cut="0", reach_target="0", keep_clear="0")]
    for i in range(1, n + 1):
        rows.append(dict(loop=str(i), t=f"{i * dt:.6f}", x=str(step[0] * i), y=str(step[1] * i),
                         wheel0=str(wheels[0]), wheel1=str(wheels[1]), wheel2=str(wheels[2]), status=status,
                         envelope_cut=str(cut), reach_target=str(degrees[0]), keep_clear=str(degrees[1])))
    return rows


W = {"reach_target": 1.0, "keep_clear": 0.2}


def test_unsure():
    d = classify(trace(500, status="defaulted"), "timeout", BEH, W)
    assert d["kind"] == "unsure" and d["unsure_share"] == "1.00" and d["leading"] == "-"


def test_held_by_the_envelope():
    # wheels 0 (the envelope cut all of it), 42.7 mm/s cut every step, no motion
    d = classify(trace(500, cut=42.7, degrees=(0.0, 1.0)), "timeout", BEH, W)
    assert d["kind"] == "held" and d["limited_share"] == "1.00" and d["leading"] == "keep_clear"


def test_stopped_by_its_rules():
    assert classify(trace(500), "timeout", BEH, W)["kind"] == "stopped"


def test_dithering_and_on_its_way():
    # the last 3 s: 300 steps of 0.9 mm = 270 mm (under 300): dithering;
    # 1.1 mm a step = 330 mm: on its way
    slow = classify(trace(500, step=(0.9, 0.0), wheels=(5, -5, 5)), "timeout", BEH, W)
    assert slow["kind"] == "dithering" and slow["net_mm"] == "270"
    assert classify(trace(500, step=(0.0, 1.1), wheels=(5, -5, 5)), "timeout", BEH, W)["kind"] == "on its way"


def test_leading_is_weight_times_degree():
    # reach_target 0.3 x 1.0 = 0.3 beats keep_clear 1.0 x 0.2 = 0.2; with
    # equal weights keep_clear leads
    t = trace(400, step=(2.0, 0.0), wheels=(1, 1, 1), degrees=(0.3, 1.0))
    assert classify(t, "timeout", BEH, W)["leading"] == "reach_target"
    assert classify(t, "timeout", BEH, {})["leading"] == "keep_clear"


def test_collision_kinds():
    assert classify(trace(50, status="defaulted"), "collision", BEH, W)["kind"] == "unsure"
    assert classify(trace(50), "collision", BEH, W)["kind"] == "at rest"
    assert classify(trace(50, wheels=(0, 3, 0), step=(1, 1)), "collision", BEH, W)["kind"] == "moving"


def test_table_counts_and_shares():
    diag = [dict(field=f"clutter-1-{i}", outcome="timeout", kind="dithering", leading="keep_clear") for i in range(3)]
    diag.append(dict(field="clutter-1-9", outcome="collision", kind="moving", leading="reach_target"))
    rows = table(diag, 40)
    assert [r[:4] for r in rows] == [["timeout", "dithering", "3", "7.5 %"], ["collision", "moving", "1", "2.5 %"]]
    assert rows[0][5] == "keep_clear 3" and rows[0][6] == "clutter-1-0 clutter-1-1 clutter-1-2"


def test_weights_from_the_base(tmp_path):
    """the weights of knowledge/marmot/rules.xml, read by the generator's
    model; a folder that is no valid base gives none"""
    from conftest import ROOT
    w = weights(ROOT / "knowledge" / "marmot")
    assert w == {"reach_target": 1.0, "detour_cw_30": 0.75, "detour_ccw_30": 0.74, "detour_cw_60": 0.5,
                 "detour_ccw_60": 0.49, "detour_cw_90": 0.25, "detour_ccw_90": 0.24, "go_on": 0.7,
                 "keep_clear": 0.2, "back_off": 0.15, "dodge": 1.0}
    (tmp_path / "kb.xml").write_text("<knowledge")
    assert weights(tmp_path) == {}
    assert weights(tmp_path / "missing") == {}
    assert weights(ROOT / "tests" / "generator" / "broken" / "undefined_set") == {}


def test_reference_sweep_is_diagnosed(reference, sim, tmp_path):
    """one row per field the base did not reach, in results.csv's order, and
    each row's kind is what classify gives on a fresh trace of that field"""
    from conftest import ROOT
    with open(reference / "results.csv", newline="") as f:
        failed = [r for r in csv.DictReader(f) if r["outcome"] in KINDS]
    with open(reference / "diagnosis.csv", newline="") as f:
        diag = list(csv.DictReader(f))
    assert [d["field"] for d in diag] == [f"{r['family']}-{r['seed']}-{r['index']}" for r in failed]
    assert all(d["kind"] in KINDS[d["outcome"]] for d in diag)
    report = (reference / "report.md").read_text()
    assert "## Why not reached" in report
    if not diag:
        pytest.skip("every reference field was reached")
    d = diag[0]
    tr = tmp_path / "t.csv"
    subprocess.run([sim, "run", reference / "fields" / f"{d['field']}.xml", "--trace", tr, "--quiet"])
    with open(tr, newline="") as f:
        reader = csv.DictReader(f)
        head = reader.fieldnames
        rows = list(reader)
    beh = head[head.index("envelope_cut") + 1:head.index("canopen")]
    again = classify(rows, d["outcome"], beh, weights(ROOT / "knowledge" / "marmot"))
    assert (again["kind"], again["leading"], again["net_mm"]) == (d["kind"], d["leading"], d["net_mm"])


def _folder(path, outcomes, kinds):
    """a sweep folder of clutter fields 0.. with these outcomes, and a
    diagnosis.csv of these kinds (None: none written)"""
    from robutt_sweep.results import csv_text
    from robutt_sweep.sim import COLUMNS
    path.mkdir()
    rows = [{**dict.fromkeys(COLUMNS, ""), "family": "clutter", "seed": "3", "index": str(i), "outcome": o,
             "limited_steps": "0"} for i, o in enumerate(outcomes)]
    (path / "results.csv").write_text(csv_text(rows))
    if kinds is not None:
        (path / "diagnosis.csv").write_text("field,outcome,kind,leading,net_mm,path_mm,unsure_share,limited_share\n" +
                                            "".join(f"clutter-3-{i},{outcomes[i]},{k},x,0,0,0,0\n"
                                                    for i, k in kinds.items()))
    return path


def test_compare_says_what_became_of_each_failure(tmp_path):
    """A: 0 reached, 1-2 unsure time-outs, 3 dithering, 4 a moving collision;
    B: 0 dithering (new), 1 reached, 2 still unsure, 3 on its way (other),
    4 reached. By hand: unsure 2 -> 1 reached, 1 the same; dithering 1 ->
    1 other; moving 1 -> 1 reached; new in B: one dithering time-out."""
    from robutt_sweep.compare import compare
    a = _folder(tmp_path / "a", ["reached", "timeout", "timeout", "timeout", "collision"],
                {1: "unsure", 2: "unsure", 3: "dithering", 4: "moving"})
    b = _folder(tmp_path / "b", ["timeout", "reached", "timeout", "timeout", "reached"],
                {0: "dithering", 2: "unsure", 3: "on its way"})
    text = compare(a, b, tmp_path / "out")
    table = [l for l in text.splitlines() if l.startswith("| A ") or l.startswith("| new in B")]
    assert table == ["| A timeout: unsure | 2 | 1 | 1 | 0 |",
                     "| A timeout: dithering | 1 | 0 | 0 | 1 |",
                     "| A collision: moving | 1 | 1 | 0 | 0 |",
                     "| new in B timeout: dithering | 1 |  |  |  |"]
    # without diagnosis.csv on either side there is no such section
    c = _folder(tmp_path / "c", ["reached"] * 5, None)
    d = _folder(tmp_path / "d", ["reached"] * 5, None)
    assert "What became" not in compare(c, d, tmp_path / "out2")
