"""robutt-gen describe: the knowledge base as the workbench page sees it.

The page (host_sim/workbench/, docs/workbench.md) draws the input and output
sets, names the behaviours and shows every fired rule with its own XML text
and its rules.xml line. robutt-sim embeds this description in each page it
writes, so it is compiled into the binary as a generated header next to
robutt_kb.h, carrying the same fingerprint (robutt-sim checks that they
agree before it writes a page).

The JSON is deterministic byte for byte: keys in a fixed order, numbers
through repr of floats, no paths but the files' base names. Every '<' is
written \\u003c, so the text can sit inside a <script> element as it is.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from lxml import etree

from . import FORMAT_VERSION
from .diag import Diagnostics, KbError

DESC_FORMAT = 1


def _num(v: float):
    """Whole numbers as ints (so 250.0 prints as 250), others as floats."""
    return int(v) if float(v).is_integer() else float(v)


def _sets(var):
    return [{"name": s.name, "type": s.kind, "points": [_num(p) for p in s.pts]} for s in var.sets]


def _xml_text(el) -> str:
    """An element's own XML text, re-indented from its first line."""
    text = etree.tostring(el, encoding="unicode", with_tail=False)
    lines = text.split("\n")
    # the continuation lines carry the file's indentation: strip the common part
    rest = [ln for ln in lines[1:] if ln.strip()]
    cut = min((len(ln) - len(ln.lstrip(" ")) for ln in rest), default=0)
    base = max(0, cut - 2) if len(lines) > 1 else 0
    return "\n".join([lines[0]] + [ln[base:] for ln in lines[1:]])


def _rules_root(kb):
    """The rules file's tree and display name, as the model read them."""
    name = [d for d, _ in kb.files if d.endswith(".xml")][-1]
    root = dict(kb.files)[name]
    return root, name.replace("\\", "/").rsplit("/", 1)[-1]


def describe(kb, fp: str) -> dict:
    root, rules_file = _rules_root(kb)
    by_line = {}
    for el in root.iter("rule", "behaviour"):
        by_line[(el.tag, el.sourceline)] = el
    rules, behaviours = [], []
    for bi, b in enumerate(kb.behaviours):
        bel = by_line.get(("behaviour", b.loc.line))
        trig = bel.find("trigger") if bel is not None else None
        behaviours.append({
            "name": b.name, "weight": _num(b.weight), "threshold": _num(b.threshold),
            "hysteresis": _num(b.hysteresis), "first_rule": len(rules), "n_rules": len(b.rules),
            "line": b.loc.line, "trigger_xml": _xml_text(trig) if trig is not None else None,
        })
        for r in b.rules:
            rel = by_line.get(("rule", r.loc.line))
            rules.append({
                "behaviour": bi, "line": r.loc.line,
                "consequents": [[o, s] for (o, s, _l) in r.cons],
                "xml": _xml_text(rel) if rel is not None else "",
            })
    return {
        "desc_format": DESC_FORMAT,
        "name": kb.name,
        "fingerprint": fp,
        "table_format": FORMAT_VERSION,
        "classes": list(kb.classes),
        "tnorm": kb.tnorm, "tconorm": kb.tconorm,
        "desirability": kb.desirability, "arbitration": kb.arbitration,
        "min_activation": _num(kb.min_activation),
        "rules_file": rules_file,
        "inputs": [{"name": v.name, "source": v.source, "min": _num(v.lo), "max": _num(v.hi), "unit": v.unit,
                    "circular": v.circular, "sets": _sets(v)} for v in kb.inputs],
        "outputs": [{"name": v.name, "role": v.role, "min": _num(v.lo), "max": _num(v.hi), "unit": v.unit,
                     "circular": v.circular, "default": _num(v.default), "defuzzifier": v.defuzz,
                     "sets": _sets(v)} for v in kb.outputs],
        "behaviours": behaviours,
        "rules": rules,
    }


def to_json(desc: dict) -> str:
    text = json.dumps(desc, ensure_ascii=True, separators=(",", ":"))
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def render_header(desc: dict, render) -> str:
    data = to_json(desc).encode("ascii")
    # a char array, not a string literal: ISO C caps literals at 4095 chars
    rows = [",".join(str(b) for b in data[i:i + 32]) for i in range(0, len(data), 32)]
    return render("kb_desc.h.j2", filename="robutt_kb_desc.h", guard="ROBUTT_KB_DESC_H",
                  desc_format=DESC_FORMAT, rows=rows, n_bytes=len(data))


def _cmd(args) -> int:
    from . import pipeline, render as render_mod, writer
    diags = Diagnostics()
    try:
        kb, _robot, fp = pipeline.load(Path(args.kb), diags)
    except KbError as e:
        for d in sorted(diags.items):
            print(d, file=sys.stderr)
        n = len(e.diags)
        print(f"robutt-gen: {n} error{'s' if n != 1 else ''}; nothing written", file=sys.stderr)
        return 2
    desc = describe(kb, fp)
    out = Path(args.output)
    if out.suffix == ".h":
        rnd = render_mod.make_renderer(dict(kb_name=kb.name, fingerprint=fp, format_version=FORMAT_VERSION))
        text = render_header(desc, rnd)
    else:
        text = to_json(desc) + "\n"
    writer.write_all(out.parent if str(out.parent) else Path("."), {out.name: text})
    return 0


def setup(parser) -> None:
    parser.add_argument("kb", metavar="KB_DIR")
    parser.add_argument("-o", "--output", metavar="FILE", required=True,
                        help="FILE.h: a C header for robutt-sim; anything else: the JSON itself")
    parser.set_defaults(fn=_cmd)


def register_cli(register) -> None:
    register("describe", "the KB's sets, behaviours and rules (with their XML) for the workbench page", setup)
