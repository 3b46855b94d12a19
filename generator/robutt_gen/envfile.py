"""Environment snapshots in the paper's Table I format, for `robutt-gen eval`.

<object>
  <target><name>T1</name><distance>350.5</distance><heading>0</heading><radius>5</radius></target>
  <obstacle>...</obstacle>
</object>
"""
from __future__ import annotations

from pathlib import Path

from . import xmlio
from .diag import Diagnostics, suggest
from .reference import Obj

FIELDS = ("distance", "heading", "radius")


def read_env(path: Path, classes, diags: Diagnostics, max_objects: int):
    disp = str(path)
    root = xmlio.parse(Path(path), diags, disp)
    if root is None:
        return None
    if root.tag != "object":
        diags.error(disp, root.sourceline, f"root element is <{root.tag}>; an environment file has <object>")
        return None
    objs = []
    for el in root:
        line = el.sourceline
        if el.tag not in classes:
            diags.error(disp, line, f"unknown object class <{el.tag}>" + suggest(el.tag, classes))
            continue
        vals = {}
        name = ""
        for f in el:
            if f.tag == "name":
                name = (f.text or "").strip()
                continue
            if f.tag not in FIELDS:
                diags.error(disp, f.sourceline, f"unknown element <{f.tag}> in <{el.tag}> (it takes name, distance, heading, radius)")
                continue
            v = xmlio.number(f.text, diags, disp, f.sourceline, f"<{f.tag}>")
            if v is not None:
                vals[f.tag] = v
        missing = [k for k in ("distance", "heading") if k not in vals]
        if missing:
            diags.error(disp, line, f"<{el.tag}> lacks <{missing[0]}>")
            continue
        objs.append(Obj(el.tag, vals["distance"], vals["heading"], vals.get("radius", 0.0), name))
    if len(objs) > max_objects:
        diags.error(disp, root.sourceline, f"{len(objs)} objects; the knowledge base allows {max_objects}")
    return objs
