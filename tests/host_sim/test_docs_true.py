"""The docs say what the tools do (issue 22): README's command table for
`make host KB=dir`, and docs/host-sim.md's trace columns and result fields
against a real robutt-sim run. A change of the outputs must come with its
docs, or this fails."""
from __future__ import annotations

import json
import re
import subprocess

from conftest import ROOT, run

README = ROOT / "README.md"
HOST_DOC = ROOT / "docs" / "host-sim.md"
SHORT = ROOT / "tests" / "host_sim" / "golden" / "short.xml"


def table(doc: str, heading: str) -> dict[str, str]:
    """`name` -> meaning of the two-column table under a '### heading'."""
    text = doc.split(f"### {heading}\n", 1)[1].split("\n#", 1)[0]
    rows = {}
    for line in text.splitlines():
        m = re.match(r"^\| ((?:`[^`]+`(?:, )?)+) \| (.+) \|$", line)
        if m:
            for name in re.findall(r"`([^`]+)`", m[1]):
                rows[name] = m[2]
    return rows


def test_readme_make_host_row_names_both_folders():
    row = next(line for line in README.read_text().splitlines() if line.startswith("| `make host"))
    assert "`build/host/robutt-sim`" in row and "`build/host-<folder>/robutt-sim`" in row, row
    # and the Makefile does that (dry run: nothing is built)
    r = subprocess.run(["make", "-n", "--no-print-directory", "host", "KB=tests/engine/bases/stages"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert re.search(r"-o build/host-stages/robutt-sim\b", r.stdout), r.stdout[-2000:]


def test_trace_columns_and_result_fields_are_documented(sim, kb, tmp_path):
    trace, result = tmp_path / "t.csv", tmp_path / "r.json"
    r = run([sim, "run", SHORT, "--quiet", "--trace", trace, "--result", result])
    assert r.returncode in (0, 4), r.stderr
    doc = HOST_DOC.read_text()
    cols = table(doc, "Trace columns (`--trace`)")
    header = trace.read_text().splitlines()[0].split(",")
    # the KB's outputs and behaviours stand for themselves in the header
    fixed = [c for c in header if c in cols]
    assert header[:5] == ["loop", "t", "x", "y", "heading"]
    assert [c for c in cols if not c.startswith("<")] == [c for c in fixed], (list(cols), header)
    assert "<outputs>" in cols and "<behaviours>" in cols
    # clearance: a running minimum of the obstacle gaps, not the current gap
    assert "minimum" in cols["clearance"] and "so far" in cols["clearance"]
    assert "target" in cols["target_gap"] and "centre" in cols["target_gap"]
    fields = table(doc, "Result fields (`--result`)")
    keys = list(json.loads(result.read_text()))
    assert sorted(fields) == sorted(keys), (sorted(fields), sorted(keys))
    assert "target_gap_mm" in fields
