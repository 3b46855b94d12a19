"""The envelope's guarantee, as a property: EV_FIELDS (default 3,000) random
dense fields of static obstacles (fields.py), each run by robutt-sim with
the envelope on: no contact, and the robot rim never comes closer to an
obstacle edge than robot.xml's margin (the default MARMOT's 20 mm). The
same fields with the envelope off do collide (so the fields do test it):
the default knowledge alone rarely touches anything, so that check drives
the paper's MARMOT (knowledge/marmot_paper, bound by --kb), which does."""
from __future__ import annotations

import json
import os
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import fields
from robutt_gen import robot
from robutt_gen.diag import Diagnostics

ROOT = Path(__file__).resolve().parents[2]
# the default MARMOT's <envelope><margin> (robutt-sim here is built with it)
MARGIN_MM = robot.load_robot(ROOT / "knowledge" / "marmot", Diagnostics()).envelope.margin
PAPER = ROOT / "knowledge" / "marmot_paper"
N_FIELDS = int(os.environ.get("EV_FIELDS", "3000"))
FIRST_SEED = 150000       # fresh seeds: the family was tried on 0..3999 while writing it


def run_field(sim: Path, tmp: Path, seed: int, mode: str, extra=()) -> dict:
    scen = tmp / f"field-{seed}.xml"
    if not scen.exists():
        scen.write_text(fields.scenario_xml(fields.field(seed), f"dense-{seed}"))
    res = tmp / f"field-{seed}-{mode}.json"
    p = subprocess.run([str(sim), "run", str(scen), "--quiet", "--envelope", mode, "--result", str(res), *extra],
                       capture_output=True, text=True)
    assert p.returncode in (0, 3, 4), f"seed {seed}: exit {p.returncode}: {p.stderr}"
    d = json.loads(res.read_text())
    res.unlink()
    d["seed"] = seed
    return d


def run_many(sim, tmp, seeds, mode, extra=()):
    with ThreadPoolExecutor(max_workers=2) as ex:
        return list(ex.map(lambda s: run_field(sim, tmp, s, mode, extra), seeds))


def test_no_contact_with_the_envelope_on(sim, tmp_path):
    results = run_many(sim, tmp_path, range(FIRST_SEED, FIRST_SEED + N_FIELDS), "on")
    contacts = [(d["seed"], d["hit"]) for d in results if d["outcome"] == "collision"]
    assert not contacts, f"contacts with the envelope on: {contacts[:20]}"
    closest = min((d["min_clearance_mm"], d["seed"]) for d in results if d["min_clearance_mm"] is not None)
    assert closest[0] >= MARGIN_MM, f"seed {closest[1]}: rim {closest[0]:.3f} mm from an obstacle"
    limited = sum(1 for d in results if d["limited_steps"] > 0)
    reached = sum(1 for d in results if d["outcome"] == "reached")
    print(f"\n{N_FIELDS} dense static fields, envelope on: 0 contacts, closest {closest[0]:.3f} mm "
          f"(seed {closest[1]}), limited in {limited}, reached {reached}")
    assert limited > N_FIELDS // 10  # the envelope did work in these fields


def test_the_same_fields_collide_with_the_envelope_off(sim, tmp_path):
    n = min(N_FIELDS, 300)
    results = run_many(sim, tmp_path, range(FIRST_SEED, FIRST_SEED + n), "off", ["--kb", PAPER])
    collided = sum(1 for d in results if d["outcome"] == "collision")
    print(f"\n{n} of the fields, envelope off, the paper's MARMOT: {collided} contacts")
    assert collided > n // 10
    assert all(d["limited_steps"] == 0 and d["envelope"] is False for d in results)
