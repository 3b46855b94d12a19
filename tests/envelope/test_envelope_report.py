"""What robutt-sim reports of the envelope: the output XML names the object
that limited a step and by how much, the result JSON counts the limited
steps, the trace has a column, and --envelope overrides robot.xml."""
from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path

from lxml import etree

import fields

# a field the knowledge alone drives into (found with fields.py; the
# property test checks the family as a whole)
SEED = 150001


def scenario(tmp: Path) -> Path:
    p = tmp / "field.xml"
    p.write_text(fields.scenario_xml(fields.field(SEED), f"dense-{SEED}"))
    return p


def run(sim, *args):
    return subprocess.run([str(a) for a in (sim, *args)], capture_output=True, text=True)


def test_output_json_and_trace_report_the_limit(sim, tmp_path):
    scen = scenario(tmp_path)
    out, res, trace = tmp_path / "out", tmp_path / "r.json", tmp_path / "t.csv"
    p = run(sim, "run", scen, "--out", out, "--result", res, "--trace", trace)
    assert p.returncode in (0, 4), p.stderr
    assert "limited steps" in p.stdout
    d = json.loads(res.read_text())
    assert d["envelope"] is True and d["limited_steps"] > 0
    limited = []
    for f in sorted(out.glob("step-*.xml")):
        e = etree.parse(str(f)).getroot().find("envelope")
        if e is not None:
            limited.append((e.get("object"), float(e.get("cut"))))
    assert len(limited) == d["limited_steps"]
    names = {f"O{i}" for i in range(1, len(fields.field(SEED)["obstacles"]) + 1)}
    assert all(name in names and cut > 0.0 for name, cut in limited)
    rows = list(csv.DictReader(trace.open()))
    cuts = [float(r["envelope_cut"]) for r in rows[1:]]
    assert sum(1 for c in cuts if c > 0.0) == d["limited_steps"]
    assert sorted(c for c in cuts if c > 0.0) == sorted(c for _, c in limited)


def test_envelope_option_overrides_robot_xml(sim, tmp_path):
    scen = scenario(tmp_path)
    res = tmp_path / "r.json"
    assert run(sim, "run", scen, "--quiet", "--envelope", "off", "--result", res).returncode in (0, 3, 4)
    d = json.loads(res.read_text())
    assert d["envelope"] is False and d["limited_steps"] == 0
    p = run(sim, "run", scen, "--envelope", "maybe")
    assert p.returncode == 1
    assert "robutt-sim: error: --envelope: 'maybe' is neither on nor off" in p.stderr


def test_workbench_page_rings_the_object_that_limited_each_step(sim, tmp_path):
    """The page's per-step `limit` (docs/workbench.md) names, as an index of
    scenario.objects, the same object as the step's <envelope> element."""
    scen = scenario(tmp_path)
    out, page = tmp_path / "out", tmp_path / "run.html"
    p = run(sim, "run", scen, "--quiet", "--out", out, "--html", page)
    assert p.returncode in (0, 4), p.stderr
    html = page.read_text()
    start = html.index('<script type="application/json" id="robutt-run">')
    body = html[html.index(">", start) + 1:html.index("</script>", start)]
    data = json.loads(body)
    names = [o["name"] for o in data["scenario"]["objects"]]
    from_xml = {}
    for f in sorted(out.glob("step-*.xml")):
        root = etree.parse(str(f)).getroot()
        e = root.find("envelope")
        if e is not None:
            from_xml[int(root.get("step", f.stem.split("-")[1]))] = e.get("object")
    from_page = {s["step"]: names[s["limit"]] for s in data["steps"] if "limit" in s}
    assert from_xml, "the field must make the envelope limit"
    assert from_page == from_xml
