"""Run the real tools on every bad-input corpus and gather the error
messages they print (tests/errors/test_catalogue.py; also runnable by hand:
`python tests/errors/collect.py` lists them).

Corpora: tests/generator/broken/* (robutt-gen build), the bases that
variants.py makes from good ones (robutt-gen check), tests/host_sim/corpus/env/*
and tests/errors/cases/env/* (robutt-sim replay), tests/host_sim/corpus/scenario/*
and tests/errors/cases/scenario/* (robutt-sim run), tests/errors/cases/canlog/*
(robutt-sim replay --can-in), the command lines of tests/errors/cases/cli.txt,
robutt_gen.outread on tests/errors/cases/outputs/*, and knowledge images
broken one way each (robutt-sim --kb, made at run time).

A message is the text after `file:line: error: ` (or `file: error: `).
"""
from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import variants  # noqa: E402
PY = sys.executable
DIAG = re.compile(r"^(?P<file>[^\s:][^:]*?)(?::(?P<line>\d+))?: error: (?P<msg>.*)$")
TABLE1 = ROOT / "tests" / "host_sim" / "replay" / "table1.xml"
RUN = "run"
RUN_REPORTERS = {"canopen"}  # a "file" that is a run's reporter, not an input


@dataclass(frozen=True)
class Produced:
    area: str       # knowledge, environment, scenario, canlog, cli, workbench, run
    source: str     # the case that produced it
    file: str
    line: int
    message: str
    exit: int


def sim_path() -> Path:
    p = Path(os.environ.get("ROBUTT_SIM", ROOT / "build" / "host" / "robutt-sim"))
    return p if p.is_absolute() else ROOT / p


def run(args, timeout=120):
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1", UBSAN_OPTIONS="halt_on_error=1")
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, cwd=ROOT, env=env,
                          timeout=timeout)


CRASH = ("Traceback (most recent call last)", "AddressSanitizer", "runtime error:", "LeakSanitizer")


def parse(area, source, r) -> list[Produced]:
    out = []
    if any(c in r.stderr for c in CRASH) or r.returncode < 0:
        out.append(Produced(area, source, "", 0, "<<crash>> " + r.stderr[-2000:], r.returncode))
    for line in r.stderr.splitlines():
        m = DIAG.match(line)
        if m:
            # the CANopen master's report (`canopen: error: the master stopped
            # the robot ...`) is about the run, not the input file: a bad
            # recording also ends in a stale stop, which the master reports
            where = RUN if m["file"] in RUN_REPORTERS else area
            out.append(Produced(where, source, m["file"], int(m["line"] or 0), m["msg"], r.returncode))
    return out


def knowledge(tmp: Path) -> list[Produced]:
    out = []
    for d in sorted((ROOT / "tests" / "generator" / "broken").iterdir()):
        if d.is_dir():
            r = run([PY, "-m", "robutt_gen", "build", d, "-o", tmp / "gen"])
            out += parse("knowledge", str(d.relative_to(ROOT)), r)
    for name, base, edits in variants.CASES:
        r = run([PY, "-m", "robutt_gen", "check", variants.make(tmp, name, base, edits)])
        out += parse("knowledge", f"variants.py:{name}", r)
    return out


OBJ = "<obstacle><distance>900</distance><heading>{h}</heading><radius>10</radius></obstacle>"


