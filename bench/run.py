"""The benchmark (make bench-core): figures, not tests.

Per step, for the default base with a target alone, + 5, + 9 and + 50
obstacles (bench/envgen.h: 256 random environments, cycled):
  * Robutt's ns/step (median of batches of warm steps, -O2; the lowest of
    TIME_RUNS such medians, each engine's runs interleaved with the
    others', since other work on a shared machine only ever adds time) and
    instructions/step (valgrind callgrind, counting rb_engine_step only);
  * fuzzylite 6 on the exported engine, in the same run: centroid
    resolution 100 (its default) and a cheaper setting (resolution 20);
    instructions counted in fl::Engine::process() only;
  * the ratios, and the agreement of fuzzylite at resolution 10,000 with
    Robutt built for the flat variant of the base (what FLL can express:
    every behaviour on, desirability 1; docs/fll-export.md).
Scaling: synthetic bases of 30, 300 and 3,000 rules, with and without
triggering thresholds. Compile time of the generator. The firmware's size
when build/firmware/robutt.map exists (make size). Writes
out/bench/report.md and prints it.
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "crosscheck"))
sys.path.insert(0, str(ROOT / "bench"))

from robutt_gen import fll, pipeline  # noqa: E402
from robutt_gen.diag import Diagnostics  # noqa: E402

import synth_kb  # noqa: E402

CFLAGS = ["-std=c11", "-O2", "-Wall", "-Wextra", "-Wconversion", "-Wshadow", "-Werror", "-pedantic",
          "-DRB_CFG_TRACE=0"]
CXXFLAGS = ["-std=c++14", "-O2", "-Wall", "-Wextra", "-Wshadow", "-Werror"]
ENGINE_SRC = ["rb_engine.c", "rb_fuzzify.c", "rb_program.c", "rb_defuzz.c"]
ENVELOPE_SRC = ["rb_envelope.c", "rb_kin.c", "rb_trig.c"]
CASES = (0, 5, 9, 50)
TIME_RUNS = 5  # timed runs per engine and case: the lowest median is reported
CHEAP = 20
EXACT = 10000


def sh(cmd, **kw):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.stderr.write(" ".join(map(str, cmd)) + "\n" + r.stdout + r.stderr)
        raise SystemExit(f"bench/run.py: error: command failed: {cmd[0]}")
    return r.stdout


def flat_variant(base: Path, dest: Path) -> Path:
    """Every behaviour, trigger removed, weight 1: blending is the identity."""
    from lxml import etree
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(base, dest)
    parser = etree.XMLParser(resolve_entities=False, no_network=True)
    rules = etree.parse(str(dest / "rules.xml"), parser)
    for b in rules.getroot().findall("behaviour"):
        b.set("weight", "1")
        for t in b.findall("trigger"):
            b.remove(t)
    rules.write(str(dest / "rules.xml"), xml_declaration=True, encoding="utf-8")
    return dest


def gen(kb: Path, out: Path):
    kbm, tables, _fp, _files = pipeline.build(kb, out, Diagnostics())
    return kbm


def build_rb(gen_dir: Path, exe: Path):
    inc = [f"-I{ROOT / 'firmware' / 'include'}", f"-I{gen_dir}", f"-I{ROOT / 'tests' / 'crosscheck'}"]
    srcs = [ROOT / "firmware" / "src" / s for s in ENGINE_SRC + ["rb_kb_image.c"]] + \
        [gen_dir / "robutt_kb.c", gen_dir / "robutt_kb_image.c", ROOT / "bench" / "bench_rb.c"]
    # the tables bound from the knowledge image (the runtime's one path)
    sh(["gcc", *CFLAGS, "-DBENCH_IMAGE", *inc, "-g", "-o", exe, *srcs])


def build_rb_envelope(gen_dir: Path, exe: Path):
    """bench_rb with the motion chain and the safety envelope (envcount)."""
    inc = [f"-I{ROOT / 'firmware' / 'include'}", f"-I{gen_dir}", f"-I{ROOT / 'tests' / 'crosscheck'}",
           f"-I{ROOT / 'tests' / 'target'}"]
    srcs = [ROOT / "firmware" / "src" / s for s in ENGINE_SRC + ENVELOPE_SRC] + [
        gen_dir / "robutt_kb.c", gen_dir / "robutt_robot.c", ROOT / "tests" / "target" / "motion_chain.c",
        ROOT / "bench" / "bench_rb.c"]
    sh(["gcc", *CFLAGS, "-DBENCH_ENVELOPE", *inc, "-g", "-o", exe, *srcs])


def envelope_ir(exe: Path, outdir: Path, n: int, steps: int = 2000) -> tuple[float, float, float]:
    """(envelope instructions per step, limited share, near obstacles per step)."""
    out = outdir / f"callgrind.env{n}"
    r = sh(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", "--toggle-collect=rb_envelope_command",
            "--toggle-collect=rb_envelope_output", exe, "envcount", n, steps]).split()
    m = re.search(r"^totals:\s+(\d+)", out.read_text(), re.M) or re.search(r"^summary:\s+(\d+)", out.read_text(), re.M)
    return int(m.group(1)) / steps, float(r[1]), float(r[2])


def build_fl(gen_dir: Path, exe: Path):
    inc = [f"-I{ROOT / 'firmware' / 'include'}", f"-I{gen_dir}", f"-I{ROOT / 'tests' / 'crosscheck'}",
           f"-I{ROOT / 'bench'}"]
    objs = []
    for s in [ROOT / "firmware" / "src" / s for s in ENGINE_SRC] + [gen_dir / "robutt_kb.c",
                                                                    ROOT / "tests" / "crosscheck" / "rbx.c"]:
        o = exe.parent / (exe.name + "-" + s.stem + ".o")
        sh(["gcc", *CFLAGS, *inc, "-c", s, "-o", o])
        objs.append(o)
    sh(["g++", *CXXFLAGS, *inc, "-g", "-o", exe, ROOT / "bench" / "bench_fl.cpp", *objs, "-lfuzzylite"])


def callgrind(cmd, fn, outdir: Path, tag: str, steps: int) -> float:
    """Instructions per step inside `fn` (inclusive), from callgrind's totals."""
    out = outdir / f"callgrind.{tag}"
    sh(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", f"--toggle-collect={fn}", *cmd])
    text = out.read_text()
    m = re.search(r"^totals:\s+(\d+)", text, re.M) or re.search(r"^summary:\s+(\d+)", text, re.M)
    return int(m.group(1)) / steps


def machine() -> str:
    cpu = ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    gcc = sh(["gcc", "-dumpfullversion"]).strip()
    try:
        flv = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "libfuzzylite-dev"], capture_output=True,
                             text=True).stdout.strip()
    except OSError:
        flv = "?"
    return (f"{cpu or platform.processor()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}; "
            f"gcc {gcc} -O2; fuzzylite {flv} (Debian libfuzzylite-dev)")


