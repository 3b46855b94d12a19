"""Property tests of the knowledge compiler (hypothesis).

Valid: random knowledge bases (random distance and speed sets, operators,
blending, behaviours with triggers, thresholds, weights and random
antecedent trees of AND / OR / NOT) are compiled with robutt-gen, built with
the fixed-point engine (tests/engine/enginelib.py) and run on random
environments; every output agrees with the float reference
(robutt_gen.reference.Evaluator) within robutt_gen.bounds.output_bounds,
except where the reference says a decision lies within rounding of its edge.

Invalid: one defect injected into a valid base (an undefined set, a point
outside the domain, a non-number, NaN, a threshold above 1, a duplicate
set, truncated XML, a DOCTYPE) gives exit 2, only `file:line: error:` lines
and never a Python traceback, and writes no output.

ROBUTT_PROPERTY_EXAMPLES (default 25) sets the invalid examples; a third
as many valid bases are built and run (each builds a C driver).
"""
from __future__ import annotations

import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "engine"))
import enginelib as L  # noqa: E402
from robutt_gen import bounds, pipeline, reference  # noqa: E402
from robutt_gen.diag import Diagnostics  # noqa: E402

SMALL = ROOT / "tests" / "generator" / "bases" / "small"
EXAMPLES = int(os.environ.get("ROBUTT_PROPERTY_EXAMPLES", "25"))
VALID_EXAMPLES = max(1, EXAMPLES // 3)  # each builds and runs a C driver (~6 s)
ENVS = 60
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, derandomize=False,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
HEADINGS = ["N", "NE", "E", "S", "W", "NW"]
DIAG = re.compile(r"^[^\s:][^:]*:\d+: (error|warning): .+$|^[^\s:][^:]*: (error|warning): .+$"
                  r"|^robutt-gen: \d+ errors?; nothing written$")


@st.composite
def sets_on(draw, lo, hi, prefix, n_min=2, n_max=4):
    """n sets (trapeze or triangle) with integer, ascending points in [lo, hi]."""
    n = draw(st.integers(n_min, n_max))
    out = []
    for i in range(n):
        kind = draw(st.sampled_from(["trapeze", "triangle"]))
        k = 4 if kind == "trapeze" else 3
        pts = sorted(draw(st.lists(st.integers(lo, hi), min_size=k, max_size=k)))
        if pts[-1] == pts[0]:
            pts[-1] = min(hi, pts[0] + 10) if pts[0] + 10 <= hi else pts[-1]
            pts[0] = pts[-1] - 10 if pts[-1] == pts[0] else pts[0]
        names = "abcd"[:k]
        body = "".join(f"<{c}>{p}</{c}>" for c, p in zip(names, pts))
        out.append(f"    <{prefix}{i}><type>{kind}</type>{body}</{prefix}{i}>")
    return out


@st.composite
def antecedent(draw, dist_sets, depth=0):
    cls = draw(st.sampled_from(["target", "obstacle"]))
    leaf = st.one_of(st.sampled_from([f"<{cls}>{d}</{cls}>" for d in dist_sets]),
                     st.sampled_from([f"<{cls}>{h}</{cls}>" for h in HEADINGS]))
    if depth >= 2 or draw(st.booleans()):
        return draw(leaf)
    op = draw(st.sampled_from(["and", "or", "not"]))
    if op == "not":
        return f"<not>{draw(antecedent(dist_sets, depth + 1))}</not>"
    if op == "and":  # one set per variable of one object in a cell: mix variables
        d = draw(st.sampled_from(dist_sets))
        h = draw(st.sampled_from(HEADINGS))
        return f"<and><{cls}>{d}</{cls}><{cls}>{h}</{cls}></and>"
    kids = [draw(antecedent(dist_sets, depth + 1)) for _ in range(draw(st.integers(2, 3)))]
    return f"<or>{''.join(kids)}</or>"


@st.composite
def knowledge_base(draw):
    dist = draw(sets_on(0, 1000, "d"))
    speed = draw(sets_on(-100, 400, "v"))
    dist_names = [f"d{i}" for i in range(len(dist))]
    speed_names = [f"v{i}" for i in range(len(speed))]
    tnorm = draw(st.sampled_from(["min", "product", "lukasiewicz"]))
    tconorm = draw(st.sampled_from(["max", "probsum", "bounded"]))
    blending = (f'<blending desirability="{draw(st.sampled_from(["scale", "clip"]))}" '
                f'arbitration="{draw(st.sampled_from(["cooperative", "competitive"]))}"/>')
    behaviours = []
    for b in range(draw(st.integers(1, 3))):
        weight = draw(st.sampled_from(["0.25", "0.5", "0.75", "1"]))
        trig = ""
        if b > 0 and draw(st.booleans()):
            thr = draw(st.sampled_from([0.25, 0.5, 0.75]))
            hys = draw(st.sampled_from([0.0, 0.125, thr / 2]))
            trig = f'<trigger threshold="{thr}" hysteresis="{hys}">{draw(antecedent(dist_names))}</trigger>'
        rules = []
        for _ in range(draw(st.integers(1, 6))):
            cons = f"<speed>{draw(st.sampled_from(speed_names))}</speed>"
            if draw(st.booleans()):
                cons += f"<phy>{draw(st.sampled_from(HEADINGS))}</phy>"
            if draw(st.booleans()):
                cons += f"<jog>{draw(st.sampled_from(['left', 'zero', 'right']))}</jog>"
            rules.append(f"    <rule>{cons}{draw(antecedent(dist_names))}</rule>")
        behaviours.append(f'  <behaviour name="b{b}" weight="{weight}">{trig}\n' + "\n".join(rules)
                          + "\n  </behaviour>")
    return {"dist": dist, "speed": speed, "tnorm": tnorm, "tconorm": tconorm,
            "rules": "<?xml version=\"1.0\"?>\n<rules>\n  " + blending + "\n" + "\n".join(behaviours)
            + "\n</rules>\n"}


def write_kb(spec, d: Path) -> Path:
    shutil.copytree(SMALL, d)
    kb = (d / "kb.xml").read_text()
    kb = kb.replace('tnorm="min" tconorm="max"', f'tnorm="{spec["tnorm"]}" tconorm="{spec["tconorm"]}"')
    (d / "kb.xml").write_text(kb)
    inp = (d / "robot_input.xml").read_text()
    inp = re.sub(r"<distance>.*?</distance>", "<distance>\n" + "\n".join(spec["dist"]) + "\n  </distance>",
                 inp, flags=re.S)
    (d / "robot_input.xml").write_text(inp)
    out = (d / "robot_output.xml").read_text()
    out = re.sub(r"<speed>.*?</speed>", "<speed>\n" + "\n".join(spec["speed"]) + "\n  </speed>", out,
                 flags=re.S)
    (d / "robot_output.xml").write_text(out)
    (d / "rules.xml").write_text(spec["rules"])
    return d


def compile_errors(d: Path, out: Path):
    r = subprocess.run([sys.executable, "-m", "robutt_gen", "build", str(d), "-o", str(out)],
                       capture_output=True, text=True, timeout=120)
    return r


@settings(SETTINGS, max_examples=VALID_EXAMPLES)
@given(spec=knowledge_base(), seed=st.integers(0, 2**31))
def test_random_valid_bases_agree_with_the_float_reference(spec, seed):
    with tempfile.TemporaryDirectory(prefix="robutt-prop-") as t:
        d = write_kb(spec, Path(t) / "kb")
        r = compile_errors(d, Path(t) / "gen-check")
        assert r.returncode == 0, r.stderr + spec["rules"]
        kb, robot, fp = pipeline.load(d, Diagnostics())
        _files, tables = pipeline.render_all(kb, robot, fp)
        bound = bounds.output_bounds(kb, tables)
        exe = L.build_driver(d, Path(t) / "build")
        rng = random.Random(seed)
        envs = [L.random_env(rng, kb, rng.randint(0, kb.max_objects - 1), target=rng.random() < 0.9)
                for _ in range(ENVS)]
        outs = L.run_driver(exe, [L.env_line(e, kb) for e in envs])
        ev = reference.Evaluator(kb)
        assert len(outs) == len(envs)
        for i, (e, line) in enumerate(zip(envs, outs)):
            ref = ev.evaluate(e)
            if ref.near_decision:
                continue
            st_, cv, ost, _act, _active, _n = L.parse_line(line, kb)
            assert st_ in (0, 1), line
            for j, v in enumerate(kb.outputs):
                assert (ost[j] == 0) == ref.fired[v.name], (i, v.name)
                if not ref.fired[v.name]:
                    continue
                want = ref.values[v.name]
                err = L.circ_diff(cv[j], want, v.hi - v.lo) if v.circular else abs(cv[j] - want)
                assert err <= bound[v.name], (f"env {i} {v.name}: C {cv[j]} reference {want} "
                                              f"error {err} > bound {bound[v.name]}\n{spec['rules']}")


def _mutations():
    return st.sampled_from([
        ("rules.xml", r"<speed>v0</speed>", "<speed>nonexistent</speed>"),
        ("robot_input.xml", r"<d0><type>(\w+)</type><a>\d+</a>", r"<d0><type>\1</type><a>-5000</a>"),
        ("robot_input.xml", r"<d0><type>(\w+)</type><a>\d+</a>", r"<d0><type>\1</type><a>12x</a>"),
        ("robot_output.xml", r"<v0><type>(\w+)</type><a>-?\d+</a>", r"<v0><type>\1</type><a>NaN</a>"),
        ("rules.xml", r'weight="[0-9.]+"', 'weight="1.5"'),
        ("robot_input.xml", r"(<d0>.*?</d0>)", r"\1\n    \1"),
        ("rules.xml", r"</rules>\s*$", ""),
        ("kb.xml", r"<\?xml version=\"1.0\"\?>", '<?xml version="1.0"?>\n<!DOCTYPE knowledge [<!ENTITY x "1">]>'),
        ("rules.xml", r"<rule>", "<rule><bogus/>"),
    ])


@SETTINGS
@given(spec=knowledge_base(), mutation=_mutations())
def test_random_invalid_bases_fail_cleanly(spec, mutation):
    fname, pat, rep = mutation
    with tempfile.TemporaryDirectory(prefix="robutt-prop-") as t:
        d = write_kb(spec, Path(t) / "kb")
        p = d / fname
        text = p.read_text()
        new, n = re.subn(pat, rep, text, count=1, flags=re.S)
        assume(n == 1)  # the drawn base may not hold what this defect edits
        p.write_text(new)
        out = Path(t) / "gen"
        r = compile_errors(d, out)
        assert r.returncode == 2, (r.returncode, r.stderr)
        assert "Traceback" not in r.stderr
        lines = [x for x in r.stderr.splitlines() if x.strip()]
        assert lines and all(DIAG.match(x) for x in lines), r.stderr
        assert any(": error: " in x for x in lines)
        assert not out.exists() or not any(out.iterdir())