def generated(tmp: Path) -> tuple[list[Path], list[Path]]:
    """Cases past a size bound, written at run time (too big to commit)."""
    env = tmp / "env_65_objects.xml"
    env.write_text("<object>\n" + "\n".join(OBJ.format(h=i) for i in range(65)) + "\n</object>\n")
    wp = tmp / "scenario_65_waypoints.xml"
    wp.write_text('<scenario name="wp">\n<robot x="0" y="0" radius="100"/>\n<target x="0" y="5000" radius="5"/>\n'
                  '<obstacle x="1000" y="0" radius="10">\n'
                  + "\n".join(f'<waypoint t="{i + 1}" x="1000" y="{i}"/>' for i in range(65))
                  + "\n</obstacle>\n</scenario>\n")
    big = tmp / "scenario_17_MiB.xml"
    big.write_text('<scenario name="big">' + " " * (17 << 20) + "</scenario>\n")
    sc = tmp / "scenario_65_objects.xml"
    sc.write_text('<scenario name="many">\n<robot x="0" y="0" radius="100"/>\n'
                  '<target x="0" y="5000" radius="5"/>\n'
                  + "\n".join(f'<obstacle x="{1000 + 300 * i}" y="0" radius="10"/>' for i in range(64))
                  + "\n</scenario>\n")
    return [env], [sc, wp, big]


def environment(extra=()) -> list[Produced]:
    out = []
    for f in sorted((ROOT / "tests" / "host_sim" / "corpus" / "env").glob("*.xml")) + \
            sorted((HERE / "cases" / "env").glob("*.xml")) + list(extra):
        r = run([sim_path(), "replay", f, "--out", "-"])
        out += parse("environment", str(f), r)
    return out


def scenario(extra=()) -> list[Produced]:
    out = []
    for f in sorted((ROOT / "tests" / "host_sim" / "corpus" / "scenario").glob("*.xml")) + \
            sorted((HERE / "cases" / "scenario").glob("*.xml")) + list(extra):
        r = run([sim_path(), "run", f, "--quiet"])
        out += parse("scenario", str(f), r)
    return out


def canlog() -> list[Produced]:
    out = []
    for f in sorted((HERE / "cases" / "canlog").glob("*.log")):
        r = run([sim_path(), "replay", TABLE1, "--out", "-", "--can-in", f])
        out += parse("canlog", str(f.relative_to(ROOT)), r)
    return out


def cli() -> list[Produced]:
    """tests/errors/cases/cli.txt: one command line a line (robutt-gen,
    robutt-sim or robutt-sweep, run from the repo root); # comments."""
    out = []
    lines = (HERE / "cases" / "cli.txt").read_text().splitlines()
    # too long to write out: one input more than robutt-sim's 4096
    lines.append("robutt-sim replay" + " tests/host_sim/replay/table1.xml" * 4097)
    for line in lines:
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        args = shlex.split(line)
        tool = {"robutt-gen": [PY, "-m", "robutt_gen"], "robutt-sweep": [PY, "-m", "robutt_sweep.cli"]}.get(
            args[0], [sim_path()])
        r = run(tool + args[1:])
        out += parse("cli", line, r)
        # argparse: `robutt-gen SUB: error: ...` has no file; keep it too
        for l2 in r.stderr.splitlines():
            m = re.match(r"^(robutt-gen(?: \w+)?): error: (.*)$", l2)
            if m and not DIAG.match(l2):
                out.append(Produced("cli", line, m[1], 0, m[2], r.returncode))
    return out