def r50_env(rows) -> float:
    r = next(r for r in rows if r["n"] == 50)
    return r["env_ir"] / r["rb_ir"]


def fmt_ns(ns: float) -> str:
    return f"{ns:,.0f}" if ns >= 100 else f"{ns:.1f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=str(ROOT / "build" / "bench"))
    ap.add_argument("--out", default=str(ROOT / "out" / "bench"))
    ap.add_argument("--kb", default=str(ROOT / "knowledge" / "marmot_paper"))
    args = ap.parse_args(argv)
    t_start = time.monotonic()
    B, O = Path(args.build), Path(args.out)
    B.mkdir(parents=True, exist_ok=True)
    O.mkdir(parents=True, exist_ok=True)
    kb_dir = Path(args.kb)
    print("bench: building", flush=True)

    # ---- default base and its flat variant -----------------------------------
    kb = gen(kb_dir, B / "default" / "gen")
    build_rb(B / "default" / "gen", B / "default" / "bench_rb")
    build_rb_envelope(B / "default" / "gen", B / "default" / "bench_rb_env")
    flat = flat_variant(kb_dir, B / "flat" / "kb")
    kbf = gen(flat, B / "flat" / "gen")
    build_rb(B / "flat" / "gen", B / "flat" / "bench_rb")
    build_fl(B / "flat" / "gen", B / "flat" / "bench_fl")
    n_rules = sum(len(b.rules) for b in kb.behaviours)
    others = ",".join(f"{c}={{n}}" for c in kb.classes[1:])
    lo = min([v.lo for v in kbf.outputs if v.circular] or [0.0])
    ffiles = {}
    for n in CASES:
        objs = f"{kb.classes[0]}=1," + others.format(n=n)
        f1, f2 = B / "flat" / f"o{n}.fll", B / "flat" / f"o{n}-w2.fll"
        f1.write_text(fll.export(kbf, objects=objs, resolution=100))
        f2.write_text(fll.export(kbf, objects=objs, resolution=100, window=lo))
        f3 = B / "flat" / f"o{n}-compact.fll"
        f3.write_text(fll.export(kbf, objects=objs, resolution=100, compact=True))
        ffiles[n] = (f1, f2, f3)

    rows = []
    for n in CASES:
        print(f"bench: target + {n} obstacles", flush=True)
        f1, f2, f3 = ffiles[n]
        runs = {"rb": [], "rbf": [], "fl100": [], "flc": [], "flk": []}
        for _ in range(TIME_RUNS):
            rb = sh([B / "default" / "bench_rb", "time", n]).split()
            rbf = sh([B / "flat" / "bench_rb", "time", n]).split()
            runs["rb"].append(float(rb[0]))
            runs["rbf"].append(float(rbf[0]))
            runs["fl100"].append(float(sh([B / "flat" / "bench_fl", "time", f1, n, 100])))
            runs["flc"].append(float(sh([B / "flat" / "bench_fl", "time", f1, n, CHEAP])))
            runs["flk"].append(float(sh([B / "flat" / "bench_fl", "time", f3, n, 100])))
        rb_ns, rb_rules = min(runs["rb"]), float(rb[1])
        fl100, flc, flk = min(runs["fl100"]), min(runs["flc"]), min(runs["flk"])
        rb_ir = callgrind([B / "default" / "bench_rb", "count", n, 2000], "rb_engine_step", B, f"rb{n}", 2000)
        env_ir, env_limited, env_near = envelope_ir(B / "default" / "bench_rb_env", B, n)
        steps = 10 if n >= 50 else 30
        fl100_ir = callgrind([B / "flat" / "bench_fl", "count", f1, n, 100, steps], "fl::Engine::process()", B,
                             f"fl{n}", steps)
        flc_ir = callgrind([B / "flat" / "bench_fl", "count", f1, n, CHEAP, steps], "fl::Engine::process()", B,
                           f"flc{n}", steps)
        agree = {}
        for res in (EXACT, 100, CHEAP):
            lines = sh([B / "flat" / "bench_fl", "agree", f1, f2, n, res]).splitlines()
            agree[res] = {ln.split()[0]: float(ln.split()[1]) for ln in lines if not ln.startswith("compared")}
            agree[res]["_counts"] = lines[-1]
        rows.append(dict(n=n, rb_ns=rb_ns, rb_rules=rb_rules, rb_ok=float(rb[2]), rbf_ns=min(runs["rbf"]),
                         rb_spread=(min(runs["rb"]), max(runs["rb"])),
                         rbf_rules=float(rbf[1]), rb_ir=rb_ir, env_ir=env_ir, env_limited=env_limited,
                         env_near=env_near, fl100=fl100, flc=flc, fl100_ir=fl100_ir, flc_ir=flc_ir, flk=flk,
                         agree=agree))

    # ---- scaling ------------------------------------------------------------------
    scale = []
    for nr in (30, 300, 3000):
        for thr in (True, False):
            tag = f"synth{nr}{'' if thr else '-nothr'}"
            print(f"bench: {tag}", flush=True)
            d = synth_kb.write(B / tag / "kb", nr, thresholds=thr)
            gen(d, B / tag / "gen")
            build_rb(B / tag / "gen", B / tag / "bench_rb")
            r = sh([B / tag / "bench_rb", "time", 9]).split()
            ir = callgrind([B / tag / "bench_rb", "count", 9, 500], "rb_engine_step", B, tag, 500)
            scale.append(dict(rules=nr, thr=thr, ns=float(r[0]), evaluated=float(r[1]), ir=ir))

    # ---- compile time --------------------------------------------------------------
    comp = []
    synth2000 = synth_kb.write(B / "synth2000" / "kb", 2000)
    for name, d in (("default base", kb_dir), ("synthetic 2,000 rules", synth2000)):
        t0 = time.monotonic()
        rep = sh([ROOT / ".venv" / "bin" / "robutt-gen", "build", d, "-o", B / "compile" / name.split()[0],
                  "--report"])
        wall = time.monotonic() - t0
        m = re.search(r"compile time: ([\d.]+) ms", rep)
        comp.append((name, float(m.group(1)) if m else float("nan"), wall * 1000))

    # ---- size (make size writes the map) ----------------------------------------------
    size_txt = None
    mp = ROOT / "build" / "firmware" / "robutt.map"
    elf = ROOT / "build" / "firmware" / "robutt.elf"
    if mp.exists() and elf.exists():
        size_txt = sh(["arm-none-eabi-size", "-A", elf]) if shutil.which("arm-none-eabi-size") else None
        fw = ROOT / "tests" / "target" / "fw_size.py"
        if fw.exists():
            # the same attribution as make size: ram_sizes.o (written by make size) names each module's RAM
            ram = ROOT / "build" / "firmware" / "ram_sizes.o"
            extra = ["--sizes-obj", ram, "--nm", "arm-none-eabi-nm"] if ram.exists() else []
            r = subprocess.run([sys.executable, fw, "--map", mp, "--ci-dir", ROOT / "build" / "firmware" / "obj",
                                *extra, "--flash-budget", "65536", "--ram-budget", "8192"], capture_output=True, text=True)
            size_txt = (size_txt or "") + "\n" + r.stdout + r.stderr

    # ---- report ------------------------------------------------------------------------
    now = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    L = [f"# Robutt benchmark", "", f"{now}, {machine()}.", "",
         f"Base `{kb_dir.name}` (BENCH_KB): {n_rules} rules in {len(kb.behaviours)} behaviours. "
         "Environments: a target within 4.5 m, obstacles within 3 m (bench/envgen.h), 256 cycled. "
         f"ns/step: the lowest of {TIME_RUNS} medians of batches of warm steps, each engine's runs interleaved with the others' (other work on this shared machine only ever adds time; Robutt's spread is listed below). Instructions: valgrind callgrind, "
         "inside `rb_engine_step` / `fl::Engine::process()` only.", "",
         "fuzzylite runs the FLL that `robutt-gen export-fll` writes for the base (object maps flattened for "
         "the case's object count, rules merged per output set, UnboundedSum, Centroid). FLL cannot express "
         "triggering or blending, so that engine evaluates every behaviour's rules in every step (the flat "
         "variant: triggers forced to 1, weights 1); Robutt (default) runs the real base with triggering. "
         "`Robutt flat` is Robutt on the flat variant, the same semantics as the FLL.", "",
         "## Per step", "",
         "| case | Robutt ns | Robutt instr | rules evaluated | Robutt flat ns | fuzzylite c100 ns | c100 instr | "
         f"fuzzylite c{CHEAP} ns | c{CHEAP} instr | c100 / Robutt (ns) | c100 / Robutt (instr) | "
         f"c{CHEAP} / Robutt (ns) | fuzzylite compact c100 ns | compact / Robutt (ns) |",
         "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        L.append(f"| target + {r['n']} | {fmt_ns(r['rb_ns'])} | {r['rb_ir']:,.0f} | {r['rb_rules']:.1f} | "
                 f"{fmt_ns(r['rbf_ns'])} | {fmt_ns(r['fl100'])} | {r['fl100_ir']:,.0f} | {fmt_ns(r['flc'])} | "
                 f"{r['flc_ir']:,.0f} | {r['fl100'] / r['rb_ns']:,.0f}x | {r['fl100_ir'] / r['rb_ir']:,.0f}x | "
                 f"{r['flc'] / r['rb_ns']:,.0f}x | {fmt_ns(r['flk'])} | {r['flk'] / r['rb_ns']:,.0f}x |")
    outs = [v.name for v in kbf.outputs]
    L += ["", "c100 / c20: centroid resolution 100 (fuzzylite's default) / 20 (the cheaper setting). `compact`: "
          "`export-fll --compact`, one FLL rule per Robutt rule with Maximum aggregation, the usual Mamdani "
          "program a fuzzylite user would write: about 3x fewer propositions than the exact export (which "
          "repeats each rule once per output it names) but NOT Robutt's semantics, so cost only.", "",
          f"Robutt ns over the {TIME_RUNS} runs (lowest - highest median): " +
          "; ".join(f"target + {r['n']}: {fmt_ns(r['rb_spread'][0])} - {fmt_ns(r['rb_spread'][1])}" for r in rows) +
          ".", ""]
    L += ["", "## The safety envelope", "",
          "Instructions per step of `rb_envelope_command` + `rb_envelope_output` (callgrind), each step's outputs "
          "run through the motion chain as on the board (tests/target/motion_chain.c), the robot's motion "
          "carried from one environment to the next; against the inference step above.", "",
          "| case | envelope instr | of the inference step | near obstacles / step | steps limited |",
          "|---|---:|---:|---:|---:|"]
    for r in rows:
        L.append(f"| target + {r['n']} | {r['env_ir']:,.0f} | {100.0 * r['env_ir'] / r['rb_ir']:.1f} % | "
                 f"{r['env_near']:.2f} | {100.0 * r['env_limited']:.1f} % |")
    L += ["", "Goal: at most 15 % more instructions per step at target + 50: "
          f"{100.0 * r50_env(rows):.1f} % ({'met' if r50_env(rows) <= 0.15 else 'NOT met'}).", ""]
    L += ["", "Goals: Robutt <= 300 ns at target + 9 and <= 500 ns at target + 50; fuzzylite (centroid 100) "
          ">= 100x slower in every case.", ""]
    r9 = next(r for r in rows if r["n"] == 9)
    r50 = next(r for r in rows if r["n"] == 50)
    L.append(f"- target + 9: {fmt_ns(r9['rb_ns'])} ns ({'met' if r9['rb_ns'] <= 300 else 'NOT met'}); "
             f"target + 50: {fmt_ns(r50['rb_ns'])} ns ({'met' if r50['rb_ns'] <= 500 else 'NOT met'}); "
             f"ratio >= 100x: {'met' if all(r['fl100'] / r['rb_ns'] >= 100 for r in rows) else 'NOT met'} "
             f"(lowest {min(r['fl100'] / r['rb_ns'] for r in rows):,.0f}x).")
    L += ["", "## Agreement with fuzzylite (flat variant, worst |difference| in % of each output's range)", "",
          "| case | " + " | ".join(f"{o} c{EXACT}" for o in outs) + " | " +
          " | ".join(f"{o} c100" for o in outs) + " | " + " | ".join(f"{o} c{CHEAP}" for o in outs) + " | counts |",
          "|---|" + "---:|" * (3 * len(outs)) + "---|"]
    for r in rows:
        a = r["agree"]
        L.append(f"| target + {r['n']} | " + " | ".join(f"{a[EXACT][o]:.3f}" for o in outs) + " | " +
                 " | ".join(f"{a[100][o]:.3f}" for o in outs) + " | " +
                 " | ".join(f"{a[CHEAP][o]:.3f}" for o in outs) + f" | {a[EXACT]['_counts']} |")
    worst = max(r["agree"][EXACT][o] for r in rows for o in outs)
    L += ["", f"Goal: within 0.5 % of each range at resolution {EXACT}: worst {worst:.3f} % "
          f"({'met' if worst <= 0.5 else 'NOT met'}). Skipped: outputs both engines default, decisions within "
          "1/4096 of min_activation, and phy where the active sets span half a turn (fuzzylite cannot wrap).", "",
          "## Scaling (synthetic bases, target + 9 obstacles)", "",
          "| rules | thresholds | rules evaluated / step | ns / step | instr / step | ns / rule evaluated |",
          "|---:|---|---:|---:|---:|---:|"]
    for s in scale:
        L.append(f"| {s['rules']:,} | {'on' if s['thr'] else 'off (0)'} | {s['evaluated']:.1f} | {fmt_ns(s['ns'])} | "
                 f"{s['ir']:,.0f} | {s['ns'] / max(s['evaluated'], 1):.2f} |")
    L += ["", "Behaviour i of 8 triggers on 'target in sector i' (threshold 0.5), so thresholds let one or two "
          "behaviours of eight run; with thresholds 0 all of them run (bench/synth_kb.py).", "",
          "## Generator compile time", "", "| base | pipeline (ms) | `robutt-gen build --report` wall (ms) |",
          "|---|---:|---:|"]
    for name, ms, wall in comp:
        L.append(f"| {name} | {ms:.1f} | {wall:.0f} |")
    L += ["", "## Size (`make size`)", ""]
    if size_txt:
        L += ["```", size_txt.strip(), "```"]
    else:
        L.append("build/firmware/robutt.map does not exist: run `make size` first for the firmware figures.")
    L += ["", f"Bench run time: {time.monotonic() - t_start:.0f} s."]
    text = "\n".join(L) + "\n"
    (O / "report.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
