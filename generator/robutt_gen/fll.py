"""Export a knowledge base in fuzzylite's FLL language (docs/fll-export.md).

FLL describes one Mamdani (or Takagi-Sugeno) engine: crisp inputs, rule
blocks with one conjunction / disjunction each, output variables with an
aggregation operator and a defuzzifier. Robutt's semantics map onto it as
follows, and what does not map is written into the file as `#` comments
that start with "NOT EXPRESSIBLE" (never approximated in silence):

  * object maps are flattened for a given environment: one input per object
    and variable (`obstacle3_distance`); a map cell becomes the OR over the
    class's objects of the AND of one object's terms;
  * NOT is pushed down to the terms with De Morgan (exact for the dual
    pairs min/max, product/probsum, lukasiewicz/bounded);
  * every rule naming the same output set is merged into ONE FLL rule whose
    antecedent is the OR of theirs (the behaviour's t-conorm: Robutt's
    per-set aggregation); implication Minimum (clipping); aggregation
    UnboundedSum, so the centroid is that of the SUM of the clipped sets,
    exactly as in rb_defuzz.c;
  * the height defuzzifier becomes Constant terms at the set centroids with
    WeightedAverage (Takagi-Sugeno): the activation-weighted mean of centres;
  * a circular output (phy) is written on a linear axis, every set placed
    whole with its centre inside one half-turn window; fuzzylite cannot wrap.

Machine-readable `# robutt-*` comment lines tell a driver (the cross-check
in tests/crosscheck/, the benchmark in bench/) how to feed each input.
"""
from __future__ import annotations

import sys
from pathlib import Path

from .diag import Diagnostics, KbError
from .model import KnowledgeBase, Op, Pred, operands
from .reference import centre, set_points

FL_TNORM = {"min": "Minimum", "product": "AlgebraicProduct", "lukasiewicz": "BoundedDifference"}
FL_TCONORM = {"max": "Maximum", "probsum": "AlgebraicSum", "bounded": "BoundedSum"}
DUAL = {("min", "max"), ("product", "probsum"), ("lukasiewicz", "bounded")}
SOURCE_FEED = {
    "clearance": "max(distance - radius, 0), clamped to the range",
    "distance": "centre distance, clamped to the range",
    "heading": "heading modulo 360, in [0, 360)",
    "radius": "radius, clamped to the range",
}


class ExportError(Exception):
    pass


def num(x: float) -> str:
    """Shortest text that reads back as the same double."""
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(float(x))


# ---- antecedent expressions ------------------------------------------------
# ("leaf", input, term, negated) | ("and", [..]) | ("or", [..]) | ("const", 0|1)

def _fold(node):
    """Constant folding that is exact for every t-norm / t-conorm:
    x AND 1 = x, x AND 0 = 0, x OR 0 = x, x OR 1 = 1."""
    kind = node[0]
    if kind in ("leaf", "const"):
        return node
    kids = [_fold(k) for k in node[1]]
    absorb, neutral = (0, 1) if kind == "and" else (1, 0)
    if any(k == ("const", absorb) for k in kids):
        return ("const", absorb)
    kids = [k for k in kids if k != ("const", neutral)]
    flat = []
    for k in kids:  # both operators are associative
        flat.extend(k[1] if k[0] == kind else [k])
    if not flat:
        return ("const", neutral)
    if len(flat) == 1:
        return flat[0]
    return (kind, flat)


def _negate(node):
    """1 - node, pushed to the leaves (De Morgan; the caller checked duality)."""
    kind = node[0]
    if kind == "const":
        return ("const", 1 - node[1])
    if kind == "leaf":
        return ("leaf", node[1], node[2], not node[3])
    return ("or" if kind == "and" else "and", [_negate(k) for k in node[1]])


def _render(node, top=True) -> str:
    kind = node[0]
    if kind == "leaf":
        return f"{node[1]} is {'not ' if node[3] else ''}{node[2]}"
    if kind == "const":
        raise ExportError("constant antecedent")  # folded away by the caller
    text = f" {kind} ".join(_render(k, False) for k in node[1])
    return text if top else f"({text})"


