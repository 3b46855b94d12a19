"""The generated C compiles cleanly with the project's flags, for the host
(gcc, then linked and run, also under ASan/UBSan) and for the Cortex-M4
(arm-none-eabi-gcc), together with the inference runtime."""
from __future__ import annotations

import shutil
import subprocess

import pytest

from genlib import HERE, MARMOT, PAPER, ROOT, SMALL, robutt_gen, synthetic_base
from robutt_gen import FORMAT_VERSION

WARN = ["-std=c11", "-Wall", "-Wextra", "-Wconversion", "-Wshadow", "-Werror", "-pedantic"]
ARM = ["-mcpu=cortex-m4", "-mthumb", "-Os", "-ffunction-sections", "-fdata-sections"]
SANITIZE = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g"]
RUNTIME = [ROOT / "firmware" / "src" / n for n in ("rb_engine.c", "rb_fuzzify.c", "rb_program.c", "rb_defuzz.c")]
# every output of these bases defaults to 0 (the stop): Q4 0
BASES = {"small": (SMALL, 3), "marmot": (MARMOT, 3), "paper": (PAPER, 3)}


def _generate(kb, tmp_path):
    gen = tmp_path / "gen"
    res = robutt_gen("build", kb, "-o", gen)
    assert res.returncode == 0, res.stderr
    return gen


def _includes(gen):
    return [f"-I{ROOT / 'firmware' / 'include'}", f"-I{ROOT / 'firmware' / 'src'}", f"-I{gen}"]


def _run(cmd):
    res = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    assert res.returncode == 0, " ".join(map(str, cmd)) + "\n" + res.stderr
    return res


@pytest.fixture(params=sorted(BASES) + ["synthetic_2000"])
def generated(request, tmp_path):
    if request.param == "synthetic_2000":
        kb, n_out = synthetic_base(tmp_path, 2000), 3
    else:
        kb, n_out = BASES[request.param]
    return _generate(kb, tmp_path), n_out


@pytest.mark.parametrize("sanitize", [False, True], ids=["plain", "asan_ubsan"])
def test_host_gcc_compiles_links_and_runs(generated, sanitize, tmp_path):
    gen, n_out = generated
    exe = tmp_path / "kb_smoke"
    srcs = RUNTIME + sorted(gen.glob("*.c")) + [HERE / "c" / "kb_smoke.c"]
    _run(["gcc", *WARN, "-O2", *(SANITIZE if sanitize else []), *_includes(gen), *srcs, "-o", exe])
    assert _run([exe, *["0"] * n_out]).stdout == "ok\n"
    # and the check can fail: a wrong default is noticed
    bad = subprocess.run([str(exe), "16", *["0"] * (n_out - 1)], capture_output=True, text=True)
    assert bad.returncode == 1 and "want default 16" in bad.stdout


@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None,
                    reason="arm-none-eabi-gcc missing: `make deps` installs gcc-arm-none-eabi")
def test_arm_cortex_m4_compiles_with_tables_in_flash(generated, tmp_path):
    gen, _ = generated
    for src in RUNTIME + sorted(gen.glob("*.c")):
        obj = tmp_path / (src.stem + ".o")
        _run(["arm-none-eabi-gcc", *WARN, *ARM, *_includes(gen), "-c", src, "-o", obj])
    # every generated table is const: nothing in RAM, everything in .rodata
    sections = _run(["arm-none-eabi-size", "-A", tmp_path / "robutt_kb.o"]).stdout
    sizes = {}
    for line in sections.splitlines():
        f = line.split()
        if len(f) >= 2 and f[0].startswith(".") and f[1].isdigit():
            name = f[0].split(".")[1]
            sizes[name] = sizes.get(name, 0) + int(f[1])
    assert sizes.get("data", 0) == 0 and sizes.get("bss", 0) == 0, sections
    assert sizes.get("rodata", 0) > 1000, sections


def test_format_mismatch_stops_the_build(tmp_path):
    """The runtime refuses tables of another format with #error."""
    gen = _generate(SMALL, tmp_path)
    h = gen / "robutt_kb.h"
    text = h.read_text()
    line = f"#define RB_KB_GEN_FORMAT {FORMAT_VERSION}\n"
    assert text.count(line) == 1
    h.write_text(text.replace(line, "#define RB_KB_GEN_FORMAT 99\n"))
    res = subprocess.run(["gcc", *WARN, *_includes(gen), "-c", str(RUNTIME[0]), "-o", str(tmp_path / "e.o")],
                         capture_output=True, text=True)
    assert res.returncode != 0
    assert "robutt_kb.h was generated for another table format" in res.stderr
