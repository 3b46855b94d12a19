"""Variants of the engine test bases and a hash of the engine's outputs on
them: the check that a change of the runtime or of its tables changes no
bit of any output (tests/engine/test_bit_exact.py).

Six variants of each base: the base whole, flattened (every behaviour on,
no trigger, weight 1), each of its two behaviours alone, blended by the
second desirability form (clip), and every output defuzzified by height. Each variant runs STEPS stateful
steps of random environments (0 to 50 obstacles, one in ten without a
target) through engine_cli built with the rule trace; the hash covers
every status, output, output status, activation, behaviour state, rule
count and rule strength.

    .venv/bin/python tests/engine/variants.py [BASE ...]   prints the hashes
"""
from __future__ import annotations

import hashlib
import random
import shutil
import sys
import tempfile
from pathlib import Path

from lxml import etree

sys.path.insert(0, str(Path(__file__).resolve().parent))
import enginelib as L  # noqa: E402

STEPS = 20000
KINDS = ("whole", "flat", "beh0", "beh1", "clip", "height")
PARSER = etree.XMLParser(resolve_entities=False, no_network=True)


def _edit_rules(kb_dir: Path, kind: str) -> None:
    path = kb_dir / "rules.xml"
    doc = etree.parse(str(path), PARSER)
    behs = doc.getroot().findall("behaviour")
    if kind == "flat":
        for b in behs:
            b.set("weight", "1")
            for t in b.findall("trigger"):
                b.remove(t)
    else:
        keep = int(kind[-1])
        for i, b in enumerate(behs):
            if i != keep:
                b.getparent().remove(b)
    doc.write(str(path), xml_declaration=True, encoding="utf-8")


def variant(base: Path, kind: str, dest: Path) -> Path:
    """Base `base` edited into variant `kind` (KINDS), in dest."""
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(base, dest)
    if kind in ("flat", "beh0", "beh1"):
        _edit_rules(dest, kind)
    elif kind == "clip":
        rules = dest / "rules.xml"
        rules.write_text(rules.read_text().replace('desirability="scale"', 'desirability="clip"'))
    elif kind == "height":
        kb_xml = dest / "kb.xml"
        kb_xml.write_text(kb_xml.read_text().replace('defuzzifier="centroid"', 'defuzzifier="height"'))
    return dest


def environments(kb, steps: int = STEPS, seed: int = 20261217) -> list[str]:
    rng = random.Random(seed)
    return [L.env_line(L.random_env(rng, kb, rng.randint(0, 50), target=(i % 10 != 9)), kb) for i in range(steps)]


def variant_hash(base: Path, kind: str, work: Path, steps: int = STEPS) -> str:
    kb_dir = variant(base, kind, work / "kb")
    kb = L.load(kb_dir)
    exe = L.build_driver(kb_dir, work / "build", trace=True)
    out = L.run_driver(exe, environments(kb, steps), stateful=True)
    assert len(out) == steps
    return hashlib.sha256("\n".join(out).encode()).hexdigest()[:16]


BASES = {
    "marmot": L.ROOT / "knowledge" / "marmot",
    "marmot_paper": L.ROOT / "knowledge" / "marmot_paper",
    "product": L.ROOT / "tests" / "engine" / "bases" / "product",
    "lukasiewicz": L.ROOT / "tests" / "engine" / "bases" / "lukasiewicz",
    "stages": L.ROOT / "tests" / "engine" / "bases" / "stages",
    "wide": L.ROOT / "tests" / "engine" / "bases" / "wide",
}


def main(argv: list[str]) -> int:
    names = argv or list(BASES)
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            for kind in KINDS:
                h = variant_hash(BASES[name], kind, Path(tmp) / f"{name}-{kind}")
                print(f'    ("{name}", "{kind}"): "{h}",', flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
