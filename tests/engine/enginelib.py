"""Helpers for the engine tests: generate tables for a knowledge base, build
the C driver (engine_cli.c) against them, and run environments through it."""
from __future__ import annotations

import random
import subprocess
from pathlib import Path

from robutt_gen import pipeline, reference
from robutt_gen.diag import Diagnostics
from robutt_gen.fixed import q4

ROOT = Path(__file__).resolve().parents[2]
CFLAGS = ["-std=c11", "-O2", "-Wall", "-Wextra", "-Wconversion", "-Wshadow", "-Werror", "-pedantic"]
SANITIZE = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g"]


def load(kb_dir):
    d = Diagnostics()
    kb, robot, fp = pipeline.load(Path(kb_dir), d)
    return kb


def build_driver(kb_dir, out_dir: Path, sanitize=False, trace=False, defines=()) -> Path:
    """Tables for kb_dir and engine_cli built against them in out_dir;
    defines: more -D options (rb_config.h knobs)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    gen = out_dir / "gen"
    pipeline.build(Path(kb_dir), gen, Diagnostics())
    exe = out_dir / ("engine_cli_asan" if sanitize else "engine_cli")
    srcs = sorted(str(p) for p in (ROOT / "firmware" / "src").glob("rb_engine*.c")) + \
        [str(ROOT / "firmware" / "src" / n) for n in ("rb_fuzzify.c", "rb_program.c", "rb_defuzz.c", "rb_kb_image.c")]
    srcs = sorted(set(srcs))
    cmd = ["gcc", *CFLAGS, *(SANITIZE if sanitize else []), f"-DRB_CFG_TRACE={1 if trace else 0}",
           *(f"-D{d}" for d in defines),
           f"-I{ROOT / 'firmware' / 'include'}", f"-I{gen}", *srcs, str(gen / "robutt_kb.c"),
           str(ROOT / "tests" / "engine" / "engine_cli.c"), "-o", str(exe)]
    subprocess.run(cmd, check=True)
    return exe


def env_line(objs, kb):
    cls = {c: i for i, c in enumerate(kb.classes)}
    parts = [str(len(objs))]
    for o in objs:
        parts += [str(cls[o.cls]), str(q4(o.distance)), str(q4(o.heading)), str(q4(o.radius))]
    return " ".join(parts)


def run_driver(exe, lines, stateful=False):
    args = [str(exe)] + (["--stateful"] if stateful else [])
    res = subprocess.run(args, input="\n".join(lines) + "\n", capture_output=True, text=True, check=True)
    return res.stdout.splitlines()


def parse_line(line, kb):
    f = line.split()
    n_o, n_b = len(kb.outputs), len(kb.behaviours)
    st = int(f[0])
    vals = [int(x) / 16.0 for x in f[1:1 + n_o]]
    ost = [int(x) for x in f[1 + n_o:1 + 2 * n_o]]
    act = [int(x) / 32768.0 for x in f[1 + 2 * n_o:1 + 2 * n_o + n_b]]
    active = [int(x) for x in f[1 + 2 * n_o + n_b:1 + 2 * n_o + 2 * n_b]]
    rules = int(f[1 + 2 * n_o + 2 * n_b])
    return st, vals, ost, act, active, rules


def random_env(rng: random.Random, kb, n_obstacles, target=True):
    """A target anywhere within 4 m, and obstacles spread around the robot;
    in a base with a third class (tests/engine/bases/wide), every other of
    them is of that class."""
    objs = []
    if target:
        objs.append(reference.Obj("target", rng.uniform(0, 4500), rng.uniform(0, 360), 5.0))
    third = kb.classes[2] if len(kb.classes) > 2 else None
    for i in range(n_obstacles):
        objs.append(reference.Obj(third if third and i % 2 else "obstacle", rng.uniform(0, 3000),
                                  rng.uniform(-180, 540), rng.uniform(0, 300)))
    return objs


def circ_diff(a, b, turn=360.0):
    d = (a - b) % turn
    return min(d, turn - d)
