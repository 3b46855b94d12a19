"""Stage 3: the typed model of a knowledge base, built from validated trees.

Every problem found while building is recorded in the Diagnostics with its
file and line; building goes on so that all errors are reported at once.
Semantic checks that need the whole model live in checks.py.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from . import xmlio
from .diag import Diagnostics, suggest

SET_TYPES = ("trapeze", "untrapeze", "triangle", "singleton")
POINTS = {"trapeze": "abcd", "untrapeze": "abcd", "triangle": "abc", "singleton": "a"}
TNORMS = ("min", "product", "lukasiewicz")
TCONORMS = ("max", "probsum", "bounded")
ROLES = ("speed", "direction", "rotation")
MAX_DEPTH = 16
# an environment snapshot on CAN carries at most 254 objects (rb_envlink.h)
MAX_OBJECTS = 254
FILE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*(/[A-Za-z0-9_][A-Za-z0-9_.-]*)*")


@dataclass(frozen=True)
class Loc:
    file: str
    line: int


@dataclass
class FuzzySet:
    name: str
    kind: str
    pts: tuple  # 4 points a <= b <= c <= d (triangle: b = c; singleton: all equal)
    loc: Loc

    def mu(self, x: float) -> float:
        """Exact membership on a linear axis."""
        a, b, c, d = self.pts
        if self.kind == "singleton":
            return 1.0 if x == a else 0.0
        t = _trap(x, a, b, c, d)
        return 1.0 - t if self.kind == "untrapeze" else t


def _trap(x, a, b, c, d):
    if x < a or x > d:
        return 0.0
    if b <= x <= c:
        return 1.0
    if x < b:
        return (x - a) / (b - a)
    return (d - x) / (d - c)


@dataclass
class Variable:
    name: str
    lo: float
    hi: float
    circular: bool
    unit: str
    sets: list
    loc: Loc
    source: str = ""      # inputs only
    role: str = ""        # outputs only
    default: float = 0.0  # outputs only
    defuzz: str = "centroid"
    # Names of sets rejected with an error, and whether the sets file failed
    # to load: references to them are not reported again (no cascades).
    rejected: set = field(default_factory=set)
    sets_failed: bool = False

    def set_named(self, name):
        for s in self.sets:
            if s.name == name:
                return s
        return None


# ---- antecedent AST --------------------------------------------------------
@dataclass
class Pred:
    cls: str
    var: str
    set: str
    loc: Loc


@dataclass
class Op:
    kind: str  # "and" | "or" | "not"
    children: list
    loc: Loc


def operands(node):
    """The operands of an <and> / <or> as the object maps see them: in an
    <and>, the direct predicates of one class form ONE cell (the degrees of
    one object, AND-ed, then OR-ed over the class's objects), placed where
    the class's first predicate stands; every other child is an operand of
    its own. Returns [("cell", cls, [Pred, ...]) | ("node", child)]."""
    groups, order = {}, []
    for c in node.children:
        if node.kind == "and" and isinstance(c, Pred):
            if c.cls not in groups:
                groups[c.cls] = []
                order.append(c.cls)
            groups[c.cls].append(c)
        else:
            order.append(c)
    return [("cell", x, groups[x]) if isinstance(x, str) else ("node", x) for x in order]


def stack_depth(node) -> int:
    """How many entries the runtime's program stack holds at most while it
    runs this antecedent (or trigger) as the generator emits it: a cell
    pushes one, a NOT works in place, an <and> / <or> pushes its operands
    in order and folds them at the end, so operand i needs i entries below
    its own depth. None (no trigger) is the constant 1: one entry."""
    if node is None or isinstance(node, Pred):
        return 1
    if node.kind == "not":
        return stack_depth(node.children[0])
    return max(i + (1 if op[0] == "cell" else stack_depth(op[1])) for i, op in enumerate(operands(node)))


@dataclass
class Rule:
    ante: object
    cons: list  # [(outvar name, set name, Loc)]
    loc: Loc


@dataclass
class Behaviour:
    name: str
    weight: float
    threshold: float
    hysteresis: float
    tnorm: str
    tconorm: str
    trigger: object  # AST or None (always fully active)
    rules: list
    loc: Loc
    dropped: int = 0  # rules left out because of an error already reported


@dataclass
class KnowledgeBase:
    name: str
    dir: Path
    tnorm: str
    tconorm: str
    desirability: str
    arbitration: str
    max_objects: int
    resolution: int
    min_activation: float
    classes: list
    class_locs: dict
    inputs: list
    outputs: list
    behaviours: list
    files: list  # (display name, root element) for the fingerprint
    loc: Loc
    robot_file: str | None = None
    rules_file: str = "rules.xml"  # its name without folders, as the C tables cite it
    rules_failed: bool = False  # rules file missing or invalid: usage unknown

    def input_of_set(self, set_name):
        for v in self.inputs:
            if v.set_named(set_name):
                return v
        return None

    def output(self, name):
        for v in self.outputs:
            if v.name == name:
                return v
        return None


def _line(el) -> int:
    return el.sourceline or 0


class _Builder:
    def __init__(self, kb_dir: Path, diags: Diagnostics):
        self.dir = kb_dir
        self.d = diags
        self.orphans = set()  # set names under an undeclared variable (already reported)

    def disp(self, path: Path) -> str:
        return str(path)

    def num(self, text, file, line, what):
        return xmlio.number(text, self.d, file, line, what)

    def attr_num(self, el, name, file, default=None, what=None):
        raw = el.get(name)
        if raw is None:
            return default
        return self.num(raw, file, _line(el), what or f"attribute '{name}'")

    def unit_interval(self, el, name, file, default):
        v = self.attr_num(el, name, file, default, f"{el.tag} {name}")
        if v is not None and not (0.0 <= v <= 1.0):
            self.d.error(file, _line(el), f"{el.tag} {name} {v:g} is outside [0, 1]")
        return v

    def file_ref(self, el, manifest) -> Path | None:
        """The file a kb.xml element names, or None with an error. A name
        reaches C strings and comments (RB_KB_RULES_FILE) and the trace's
        XML (`<fired at="rules.xml:12">`), so it is refused rather than
        escaped in three languages; a path that leaves the knowledge base
        folder is refused so that a base can read nothing else."""
        f = el.get("file")
        head = f"<{el.tag} file=\"{f}\">"
        path = self.dir / f
        inside = self.dir.resolve()
        if f.startswith("/") or ".." in f.split("/") or inside not in path.resolve().parents:
            self.d.error(manifest, _line(el), f"{head}: the path leaves the knowledge base folder")
            return None
        if not FILE_NAME.fullmatch(f):
            self.d.error(manifest, _line(el), f"{head}: a file name holds only letters, digits and _ - . / "
                         "(it is written into C strings and XML)")
            return None
        return path

    def load(self, path: Path | None, schema: str, ref=None):
        if path is None:  # a refused file reference (reported already)
            return None, ""
        disp = self.disp(path)
        if ref is not None and not path.exists():
            el, manifest = ref
            self.d.error(manifest, _line(el), f"<{el.tag} file=\"{el.get('file')}\">: no such file in the knowledge base folder")
            return None, disp
        root = xmlio.parse(path, self.d, disp)
        if root is None:
            return None, disp
        if not xmlio.validate(root, schema, self.d, disp):
            return None, disp
        return root, disp

    # -- manifest ------------------------------------------------------------
    def build(self):
        manifest = self.dir / "kb.xml"
        root, disp = self.load(manifest, "kb.xsd")
        if root is None:
            return None
        files = [(disp, root)]
        ops = root.find("operators")
        tnorm = ops.get("tnorm", "min") if ops is not None else "min"
        tconorm = ops.get("tconorm", "max") if ops is not None else "max"
        limits = root.find("limits")
        max_objects, resolution, min_act = 64, 1024, 0.0625
        if limits is not None:
            mo = self.attr_num(limits, "max_objects", disp, 64, "limits max_objects")
            if mo is not None:
                if mo != int(mo) or not 1 <= mo <= MAX_OBJECTS:
                    self.d.error(disp, _line(limits), f"limits max_objects {mo:g} must be a whole number in "
                                 f"1..{MAX_OBJECTS} (the objects one CAN snapshot carries)")
                max_objects = int(mo)
            rs = self.attr_num(limits, "resolution", disp, 1024, "limits resolution")
            if rs is not None:
                if rs != int(rs) or not 16 <= rs <= 4096:
                    self.d.error(disp, _line(limits), f"limits resolution {rs:g} must be a whole number in 16..4096")
                resolution = int(rs)
            ma = self.unit_interval(limits, "min_activation", disp, 0.0625)
            min_act = ma if ma is not None else min_act
        classes, class_locs = [], {}
        for c in root.find("classes"):
            n = c.get("name")
            if n in class_locs:
                self.d.error(disp, _line(c), f"duplicate class '{n}' (first defined at line {class_locs[n].line})")
                continue
            classes.append(n)
            class_locs[n] = Loc(disp, _line(c))
        inputs_el, outputs_el = root.find("inputs"), root.find("outputs")
        inputs = self.variables(inputs_el, disp, "input")
        outputs = self.variables(outputs_el, disp, "output")
        for n in sorted(set(classes) & {v.name for v in inputs + outputs}):
            self.d.error(disp, class_locs[n].line, f"class '{n}' has the name of a variable")
        for el, variables, root_tag in ((inputs_el, inputs, "robot_input"), (outputs_el, outputs, "robot_output")):
            sets_root, sets_disp = self.load(self.file_ref(el, disp), "sets.xsd", (el, disp))
            if sets_root is not None:
                files.append((sets_disp, sets_root))
                self.sets_file(sets_root, sets_disp, root_tag, variables, disp)
            else:
                for v in variables:
                    v.sets_failed = True
        kb = KnowledgeBase(
            name=root.get("name"), dir=self.dir, tnorm=tnorm, tconorm=tconorm,
            desirability="scale", arbitration="cooperative", max_objects=max_objects,
            resolution=resolution, min_activation=min_act, classes=classes,
            class_locs=class_locs, inputs=inputs, outputs=outputs, behaviours=[],
            files=files, loc=Loc(disp, _line(root)))
        robot = root.find("robot")
        if robot is not None and self.file_ref(robot, disp) is not None:
            kb.robot_file = robot.get("file")
        rules_el = root.find("rules")
        r_root, r_disp = self.load(self.file_ref(rules_el, disp), "rules.xsd", (rules_el, disp))
        kb.rules_file = rules_el.get("file").rsplit("/", 1)[-1]
        if r_root is not None:
            files.append((r_disp, r_root))
            self.rules_file(r_root, r_disp, kb)
        else:
            kb.rules_failed = True
        return kb

    def variables(self, parent, disp, what):
        out, seen = [], {}
        for v in parent.findall("variable"):
            name = v.get("name")
            line = _line(v)
            if name in seen:
                self.d.error(disp, line, f"duplicate {what} variable '{name}' (first defined at line {seen[name]})")
                continue
            seen[name] = line
            lo = self.attr_num(v, "min", disp, None, f"variable '{name}' min")
            hi = self.attr_num(v, "max", disp, None, f"variable '{name}' max")
            if lo is not None and hi is not None and not lo < hi:
                self.d.error(disp, line, f"variable '{name}': min {lo:g} must be below max {hi:g}")
            circ = v.get("circular", "false") in ("true", "1")
            var = Variable(name=name, lo=lo if lo is not None else 0.0, hi=hi if hi is not None else 1.0,
                           circular=circ, unit=v.get("unit", ""), sets=[], loc=Loc(disp, line),
                           source=v.get("source", ""), role=v.get("role", ""),
                           defuzz=v.get("defuzzifier", "centroid"))
            if what == "input" and circ and var.source != "heading":
                self.d.error(disp, line, f"variable '{name}': only a heading can be circular")
            if what == "input" and var.source == "heading" and not circ:
                self.d.error(disp, line, f"variable '{name}' reads the heading and must be circular=\"true\"")
            if circ and lo is not None and hi is not None and (lo, hi) != (0.0, 360.0) and what == "input":
                self.d.error(disp, line, f"variable '{name}': a circular input spans 0..360 degrees")
            if what == "output":
                dv = self.attr_num(v, "default", disp, None, f"variable '{name}' default")
                if dv is not None:
                    var.default = dv
                    if lo is not None and hi is not None and not lo <= dv <= hi:
                        self.d.error(disp, line, f"variable '{name}': default {dv:g} is outside its domain [{lo:g}, {hi:g}]")
            out.append(var)
        return out

    def sets_file(self, root, disp, root_tag, variables, manifest):
        byname = {v.name: v for v in variables}
        seen_vars = {}
        for vel in root:
            name, line = vel.tag, _line(vel)
            var = byname.get(name)
            if var is None:
                self.d.error(disp, line, f"variable '{name}' is not declared in {manifest}" + suggest(name, byname))
                self.orphans.update(sel.tag for sel in vel)
                continue
            if name in seen_vars:
                self.d.error(disp, line, f"duplicate variable '{name}' (first at line {seen_vars[name]})")
                continue
            seen_vars[name] = line
            for sel in vel:
                fs = self.fuzzy_set(sel, disp, var)
                if fs is None:
                    var.rejected.add(sel.tag)
                    continue
                prev = var.set_named(fs.name)
                if prev is not None:
                    self.d.error(disp, fs.loc.line, f"duplicate set '{fs.name}' in variable '{name}' (first defined at line {prev.loc.line})")
                    continue
                var.sets.append(fs)
            if not len(vel):
                self.d.error(disp, line, f"variable '{name}' has no fuzzy sets")
                var.sets_failed = True  # its sets' users are not reported again
        for v in variables:
            if v.name not in seen_vars:
                self.d.error(disp, _line(root), f"variable '{v.name}' declared in {manifest} has no sets in <{root_tag}>")
                v.sets_failed = True

    def fuzzy_set(self, sel, disp, var):
        name, line = sel.tag, _line(sel)
        fields = {}
        for child in sel:
            if child.tag in fields:
                self.d.error(disp, _line(child), f"set '{name}': <{child.tag}> given twice")
                return None
            fields[child.tag] = child
        t = fields.get("type")
        if t is None or not (t.text or "").strip():
            self.d.error(disp, line, f"set '{name}' has no <type> (one of {', '.join(SET_TYPES)})")
            return None
        kind = t.text.strip()
        if kind not in SET_TYPES:
            self.d.error(disp, _line(t), f"set '{name}': unknown type '{kind}'" + suggest(kind, SET_TYPES))
            return None
        want = POINTS[kind]
        for tag in fields:
            if tag != "type" and tag not in want:
                self.d.error(disp, _line(fields[tag]), f"set '{name}': <{tag}> is not a point of a {kind} (it takes {', '.join(want)})")
                return None
        vals = []
        for p in want:
            el = fields.get(p)
            if el is None:
                self.d.error(disp, line, f"set '{name}': missing point <{p}> of a {kind}")
                return None
            v = self.num(el.text, disp, _line(el), f"set '{name}' point {p}")
            if v is None:
                return None
            vals.append(v)
        if any(vals[i] > vals[i + 1] for i in range(len(vals) - 1)):
            self.d.error(disp, line, f"set '{name}': points {', '.join(f'{v:g}' for v in vals)} are not in ascending order")
            return None
        if kind == "triangle":
            pts = (vals[0], vals[1], vals[1], vals[2])
        elif kind == "singleton":
            pts = (vals[0],) * 4
        else:
            pts = tuple(vals)
        if var.lo < var.hi and (pts[0] < var.lo or pts[3] > var.hi):
            self.d.error(disp, line, f"set '{name}' [{pts[0]:g}, {pts[3]:g}] lies outside the domain of '{var.name}' [{var.lo:g}, {var.hi:g}]")
            return None
        if kind != "singleton" and pts[0] == pts[3]:
            self.d.error(disp, line, f"set '{name}' has zero width; use a singleton")
            return None
        return FuzzySet(name=name, kind=kind, pts=pts, loc=Loc(disp, line))

    # -- rules ---------------------------------------------------------------
    def rules_file(self, root, disp, kb: KnowledgeBase):
        bl = root.find("blending")
        if bl is not None:
            kb.desirability = bl.get("desirability", "scale")
            kb.arbitration = bl.get("arbitration", "cooperative")
        seen = {}
        for bel in root.findall("behaviour"):
            name, line = bel.get("name"), _line(bel)
            if name in seen:
                self.d.error(disp, line, f"duplicate behaviour '{name}' (first defined at line {seen[name]})")
                continue
            seen[name] = line
            weight = self.unit_interval(bel, "weight", disp, 1.0)
            trig = bel.find("trigger")
            threshold, hyst, trig_ast = 0.0, 0.0, None
            if trig is not None:
                threshold = self.unit_interval(trig, "threshold", disp, 0.0)
                hyst = self.unit_interval(trig, "hysteresis", disp, 0.0)
                kids = list(trig)
                if len(kids) != 1:
                    self.d.error(disp, _line(trig), f"behaviour '{name}': <trigger> holds {len(kids)} conditions; it takes exactly one (combine them with <and> or <or>)")
                else:
                    trig_ast = self.ante(kids[0], disp, kb, 1)
                trig_failed = trig_ast is None
                if threshold is not None and hyst is not None and hyst > threshold:
                    self.d.error(disp, _line(trig), f"behaviour '{name}': hysteresis {hyst:g} is larger than the threshold {threshold:g}")
            b = Behaviour(name=name, weight=weight if weight is not None else 1.0,
                          threshold=threshold or 0.0, hysteresis=hyst or 0.0,
                          tnorm=bel.get("tnorm", kb.tnorm), tconorm=bel.get("tconorm", kb.tconorm),
                          trigger=trig_ast, rules=[], loc=Loc(disp, line))
            if trig is not None and trig_failed:
                b.dropped += 1
            for rel in bel.findall("rule"):
                r = self.rule(rel, disp, kb)
                if r is not None:
                    b.rules.append(r)
                else:
                    b.dropped += 1
            kb.behaviours.append(b)

    def is_consequent(self, el, kb):
        """An output element, or an operator whose leaves are all outputs
        (so that <or><speed>..</speed></or> is reported as a consequent with
        OR, not as a second antecedent)."""
        if kb.output(el.tag) is not None:
            return True
        if el.tag in ("and", "or", "not") and len(el):
            return all(self.is_consequent(k, kb) for k in el)
        return False

    def rule(self, rel, disp, kb):
        line = _line(rel)
        cons, antes = [], []
        n_cons, unknown, before = 0, 0, len(self.d.errors)
        kids = list(rel)
        if len(kids) == 2 and [k.tag for k in kids] == ["if", "then"]:
            ifs, then = kids
            antes = list(ifs)
            for c in then:
                n_cons += 1
                cons.extend(self.consequent(c, disp, kb))
        else:
            for k in kids:
                if self.is_consequent(k, kb):
                    n_cons += 1
                    cons.extend(self.consequent(k, disp, kb))
                elif not len(k) and k.tag not in kb.classes and k.tag not in ("and", "or", "not"):
                    # a misspelt output or class: say so, not "2 antecedents"
                    unknown += 1
                    self.d.error(disp, _line(k), f"'{k.tag}' is neither an output variable nor an object class"
                                 + suggest(k.tag, [v.name for v in kb.outputs] + kb.classes))
                else:
                    antes.append(k)
        names = {}
        for (o, s, loc) in cons:
            if o in names:
                first_set, first_line = names[o]
                where = f" (first at line {first_line})" if first_line != loc.line else ""
                self.d.error(disp, loc.line, f"rule names output '{o}' twice ('{first_set}' and '{s}'){where}: a rule gives each output at most one set")
            else:
                names[o] = (s, loc.line)
        if not n_cons and not unknown:
            self.d.error(disp, line, "rule has no consequent (name at least one output: " + ", ".join(v.name for v in kb.outputs) + ")")
        if len(antes) != 1:
            if antes or not unknown:
                self.d.error(disp, line, f"rule holds {len(antes)} antecedents; it takes exactly one (combine them with <and> or <or>)")
            return None
        ast = self.ante(antes[0], disp, kb, 1)
        if ast is None or not cons or len(self.d.errors) > before:
            return None
        return Rule(ante=ast, cons=cons, loc=Loc(disp, line))

    def consequent(self, el, disp, kb):
        line = _line(el)
        if el.tag == "and":
            out = []
            for c in el:
                out.extend(self.consequent(c, disp, kb))
            return out
        if el.tag in ("or", "not"):
            self.d.error(disp, line, f"consequent with <{el.tag}>: consequents are combined with AND only")
            return []
        var = kb.output(el.tag)
        if var is None:
            self.d.error(disp, line, f"'{el.tag}' is not an output variable" + suggest(el.tag, [v.name for v in kb.outputs]))
            return []
        s = (el.text or "").strip()
        if var.set_named(s) is None:
            if var.sets_failed or s in var.rejected:
                return [(var.name, s, Loc(disp, line))]  # its defect is reported already
            self.d.error(disp, line, f"output '{var.name}' has no set '{s}'" + suggest(s, [x.name for x in var.sets]))
            return []
        return [(var.name, s, Loc(disp, line))]

    def ante(self, el, disp, kb, depth):
        line = _line(el)
        if depth > MAX_DEPTH:
            self.d.error(disp, line, f"antecedent nests deeper than {MAX_DEPTH} levels")
            return None
        tag = el.tag
        if tag in ("and", "or", "not"):
            kids = list(el)
            if tag == "not" and len(kids) != 1:
                self.d.error(disp, line, f"<not> takes exactly one operand, found {len(kids)}")
                return None
            if tag != "not" and len(kids) < 2:
                self.d.error(disp, line, f"<{tag}> takes at least two operands, found {len(kids)}")
                return None
            ch = [self.ante(k, disp, kb, depth + 1) for k in kids]
            if any(c is None for c in ch):
                return None
            return Op(kind=tag, children=ch, loc=Loc(disp, line))
        if kb.output(tag) is not None:
            self.d.error(disp, line, f"output '{tag}' inside an antecedent: a consequent stands directly in <rule> and is combined with AND only")
            return None
        if tag not in kb.classes:
            self.d.error(disp, line, f"'{tag}' is not an object class or operator" + suggest(tag, kb.classes + ["and", "or", "not"]))
            return None
        s = (el.text or "").strip()
        var = kb.input_of_set(s)
        if var is None and (s in self.orphans or any(v.sets_failed or s in v.rejected for v in kb.inputs)):
            # the set's own defect (or its file's) is reported already
            return Pred(cls=tag, var="?" + s, set=s, loc=Loc(disp, line))
        if var is None:
            allsets = [x.name for v in kb.inputs for x in v.sets]
            self.d.error(disp, line, f"input set '{s}' is not defined" + suggest(s, allsets))
            return None
        if len(el):
            self.d.error(disp, line, f"predicate <{tag}> holds elements; it takes a set name")
            return None
        return Pred(cls=tag, var=var.name, set=s, loc=Loc(disp, line))


def build(kb_dir: Path, diags: Diagnostics) -> KnowledgeBase | None:
    return _Builder(Path(kb_dir), diags).build()
