"""The fixed-point C runtime agrees with the float reference (robutt-gen's
evaluator, exact centroids) on 100,000 random environments for MARMOT and
40,000 for each other base (RB_AGREE_ENVS=N for N each), within
the bound the generator reports, and that bound is at most 0.5 % of each
output's range. Environments where a decision (a threshold, the minimum
activation, the circular window) lies within rounding of its edge are
counted and reported, not compared: there fixed and float may legitimately
take different branches."""
from __future__ import annotations

import os
import random
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

import enginelib as L
from robutt_gen import bounds, pipeline, reference
from robutt_gen.diag import Diagnostics

# Environments per base: 100,000 for the shipped base, 40,000 for each of
# the engine's operator and map-path bases (the float reference in Python
# is most of make test-engine's time); RB_AGREE_ENVS=N sets every base.
N_ENVS = {"marmot": 100000}
N_ENVS_OTHER = 40000
if "RB_AGREE_ENVS" in os.environ:
    N_ENVS = {}
    N_ENVS_OTHER = int(os.environ["RB_AGREE_ENVS"])
BASES = {
    "marmot": L.ROOT / "knowledge" / "marmot",
    "marmot_paper": L.ROOT / "knowledge" / "marmot_paper",
    "product": L.ROOT / "tests" / "engine" / "bases" / "product",
    "lukasiewicz": L.ROOT / "tests" / "engine" / "bases" / "lukasiewicz",
    # three classes and three-term cells: the generic object-map path
    "wide": L.ROOT / "tests" / "engine" / "bases" / "wide",
}


def _envs(kb, seed, n):
    rng = random.Random(seed)
    out = []
    for i in range(n):
        k = rng.randint(0, 50)
        out.append(L.random_env(rng, kb, k, target=(i % 10 != 9)))
    return out


def _ref_chunk(args):
    kb_dir, seed, n = args
    kb = L.load(kb_dir)
    ev = reference.Evaluator(kb)
    res = []
    for e in _envs(kb, seed, n):
        r = ev.evaluate(e)
        res.append(([r.values[v.name] for v in kb.outputs], [r.fired[v.name] for v in kb.outputs],
                    r.near_decision, r.rules_evaluated, [r.active[b.name] for b in kb.behaviours]))
    return res


@pytest.mark.parametrize("name", sorted(BASES))
def test_fixed_point_agrees_with_float_reference(name, tmp_path_factory):
    kb_dir = BASES[name]
    kb, robot, fp = pipeline.load(kb_dir, Diagnostics())
    _files, tables = pipeline.render_all(kb, robot, fp)
    bound = bounds.output_bounds(kb, tables)
    for v in kb.outputs:
        assert bound[v.name] <= 0.005 * (v.hi - v.lo), f"{v.name}: reported bound above 0.5 % of range"
    exe = L.build_driver(kb_dir, tmp_path_factory.mktemp(name))
    chunks = 8
    per = N_ENVS.get(name, N_ENVS_OTHER) // chunks
    seeds = [(str(kb_dir), 1000 + c, per) for c in range(chunks)]
    with ProcessPoolExecutor(max_workers=min(2, os.cpu_count() or 1)) as pool:
        refs = [r for part in pool.map(_ref_chunk, seeds) for r in part]
    envs = [e for (_d, s, n) in seeds for e in _envs(kb, s, n)]
    outs = L.run_driver(exe, [L.env_line(e, kb) for e in envs])
    assert len(outs) == len(envs)
    worst = {v.name: (0.0, -1) for v in kb.outputs}
    skipped = 0
    for i, (line, (vals, fired, near, nrules, active)) in enumerate(zip(outs, refs)):
        st, cv, ost, _act, cactive, crules = L.parse_line(line, kb)
        if near:
            skipped += 1
            continue
        assert cactive == [int(a) for a in active], f"env {i}: behaviours active {cactive}, reference {active}"
        assert crules == nrules, f"env {i}: {crules} rules evaluated, reference {nrules}"
        for j, v in enumerate(kb.outputs):
            assert (ost[j] == 0) == fired[j], f"env {i}: output {v.name} fired={ost[j] == 0}, reference {fired[j]}"
            err = L.circ_diff(cv[j], vals[j], v.hi - v.lo) if v.circular else abs(cv[j] - vals[j])
            if err > worst[v.name][0]:
                worst[v.name] = (err, i)
    print(f"\n[{name}] {len(envs)} environments, {skipped} near a decision edge (not compared)")
    for v in kb.outputs:
        err, i = worst[v.name]
        print(f"[{name}] worst {v.name}: {err:.5f} {v.unit} (bound {bound[v.name]:.5f}, "
              f"{100 * err / (v.hi - v.lo):.4f} % of range) at env {i}")
        assert err <= bound[v.name], f"{v.name}: {err} above bound {bound[v.name]} at env {i}: {L.env_line(envs[i], kb)}"
    assert skipped < 0.01 * len(envs), f"{skipped} environments near a decision edge: too many to trust the comparison"