def _size(node) -> int:
    return 1 if node[0] in ("leaf", "const") else sum(_size(k) for k in node[1])


class _Lowerer:
    """AST -> expression for a given number of objects per class, following
    the grouping of compile.py / reference.py: inside an AND, predicates on
    the same class form one map cell (one object's degrees AND-ed, then
    OR-ed over the objects of the class)."""

    def __init__(self, kb: KnowledgeBase, counts: dict, beh):
        self.kb, self.counts, self.beh = kb, counts, beh
        self.dual = (beh.tnorm, beh.tconorm) in DUAL
        self.problems = []

    def name(self, cls, k, var):
        return f"{cls}{k + 1}_{var}"

    def cell(self, cls, preds):
        n = self.counts.get(cls, 0)
        if len(preds) > 1 and n > 0 and self.kb.tnorm != self.beh.tnorm:
            self.problems.append(f"a map cell ANDs with the KB t-norm '{self.kb.tnorm}' but the behaviour's "
                                 f"rules use '{self.beh.tnorm}'; one FLL rule block has one conjunction")
        if n > 1 and self.kb.tconorm != self.beh.tconorm:
            self.problems.append(f"a map cell ORs over objects with the KB t-conorm '{self.kb.tconorm}' but the "
                                 f"behaviour's rules use '{self.beh.tconorm}'; one FLL rule block has one disjunction")
        objs = []
        for k in range(n):
            objs.append(("and", [("leaf", self.name(cls, k, p.var), p.set, False) for p in preds]))
        return ("or", objs) if objs else ("const", 0)

    def lower(self, node):
        if isinstance(node, Pred):
            return self.cell(node.cls, [node])
        if node.kind == "not":
            inner = _fold(self.lower(node.children[0]))
            if inner[0] in ("and", "or") and not self.dual:
                self.problems.append(f"NOT over an AND/OR needs De Morgan, which is exact only for a dual pair; "
                                     f"'{self.beh.tnorm}'/'{self.beh.tconorm}' is not one")
            return _negate(inner)
        items = [self.cell(op[1], op[2]) if op[0] == "cell" else self.lower(op[1]) for op in operands(node)]
        return (node.kind, items)


# ---- the export ------------------------------------------------------------

def parse_objects(text: str, kb: KnowledgeBase) -> dict:
    counts = {c: 1 for c in kb.classes}
    if not text:
        return counts
    for part in text.split(","):
        name, sep, val = part.partition("=")
        name = name.strip()
        if not sep or name not in kb.classes or not val.strip().isdigit():
            raise ExportError(f"--objects: '{part}' is not CLASS=COUNT with CLASS one of {', '.join(kb.classes)}")
        counts[name] = int(val)
        if counts[name] > kb.max_objects:
            raise ExportError(f"--objects: {counts[name]} {name} objects; the knowledge base allows {kb.max_objects}")
    if sum(counts.values()) > kb.max_objects:
        raise ExportError(f"--objects: {sum(counts.values())} objects in all; the knowledge base allows {kb.max_objects}")
    return counts


def placed_sets(v, window):
    """A circular output's sets as whole trapezoids on a linear axis, each
    shifted by whole turns so that its centre lies in (window - P/2, window + P/2]."""
    P = v.hi - v.lo
    out = []
    for s in v.sets:
        a, b, c, d = set_points(v, s)
        cen = centre(a, b, c, d)
        k = 0
        while cen + k * P > window + P / 2:
            k -= 1
        while cen + k * P <= window - P / 2:
            k += 1
        out.append((s, tuple(p + k * P for p in (a, b, c, d)), cen + k * P))
    return out


def _term(name, s, pts, circular_input=False):
    a, b, c, d = pts
    if s.kind == "singleton":
        return f"term: {name} Rectangle {num(a)} {num(a)}"
    if s.kind == "untrapeze":
        # 1 - trapezoid: piecewise linear, so a Discrete term is exact
        xs = [(s.pts[0], 1.0), (s.pts[1], 0.0), (s.pts[2], 0.0), (s.pts[3], 1.0)]
        return f"term: {name} Discrete " + " ".join(f"{num(x)} {num(y)}" for x, y in xs)
    if b == c and a < b < d:
        return f"term: {name} Triangle {num(a)} {num(b)} {num(d)}"
    return f"term: {name} Trapezoid {num(a)} {num(b)} {num(c)} {num(d)}"


