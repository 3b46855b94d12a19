"""Cross-check Robutt against fuzzylite 6 (make test-crosscheck).

For each base (min/max, product/probsum, lukasiewicz/bounded), each
behaviour on its own and each obstacle count, this builds a KB variant with
that one behaviour, its trigger removed (forced to 1) and weight 1, so that
blending - which FLL cannot express - is the identity. It then
  * generates the variant's tables (robutt-gen) and takes the generator's
    reported output bounds (bounds.output_bounds);
  * exports the variant to FLL flattened for target=1,obstacle=N;
  * builds crosscheck.cpp + rbx.c + the engine against those tables
    (ASan + UBSan) and runs it on random environments.
Total environments >= 10,000. Exit 1 if any variant disagrees.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from lxml import etree

from robutt_gen import bounds, fll, pipeline
from robutt_gen.diag import Diagnostics

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
CFLAGS = ["-std=c11", "-Wall", "-Wextra", "-Wconversion", "-Wshadow", "-Werror", "-pedantic"]
CXXFLAGS = ["-std=c++14", "-Wall", "-Wextra", "-Wshadow", "-Werror"]
SAN = ["-g", "-O1", "-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer"]
ENGINE_SRC = ["rb_engine.c", "rb_fuzzify.c", "rb_program.c", "rb_defuzz.c"]
BASES = {
    "minmax": ROOT / "knowledge" / "marmot_paper",
    "product": ROOT / "tests" / "engine" / "bases" / "product",
    "lukasiewicz": ROOT / "tests" / "engine" / "bases" / "lukasiewicz",
}
OBSTACLES = (0, 1, 5, 9)


def make_variant(base: Path, behaviour: str, dest: Path, height: bool = False) -> Path:
    """A copy of `base` with one behaviour, no trigger, weight 1."""
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(base, dest)
    parser = etree.XMLParser(resolve_entities=False, no_network=True)
    rules = etree.parse(str(dest / "rules.xml"), parser)
    for b in rules.getroot().findall("behaviour"):
        if b.get("name") != behaviour:
            b.getparent().remove(b)
            continue
        b.set("weight", "1")
        for t in b.findall("trigger"):
            b.remove(t)
    rules.write(str(dest / "rules.xml"), xml_declaration=True, encoding="utf-8")
    if height:
        kbx = etree.parse(str(dest / "kb.xml"), parser)
        for v in kbx.getroot().find("outputs").findall("variable"):
            v.set("defuzzifier", "height")
        kbx.write(str(dest / "kb.xml"), xml_declaration=True, encoding="utf-8")
    return dest


def sh(cmd, log):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        log.write(" ".join(map(str, cmd)) + "\n" + r.stdout + r.stderr)
        raise RuntimeError(f"command failed: {' '.join(map(str, cmd[:3]))} ... (see {log.name})")
    return r


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "build" / "crosscheck"))
    ap.add_argument("--envs", type=int, default=400, help="environments per variant")
    ap.add_argument("--resolution", type=int, default=10000)
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    log = open(out / "build.log", "w")

    main_obj = out / "crosscheck.o"
    sh(["g++", *CXXFLAGS, *SAN, f"-I{HERE}", "-c", str(HERE / "crosscheck.cpp"), "-o", str(main_obj)], log)

    jobs = []
    for bname, bdir in BASES.items():
        kb = pipeline.load(bdir, Diagnostics())[0]
        for b in kb.behaviours:
            for n in OBSTACLES:
                jobs.append((f"{bname}-{b.name}-o{n}", bdir, b.name, n, False))
    kb0 = pipeline.load(BASES["minmax"], Diagnostics())[0]
    for b in kb0.behaviours:  # the height defuzzifier: Constant terms + WeightedAverage
        jobs.append((f"height-{b.name}-o5", BASES["minmax"], b.name, 5, True))

    def build(job):
        name, bdir, beh, n, height = job
        d = out / name
        kbdir = make_variant(bdir, beh, d / "kb", height)
        kb, tables, _fp, _files = pipeline.build(kbdir, d / "gen", Diagnostics())
        with open(d / "bounds.txt", "w") as f:
            for k, v in sorted(bounds.output_bounds(kb, tables).items()):
                f.write(f"{k} {v!r}\n")
        others = ",".join(f"{c}={n}" for c in kb.classes[1:])
        objects = f"{kb.classes[0]}=1" + ("," + others if others else "")
        (d / "engine.fll").write_text(fll.export(kb, objects=objects, resolution=args.resolution))
        # circular outputs placed around the domain's start instead of its middle
        lo = min([v.lo for v in kb.outputs if v.circular] or [0.0])
        (d / "engine-w2.fll").write_text(fll.export(kb, objects=objects, resolution=args.resolution, window=lo))
        objs = []
        for src in [*(ROOT / "firmware" / "src" / s for s in ENGINE_SRC), d / "gen" / "robutt_kb.c", HERE / "rbx.c"]:
            o = d / (src.stem + ".o")
            sh(["gcc", *CFLAGS, *SAN, "-DRB_CFG_TRACE=0", f"-I{ROOT / 'firmware' / 'include'}", f"-I{d / 'gen'}",
                f"-I{HERE}", "-c", str(src), "-o", str(o)], log)
            objs.append(str(o))
        exe = d / "crosscheck"
        sh(["g++", *SAN, "-o", str(exe), str(main_obj), *objs, "-lfuzzylite"], log)
        return exe

    def run(job, seed):
        exe = build(job)
        d = exe.parent
        r = subprocess.run([str(exe), str(d / "engine.fll"), str(d / "bounds.txt"), str(args.envs), str(seed),
                            str(args.resolution), job[0], str(d / "engine-w2.fll")], capture_output=True, text=True)
        return job[0], r.returncode, r.stdout + r.stderr

    failed = []
    total = 0
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for name, rc, text in pool.map(lambda js: run(*js), [(j, 1000 + i) for i, j in enumerate(jobs)]):
            sys.stdout.write(text)
            total += args.envs
            if rc != 0:
                failed.append(name)
    # Canary: the same check must FAIL on an export that lost its NOT hedges
    # ("not touch" read as "touch"): the comparison can fail.
    d = out / jobs[0][0]
    canary = d / "engine-canary.fll"
    text = (d / "engine.fll").read_text()
    assert " is not " in text, "the canary needs a NOT in the first variant's rules"
    canary.write_text(text.replace(" is not ", " is "))
    r = subprocess.run([str(d / "crosscheck"), str(canary), str(d / "bounds.txt"), "200", "7",
                        str(args.resolution), "canary"], capture_output=True, text=True)
    if r.returncode != 1 or "FAIL" not in r.stdout:
        print("tests/crosscheck/run.py:1: error: the canary (NOT hedges dropped) was not caught")
        failed.append("canary")
    else:
        print(f"crosscheck: canary caught: the export without its NOT hedges disagrees "
              f"({r.stdout.count('FAIL')} failures reported before stopping)")
    print(f"crosscheck: {total} environments in {len(jobs)} variants, centroid resolution {args.resolution}; "
          f"{len(failed)} variant(s) disagree{': ' + ', '.join(failed) if failed else ''}")
    if total < 10000:
        print(f"tests/crosscheck/run.py:1: error: only {total} environments; the check needs at least 10,000")
        return 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