def workbench(tmp: Path) -> list[Produced]:
    """The workbench's build tool on bad pages, and robutt-sim serve where it
    cannot start: its port taken, no temporary folder, its binary gone
    when a rebuild restarts it."""
    import http.client
    import shutil
    import socket
    out = []
    tool = ROOT / "host_sim" / "tools" / "embed_workbench.py"
    pages = {"no-run.html": "<p>@@CSS a.css@@</p>", "two-runs.html": "@@RUN@@ @@RUN@@",
             "bad-js.html": "@@JS b.js@@ @@RUN@@", "missing.html": "@@CSS none.css@@ @@RUN@@"}
    (tmp / "a.css").write_text("p {}\n")
    (tmp / "b.js").write_text("var s = '</script>';\n")
    for name, text in pages.items():
        (tmp / name).write_text(text)
        r = run([PY, tool, tmp / name, "-o", tmp / "assets.h"])
        out += parse("workbench", name, r)
    scen = ROOT / "tests" / "host_sim" / "golden" / "short.xml"
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        r = run([sim_path(), "serve", scen, "--port", busy.getsockname()[1]])
        out += parse("workbench", "serve on a port in use", r)
    env = dict(os.environ, TMPDIR=str(tmp / "no-such-dir"))
    r = subprocess.run([str(sim_path()), "serve", str(scen), "--port", "1025"], capture_output=True, text=True,
                       cwd=ROOT, env=env, timeout=60)
    out += parse("workbench", "serve without a temporary folder", r)
    # restart after a rebuild ("make" that does nothing) with the binary gone
    exe = tmp / "robutt-sim-copy"
    shutil.copy(sim_path(), exe)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = dict(os.environ, ROBUTT_MAKE="true", ROBUTT_GEN=str(Path(PY).parent / "robutt-gen"))
    p = subprocess.Popen([str(exe), "serve", str(scen), "--port", str(port)], cwd=ROOT, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    p.stdout.readline()
    exe.unlink()
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    c.request("POST", "/api/rebuild", body="{}")
    c.getresponse().read()
    c.close()
    try:
        _, err = p.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        p.kill()
        _, err = p.communicate()
    out += parse("workbench", "serve restart with its binary gone",
                 subprocess.CompletedProcess(p.args, p.returncode, "", err))
    return out


def outputs() -> list[Produced]:
    """robutt_gen.outread on files that are not step outputs
    (tests/errors/cases/outputs/): a library, so in this process; the
    message is the OutputReadError's text."""
    sys.path.insert(0, str(ROOT / "generator"))
    from robutt_gen import outread
    out = []
    for f in sorted((HERE / "cases" / "outputs").iterdir()):
        rel = str(f.relative_to(ROOT))
        try:
            outread.read(rel)
        except outread.OutputReadError as exc:
            err = str(exc)
        else:
            err = ""
        out += parse("outputs", rel, subprocess.CompletedProcess([], 2 if err else 0, "", err))
    return out


def _put32(b: bytearray, at: int, v: int) -> None:
    b[at:at + 4] = (v & 0xFFFFFFFF).to_bytes(4, "little")


def _recrc(b: bytearray) -> bytes:
    """The CRC made right again over [16, length), as a forger would, so
    that the field's own check is the one that refuses."""
    import zlib
    n = min(int.from_bytes(b[8:12], "little"), len(b))
    _put32(b, 12, zlib.crc32(bytes(b[16:max(n, 16)])))
    return bytes(b)


def _entry(img: bytes, sid: int) -> int:
    """The offset of section sid's table entry (docs/knowledge-image.md)."""
    for i in range(int.from_bytes(img[28:30], "little")):
        at = 96 + 16 * i
        if int.from_bytes(img[at:at + 2], "little") == sid:
            return at
    raise KeyError(sid)


def kbimages(tmp: Path) -> list[Produced]:
    """robutt-sim --kb on knowledge images broken one way each (one per
    rb_kb_bind refusal, made from MARMOT's own image at run time, so they
    follow the format), and on the ways --kb itself can fail."""
    import shutil
    marmot = ROOT / "knowledge" / "marmot_paper"  # the paper's MARMOT: not the compiled-in default
    good_path = tmp / "kb-good.rbk"
    subprocess.run([PY, "-m", "robutt_gen", "pack", marmot, "-o", good_path], check=True, capture_output=True)
    good = good_path.read_bytes()

    def edit(fn):
        b = bytearray(good)
        fn(b)
        return _recrc(b)

    cells = int.from_bytes(good[_entry(good, 24) + 4:_entry(good, 24) + 8], "little")
    images = {
        "align": edit(lambda b: _put32(b, _entry(good, 17) + 4, int.from_bytes(b[_entry(good, 17) + 4:_entry(good, 17) + 8], "little") + 4)),
        "truncated": good[:5000],
        "magic": b"RBKJ" + good[4:],
        "version": edit(lambda b: b.__setitem__(4, 2)),
        "length": edit(lambda b: _put32(b, 8, len(good) - 4)),
        "crc": good[:3000] + bytes([good[3000] ^ 0x55]) + good[3001:],
        "kb_format": edit(lambda b: _put32(b, 16, 99)),
        "sections": edit(lambda b: _put32(b, _entry(good, 17) + 12, 1)),
        "record": edit(lambda b: b.__setitem__(_entry(good, 17) + 2, 5)),
        "range": edit(lambda b: _put32(b, _entry(good, 34) + 4, len(good) + 8)),
        "count": edit(lambda b: _put32(b, _entry(good, 1) + 8, 2)),
        "names": edit(lambda b: b.__setitem__(64, 0)),
        "fingerprint": edit(lambda b: _put32(b, 24, 0x12345678)),
        "robot": edit(lambda b: (_put32(b, 24, 0x12345678), b.__setitem__(slice(32, 36), bytes.fromhex("12345678")))),
        "tables": edit(lambda b: b.__setitem__(cells, 0xEE)),
        "big": good + bytes(1 << 20),
    }
    out = []
    for name, data in images.items():
        f = tmp / f"kb-{name}.rbk"
        f.write_bytes(data)
        out += parse("kbimage", name, run([sim_path(), "replay", TABLE1, "--out", "-", "--kb", f]))
    # a base above one of robutt-sim's maxima: max_objects (the params
    # section's bytes 10..11) 255, above RB_CFG_MAX_OBJECTS (254)
    big = tmp / "kb-max-objects.rbk"
    params = int.from_bytes(good[_entry(good, 1) + 4:_entry(good, 1) + 8], "little")
    big.write_bytes(edit(lambda b: b.__setitem__(slice(params + 10, params + 12), bytes([255, 0]))))
    out += parse("kbimage", "max objects", run([sim_path(), "replay", TABLE1, "--out", "-", "--kb", big]))
    # a base of MARMOT's shape without a robot description
    norobot = tmp / "kb-norobot"
    shutil.copytree(marmot, norobot)
    kbxml = norobot / "kb.xml"
    kbxml.write_text(re.sub(r"\s*<robot [^>]*/>", "", kbxml.read_text()))
    (norobot / "robot.xml").unlink()
    out += parse("kbimage", "no robot", run([sim_path(), "replay", TABLE1, "--out", "-", "--kb", norobot]))
    broken = ROOT / "tests" / "generator" / "broken" / "undefined_set"
    out += parse("kbimage", "broken folder", run([sim_path(), "replay", TABLE1, "--out", "-", "--kb", broken]))
    env = dict(os.environ, TMPDIR=str(tmp / "no-such-tmp"))
    out += parse("kbimage", "no tmp", subprocess.run([str(sim_path()), "replay", str(TABLE1), "--out", "-", "--kb",
                                                       str(marmot)], capture_output=True, text=True, cwd=ROOT, env=env))
    env = dict(os.environ, ROBUTT_GEN=str(tmp / "no-such-robutt-gen"))
    out += parse("kbimage", "no generator", subprocess.run([str(sim_path()), "replay", str(TABLE1), "--out", "-", "--kb",
                                                             str(marmot)], capture_output=True, text=True, cwd=ROOT,
                                                            env=env))
    retuned = tmp / "kb-retuned"
    shutil.copytree(marmot, retuned)
    rules = retuned / "rules.xml"
    rules.write_text(rules.read_text().replace('weight="0.6"', 'weight="0.3"', 1))
    out += parse("kbimage", "html", run([sim_path(), "replay", TABLE1, "--out", "-", "--kb", retuned,
                                         "--html", tmp / "page.html"]))
    return out


def collect(tmp: Path) -> list[Produced]:
    env, sc = generated(tmp)
    return (knowledge(tmp) + environment(env) + scenario(sc) + canlog() + cli() + workbench(tmp) + outputs()
            + kbimages(tmp))


if __name__ == "__main__":
    import tempfile
    with tempfile.TemporaryDirectory() as t:
        for p in collect(Path(t)):
            print(f"{p.area}\t{p.exit}\t{p.message}")