def export(kb: KnowledgeBase, behaviour: str | None = None, objects: str = "", resolution: int = 100,
           window: float | None = None, defuzzifier: str | None = None, compact: bool = False) -> str:
    """The FLL text. Raises ExportError when the KB (or the chosen part of
    it) cannot be written in FLL without changing its meaning."""
    counts = parse_objects(objects, kb)
    if behaviour is not None:
        behs = [b for b in kb.behaviours if b.name == behaviour]
        if not behs:
            raise ExportError(f"no behaviour '{behaviour}' (the knowledge base has "
                              f"{', '.join(b.name for b in kb.behaviours)})")
    else:
        behs = list(kb.behaviours)
    ops = {(b.tnorm, b.tconorm) for b in behs}
    if len(ops) > 1:
        raise ExportError("the behaviours use different operators; FLL merges one output set's rules into one "
                          "rule of one rule block: export them one at a time with --behaviour")
    tnorm, tconorm = ops.pop() if ops else (kb.tnorm, kb.tconorm)
    if len(behs) > 1 and (tnorm, tconorm) != (kb.tnorm, kb.tconorm):
        raise ExportError(f"behaviours blend with the KB's '{kb.tconorm}' but their rules use '{tconorm}': "
                          f"export them one at a time with --behaviour")

    L = []
    L.append(f"# FLL export of Robutt knowledge base '{kb.name}' by robutt-gen export-fll.")
    L.append("# Mapping and limits: docs/fll-export.md.")
    L.append("# Objects: " + ", ".join(f"{c}={counts[c]}" for c in kb.classes) +
             " (object maps flattened: one input per object and variable).")
    if behaviour is not None:
        L.append(f"# Behaviour '{behaviour}' alone, its trigger forced to 1 and its desirability to 1.")
    L.append("# NOT EXPRESSIBLE: triggering conditions, thresholds and hysteresis, and the blending of")
    L.append("#   behaviours by desirability (weight x trigger, " + kb.desirability + ", " + kb.arbitration +
             "); every exported behaviour")
    L.append("#   is taken as fully active with desirability 1.")
    L.append(f"# NOT EXPRESSIBLE: min_activation {num(kb.min_activation)}: Robutt gives an output its default")
    L.append("#   when its strongest set is below this; fuzzylite only when no set is active.")
    L.append("# NOT EXPRESSIBLE: when the direction output takes its default, Robutt gives the speed")
    L.append("#   output its default too (a robot never moves in a direction nobody chose).")
    L.append("# NOT EXPRESSIBLE: object maps over a variable number of objects; this file is for the counts above.")
    L.append("# NOT EXPRESSIBLE: derived inputs; the driver feeds each input as its robutt-input line says.")
    if compact:
        L.append("# NOT ROBUTT'S SEMANTICS (--compact): one FLL rule per Robutt rule and Maximum aggregation,")
        L.append("#   the usual Mamdani program; the centroid is that of the union, not of the sum of the")
        L.append("#   per-set aggregations. For comparing cost only.")
    if defuzzifier is not None and any(v.defuzz != defuzzifier for v in kb.outputs):
        L.append(f"# NOT ROBUTT'S SEMANTICS (--defuzzifier {defuzzifier}): the KB defuzzifies otherwise.")
    L.append(f"# robutt-kb {kb.name}")
    L.append(f"# robutt-min-activation {num(kb.min_activation)}")
    L.append(f"Engine: {kb.name}" + (f"_{behaviour}" if behaviour else ""))
    L.append(f"  description: Robutt KB {kb.name}, exported for fuzzylite 6")

    used = set()
    for b in behs:
        for r in b.rules:
            _collect_vars(r.ante, used)
    for ci, cls in enumerate(kb.classes):
        for k in range(counts[cls]):
            for v in kb.inputs:
                name = f"{cls}{k + 1}_{v.name}"
                L.append(f"# robutt-input {name} class={ci} object={k} source={v.source} "
                         f"min={num(v.lo)} max={num(v.hi)}")
                L.append(f"InputVariable: {name}")
                L.append(f"  description: {cls} #{k + 1}: {SOURCE_FEED[v.source]} ({v.unit or 'no unit'})")
                L.append("  enabled: true")
                L.append(f"  range: {num(v.lo)} {num(v.hi)}")
                L.append("  lock-range: false")
                for s in v.sets:
                    L.append("  " + _term(s.name, s, s.pts))

    for oi, v in enumerate(kb.outputs):
        defz = defuzzifier or v.defuzz
        L.append(f"# robutt-output {v.name} index={oi} circular={int(v.circular)} min={num(v.lo)} max={num(v.hi)} "
                 f"defuzzifier={defz}" + (f" window={num(_window(v, window))}" if v.circular else ""))
        if v.circular:
            w = _window(v, window)
            L.append(f"# NOT EXPRESSIBLE: '{v.name}' is circular in Robutt (sets unwrap around the mean direction).")
            L.append(f"#   Here every set is placed whole with its centre in ({num(w - (v.hi - v.lo) / 2)}, "
                     f"{num(w + (v.hi - v.lo) / 2)}]; the result")
            L.append(f"#   equals Robutt's (modulo {num(v.hi - v.lo)}) only while the active sets' centres span "
                     f"less than half a turn.")
            sets = placed_sets(v, w)
        else:
            sets = [(s, set_points(v, s), centre(*set_points(v, s))) for s in v.sets]
        L.append(f"OutputVariable: {v.name}")
        L.append(f"  description: {v.role or 'output'} ({v.unit or 'no unit'})")
        L.append("  enabled: true")
        if defz == "height":
            lo = min(cen for _s, _p, cen in sets)
            hi = max(cen for _s, _p, cen in sets)
            if not v.circular:
                lo, hi = min(lo, v.lo), max(hi, v.hi)
            L.append(f"  range: {num(lo)} {num(hi)}")
            L.append("  lock-range: false")
            L.append("  aggregation: none")
            L.append("  defuzzifier: WeightedAverage TakagiSugeno")
        else:
            lo = min(p[0] for _s, p, _c in sets)
            hi = max(p[3] for _s, p, _c in sets)
            if not v.circular:
                lo, hi = min(lo, v.lo), max(hi, v.hi)
            L.append(f"  range: {num(lo)} {num(hi)}")
            L.append("  lock-range: false")
            L.append(f"  aggregation: {'Maximum' if compact else 'UnboundedSum'}")
            L.append(f"  defuzzifier: Centroid {resolution}")
        L.append(f"  default: {num(v.default)}")
        L.append("  lock-previous: false")
        for s, pts, cen in sets:
            if defz == "height":
                L.append(f"  term: {s.name} Constant {num(cen)}")
            else:
                if s.kind == "singleton":
                    L.append(f"# NOT EXPRESSIBLE: singleton '{s.name}' has no area: it weighs 0 in a centroid, "
                             f"in Robutt and here alike")
                L.append("  " + _term(s.name, s if s.kind != "untrapeze" else _as_trap(s), pts))

    # ---- rules: one per output set, the OR of every rule naming it ------------
    problems = []
    merged = {}  # (output, set) -> [expression]
    for b in behs:
        low = _Lowerer(kb, counts, b)
        for r in b.rules:
            expr = _fold(low.lower(r.ante))
            for (o, s, _loc) in r.cons:
                merged.setdefault((o, s), []).append(expr)
        problems += [f"behaviour '{b.name}': {p}" for p in dict.fromkeys(low.problems)]
    if problems:
        raise ExportError("; ".join(problems))
    if compact:
        L.append("RuleBlock: rules")
        L.append("  description: one rule per Robutt rule (--compact)")
        L.append("  enabled: true")
        L.append(f"  conjunction: {FL_TNORM[tnorm]}")
        L.append(f"  disjunction: {FL_TCONORM[tconorm]}")
        L.append("  implication: Minimum")
        L.append("  activation: General")
        for b in behs:
            low = _Lowerer(kb, counts, b)
            for r in b.rules:
                e = _fold(low.lower(r.ante))
                if e[0] == "const":
                    continue
                cons = " and ".join(f"{o} is {s_}" for (o, s_, _l) in r.cons)
                L.append(f"  rule: if {_render(e)} then {cons}")
        return "\n".join(L) + "\n"
    L.append("RuleBlock: rules")
    L.append(f"  description: {len(merged)} output sets; Robutt rules merged per set")
    L.append("  enabled: true")
    L.append(f"  conjunction: {FL_TNORM[tnorm]}")
    L.append(f"  disjunction: {FL_TCONORM[tconorm]}")
    L.append("  implication: Minimum")
    L.append("  activation: General")
    for v in kb.outputs:
        for s in v.sets:
            exprs = merged.get((v.name, s.name))
            if not exprs:
                continue
            e = _fold(("or", exprs))
            if e == ("const", 0):
                L.append(f"# {v.name} is {s.name}: every rule naming it is 0 with these object counts")
                continue
            if e == ("const", 1):
                raise ExportError(f"{v.name} is {s.name}: the antecedent is always 1 with these object counts, "
                                  f"which FLL cannot write")
            L.append(f"  rule: if {_render(e)} then {v.name} is {s.name}")
    return "\n".join(L) + "\n"


