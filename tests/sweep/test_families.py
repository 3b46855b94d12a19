"""The scenario families: deterministic, valid, issue 15's clutter rules, a
free path in every field, one-line errors for bad parameters."""
from __future__ import annotations

import math
from pathlib import Path
import subprocess
import sys

import pytest
from lxml import etree

from robutt_sweep.families import FAMILIES
from robutt_sweep.freepath import has_free_path
from robutt_sweep.params import FamilyError
from robutt_sweep.scenario_xml import Disc


def parse(text: str):
    root = etree.fromstring(text.encode())
    obs = [(float(o.get("x")), float(o.get("y")), float(o.get("radius")),
            float(o.get("vx", 0)), float(o.get("vy", 0))) for o in root.findall("obstacle")]
    t = root.find("target")
    r = root.find("robot")
    return root, (float(t.get("x")), float(t.get("y"))), obs, float(r.get("radius"))


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_deterministic_and_distinct(name):
    fam = FAMILIES[name]
    a = [fam.generate(3, i, {}) for i in range(6)]
    assert a == [fam.generate(3, i, None) for i in range(6)]
    assert fam.generate(4, 1, {}) != a[1] or name == "paper"
    # order of drawing does not matter: index 5 alone equals index 5 after the others
    assert fam.generate(3, 5) == a[5]


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_no_overlap_at_start_and_free_path(name):
    for i in range(12):
        root, tgt, obs, rr = parse(FAMILIES[name].generate(11, i))
        assert all(math.hypot(x, y) > r + rr for x, y, r, *_ in obs)
        assert has_free_path((0, 0), tgt, [Disc(x, y, r) for x, y, r, *_ in obs], rr)


def test_clutter_is_issue_15():
    fam = FAMILIES["clutter"]
    counts = []
    for i in range(80):
        root, (tx, ty), obs, rr = parse(fam.generate(1, i))
        assert rr == 250
        dist = math.hypot(tx, ty)
        assert 2500 - 1 <= dist <= 4000 + 1
        ux, uy = tx / dist, ty / dist
        for x, y, r, vx, vy in obs:
            assert 40 <= r <= 150
            along, off = x * ux + y * uy, x * uy - y * ux
            assert -1 <= along <= dist + 1 and abs(off) <= 900 + 1
        cen = [(x, y) for x, y, *_ in obs]
        if len(cen) > 1:
            assert min(math.hypot(a[0] - b[0], a[1] - b[1]) for k, a in enumerate(cen) for b in cen[k + 1:]) >= 650
        moving = [o for o in obs if o[3] or o[4]]
        if i % 4 == 3:
            assert len(moving) == round(len(obs) / 2)
            assert all(math.hypot(o[3], o[4]) <= 200 + 1 for o in moving)
        else:
            assert not moving
        assert len(obs) <= 20
        counts.append(len(obs))
    assert min(counts) <= 7 and max(counts) >= 12   # the 5-20 draw is spread out


def test_free_path_check_finds_a_blocked_field():
    wall = [Disc(x, 1000, 100) for x in range(-3000, 3001, 300)]   # gaps of 100 mm
    assert not has_free_path((0, 0), (0, 2000), wall, 250, margin=0)
    opened = [d for d in wall if abs(d.x) > 500]                    # an 800 mm gap
    assert has_free_path((0, 0), (0, 2000), opened, 250, margin=0)


def test_parameters_change_the_field():
    fam = FAMILIES["clutter"]
    _, _, dense, _ = parse(fam.generate(2, 0, {"count_min": 15, "count_max": 15, "spacing_min": 600,
                                               "spacing_max": 600}))
    assert len(dense) >= 10
    _, _, none, _ = parse(fam.generate(2, 3, {"moving_share": 0}))
    assert not any(o[3] or o[4] for o in none)


@pytest.mark.parametrize("params, msg", [
    ({"count_min": 30}, "count_min = 30 is greater than count_max = 20"),
    ({"band": "wide"}, "parameter band: 'wide' is not a number"),
    ({"bogus": 1}, "unknown parameter 'bogus'"),
    ({"moving_share": 2}, "moving_share = 2 is outside [0, 1]"),
    ({"count_max": 2.5}, "count_max = 2.5 must be a whole number"),
])
def test_bad_parameter_is_a_family_error(params, msg):
    with pytest.raises(FamilyError, match=msg.replace("[", r"\[").replace("]", r"\]")):
        FAMILIES["clutter"].generate(1, 0, params)


def test_bad_parameter_on_the_command_line_is_one_line_and_exit_2(tmp_path):
    r = subprocess.run([sys.executable, "-m", "robutt_sweep.cli", "generate", "--family", "clutter",
                        "--seed", "1", "--index", "0", "-p", "spacing_min=abc"], capture_output=True, text=True)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr == "robutt-sweep: error: family clutter: parameter spacing_min: 'abc' is not a number\n"
    ff = tmp_path / "f.toml"
    ff.write_text('family = "gap"\n[params]\ngap_min = 2000\n')
    r = subprocess.run([sys.executable, "-m", "robutt_sweep.cli", "generate", "--family-file", str(ff),
                        "--seed", "1", "--index", "0"], capture_output=True, text=True)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1 and "gap_min = 2000 is greater" in r.stderr


def test_every_family_and_parameter_is_documented():
    doc = (Path(__file__).resolve().parents[2] / "docs" / "sweep.md").read_text()
    for name, fam in FAMILIES.items():
        assert f"### `{name}`" in doc
        section = doc.split(f"### `{name}`")[1].split("### `")[0]
        for k, p in fam.params.items():
            assert f"| `{k}` | {p.default:g} |" in section, (name, k)


def test_golden_field():
    """clutter seed 1 index 3, checked by hand once (every centre within the
    band: along 26..3511 of 3560 mm, |off| <= 868; radii 41..132; 4 of 9
    moving at 58..172 mm/s; the nearest rim-to-edge gap at the start 309 mm):
    the families must not drift, other engineers' figures depend on them."""
    golden = Path(__file__).resolve().parent / "golden" / "clutter-1-3.xml"
    assert FAMILIES["clutter"].generate(1, 3) == golden.read_text()

