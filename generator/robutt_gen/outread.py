"""Read the step outputs of `robutt-sim run|replay --out` and of
`robutt-gen eval` from Python, as plain dicts (docs/output-format.md).

    from robutt_gen import outread
    steps = outread.read("out.xml")        # --out - > out.xml (one <outputs> document)
    steps = outread.read("out.jsonl")      # --out - --format jsonl > out.jsonl
    steps = outread.read("out/")           # --out out/ (step-NNNNNN.xml or .json files)
    steps = outread.parse_text(proc.stdout)

Every form gives the same dicts, the JSON Lines object of a step:
{"step", "t", "outputs": {name: value}, "status", "defaults", "reason",
"master", "wheels": [{"index", "node", "value"}], "behaviours": [{"name",
"activation", "active"}], "rules_evaluated", "envelope": {"object", "cut"}
or None, "fired": [{"rule", "at", "strength"(, "alpha")}] and, with
--explain, "cells": [{"class", "sets", "degree", "object", "name"}]. A
field the tool did not write (robutt-gen eval has no step, time or wheels)
is None or empty.

XML is read with entities off, no DTD and no network (as xmlio), step by
step, so that a long run's document is not held whole.
"""
from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Iterator

from lxml import etree

from .xmlio import _doctype_line

# the step's elements that are not outputs (outputs are named by the KB)
NOT_OUTPUTS = {"status", "default", "reason", "master", "wheels", "behaviour", "rules_evaluated", "envelope",
               "cells", "fired"}


class OutputReadError(ValueError):
    """A file that is not robutt-sim's or robutt-gen's output: `file:line: error: ...`."""


class _Report:
    """Reports as the generator's Diagnostics do (file, line, message),
    by raising: a reader has nothing to go on with."""

    @staticmethod
    def error(name: str, line, text: str):
        where = f"{name}:{line}" if line else name
        raise OutputReadError(f"{where}: error: {text}")


_R = _Report()


def _num(el, attr, conv, name):
    v = el.get(attr)
    try:
        return conv(v) if v is not None else None
    except ValueError:
        _R.error(name, el.sourceline, f"<{el.tag} {attr}=\"{v}\">: not a number")


def step_from_xml(el, name: str = "<output>") -> dict:
    """One <output> element as the JSON Lines object of its step."""
    if el.tag != "output":
        _R.error(name, el.sourceline, f"<{el.tag}> is not a step's <output>")
    d = {"step": _num(el, "step", int, name), "t": _num(el, "t", float, name), "outputs": {}, "status": None,
         "defaults": [], "reason": None, "master": None, "wheels": [], "behaviours": [], "rules_evaluated": None,
         "envelope": None, "fired": []}
    for c in el:
        if not isinstance(c.tag, str):
            continue  # a comment
        if c.tag not in NOT_OUTPUTS:
            try:
                d["outputs"][c.tag] = float(c.text)
            except (TypeError, ValueError):
                _R.error(name, c.sourceline, f"<{c.tag}>: '{c.text}' is not a number")
        elif c.tag in ("status", "reason", "master"):
            d[c.tag] = c.text or ""
        elif c.tag == "rules_evaluated":
            try:
                d["rules_evaluated"] = int(c.text)
            except (TypeError, ValueError):
                _R.error(name, c.sourceline, f"<{c.tag}>: '{c.text}' is not a whole number")
        elif c.tag == "default":
            d["defaults"].append(c.get("output"))
        elif c.tag == "wheels":
            for w in c:
                try:
                    value = int(w.text)
                except (TypeError, ValueError):
                    _R.error(name, w.sourceline, f"<{w.tag}>: '{w.text}' is not a whole number")
                d["wheels"].append({"index": _num(w, "index", int, name), "node": _num(w, "node", int, name),
                                    "value": value})
        elif c.tag == "behaviour":
            d["behaviours"].append({"name": c.get("name"), "activation": _num(c, "activation", float, name),
                                    "active": c.get("active") == "true"})
        elif c.tag == "envelope":
            d["envelope"] = {"object": c.get("object"), "cut": _num(c, "cut", float, name)}
        elif c.tag == "cells":
            d["cells"] = [{"class": x.get("class"), "sets": (x.get("sets") or "").split(),
                           "degree": _num(x, "degree", float, name), "object": _num(x, "object", int, name),
                           "name": x.get("name")} for x in c if isinstance(x.tag, str)]
        else:  # fired
            f = {"rule": _num(c, "rule", int, name), "at": c.get("at"), "strength": _num(c, "strength", float, name)}
            if c.get("alpha") is not None:
                f["alpha"] = _num(c, "alpha", float, name)
            d["fired"].append(f)
    return d


def _parser_args() -> dict:
    return dict(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=True, remove_comments=True)


def _iter_xml(data: bytes, name: str) -> Iterator[dict]:
    line = _doctype_line(data)
    if line:
        _R.error(name, line, "DOCTYPE is not allowed: step outputs never use DTDs or entities")
    try:
        depth, root = 0, None
        for event, el in etree.iterparse(io.BytesIO(data), events=("start", "end"), **_parser_args()):
            if event == "start":
                depth += 1
                if depth == 1:
                    root = el.tag
                    if root not in ("outputs", "output"):
                        _R.error(name, el.sourceline, f"root element is <{el.tag}>; an output has <outputs> or <output>")
                continue
            depth -= 1
            # a step: the root <output> of one file, or a child of <outputs>
            if (depth == 0 and root == "output") or (depth == 1 and root == "outputs"):
                yield step_from_xml(el, name)
                el.clear()
    except etree.XMLSyntaxError as exc:
        _R.error(name, exc.lineno, f"not well-formed XML: {exc.msg}")


def _iter_jsonl(text: str, name: str) -> Iterator[dict]:
    for i, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            d = json.loads(line)
        except json.JSONDecodeError as exc:
            _R.error(name, i, f"not a JSON object: {exc.msg}")
        if not isinstance(d, dict) or "outputs" not in d:
            _R.error(name, i, "not a step: a JSON Lines step is an object with \"outputs\"")
        yield d


def iter_text(data, name: str = "<text>") -> Iterator[dict]:
    """The steps in one text (str or bytes): XML or JSON Lines, told by its first character."""
    if isinstance(data, str):
        data = data.encode("utf-8")
    head = data.lstrip()[:1]
    if head == b"{":
        yield from _iter_jsonl(data.decode("utf-8"), name)
    elif head == b"<" or head == b"\xef":
        yield from _iter_xml(data, name)
    elif head:
        _R.error(name, 1, "neither XML nor JSON Lines")


def parse_text(data, name: str = "<text>") -> list[dict]:
    return list(iter_text(data, name))


def iter_steps(source) -> Iterator[dict]:
    """The steps of a file (one XML document, or JSON Lines) or of an --out
    folder (step-NNNNNN.xml or .json, in step order)."""
    p = Path(source)
    if p.is_dir():
        files = sorted(p.glob("step-*.xml")) + sorted(p.glob("step-*.json"))
        for f in sorted(files, key=lambda f: f.stem):
            yield from iter_text(f.read_bytes(), str(f))
        return
    try:
        data = p.read_bytes()
    except OSError as exc:
        _R.error(str(p), 0, f"cannot read file: {exc.strerror}")
    yield from iter_text(data, str(p))


def read(source) -> list[dict]:
    return list(iter_steps(source))