def _as_trap(s):
    """An output untrapeze is already unwrapped by set_points(): render it as a trapezoid."""
    from dataclasses import replace
    return replace(s, kind="trapeze")


def _window(v, window):
    return (v.lo + v.hi) / 2 if window is None else window


def _collect_vars(node, out):
    if isinstance(node, Pred):
        out.add((node.cls, node.var))
    elif isinstance(node, Op):
        for c in node.children:
            _collect_vars(c, out)


# ---- command line ----------------------------------------------------------

def _cmd(args) -> int:
    from . import pipeline
    diags = Diagnostics()
    try:
        kb, _robot, _fp = pipeline.load(Path(args.kb), diags)
    except KbError as e:
        for d in sorted(diags.items):
            print(d, file=sys.stderr)
        print(f"robutt-gen: {len(e.diags)} error(s); nothing written", file=sys.stderr)
        return 2
    diags.print_warnings()
    try:
        text = export(kb, behaviour=args.behaviour, objects=args.objects, resolution=args.resolution,
                      window=args.window, defuzzifier=args.defuzzifier, compact=args.compact)
    except ExportError as e:
        print(f"{kb.loc.file}:{kb.loc.line}: error: export-fll: {e}", file=sys.stderr)
        return 2
    if args.output in (None, "-"):
        sys.stdout.write(text)
        return 0
    from .writer import write_all
    out = Path(args.output)
    write_all(out.parent if str(out.parent) else Path("."), {out.name: text})
    return 0


def setup(parser) -> None:
    parser.add_argument("kb", metavar="KB_DIR")
    parser.add_argument("-o", "--output", metavar="FILE", help="write here (default: standard output)")
    parser.add_argument("--behaviour", metavar="NAME", help="export this behaviour alone (default: all, unblended)")
    parser.add_argument("--objects", metavar="CLASS=N,...", default="",
                        help="objects per class for the map flattening (default: 1 of each class)")
    parser.add_argument("--resolution", type=int, default=100, help="fuzzylite centroid resolution (default 100)")
    parser.add_argument("--window", type=float, default=None,
                        help="centre of the half-turn window for circular outputs (default: mid-domain)")
    parser.add_argument("--defuzzifier", choices=("centroid", "height"), default=None,
                        help="override every output's defuzzifier (default: the KB's)")
    parser.add_argument("--compact", action="store_true",
                        help="one FLL rule per Robutt rule, Maximum aggregation: NOT Robutt's semantics (cost only)")
    parser.set_defaults(fn=_cmd)


def register_cli(register) -> None:
    register("export-fll", "write the KB in fuzzylite's FLL language", setup)
