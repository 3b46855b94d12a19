"""Stage 4: semantic checks over the whole model.

Errors make the build fail (exit 2, nothing written); warnings are printed
and the build goes on. Everything is gathered before anything is reported.
"""
from __future__ import annotations

from .diag import Diagnostics
from .fixed import q4
from .model import ROLES, KnowledgeBase, Op, Pred, stack_depth

MAX_RULES = 4095
MAX_OUT_SETS = 64
MAX_OUT_MAGNITUDE = 65536  # RB_KB_MAX_OUT_Q4 / 16 (firmware/include/rb_kb_format.h)
MAX_KNOTS = 255  # rb_invar_t.n_knots is 8 bits
# The antecedent programs' stack of robutt-sim (RB_CFG_MAX_STACK,
# mk/50-host.mk HOST_MAXIMA), which runs, replays and downloads every base.
# A board build sizes its stack from its compiled-in base (and a base it
# takes by download must fit that), but a base robutt-sim cannot hold
# cannot be simulated or replayed, so the generator says so at the rule
# rather than leave it to a static assertion in the host build.
MAX_STACK = 16


def _support(fs, var):
    """Intervals (lo, hi, closed) where the set is above zero."""
    a, b, c, d = fs.pts
    if fs.kind == "singleton":
        return [(a, a)]
    if fs.kind == "untrapeze":
        out = []
        if b > var.lo:
            out.append((var.lo, b))
        if c < var.hi:
            out.append((c, var.hi))
        return out
    return [(a, d)]


def _gaps(var):
    iv = sorted(x for s in var.sets for x in _support(s, var))
    gaps, reach = [], var.lo
    for lo, hi in iv:
        if lo > reach:
            gaps.append((reach, lo))
        reach = max(reach, hi)
    if reach < var.hi:
        gaps.append((reach, var.hi))
    return gaps


def _walk(node, fn):
    fn(node)
    if isinstance(node, Op):
        for c in node.children:
            _walk(c, fn)


def c_names(what: str, prefix: str, named, d: Diagnostics) -> None:
    """Names become C macros upper-cased (RB_KB_CLASS_TARGET): two that
    differ only in case would define one macro twice. named: [(name, Loc)]
    in file order; the later one is reported."""
    first = {}
    for name, loc in named:
        key = name.upper()
        if key in first and first[key] != name:
            d.error(loc.file, loc.line, f"{what} '{name}' and '{first[key]}' are one name in C ({prefix}{key}): "
                    "names must differ in more than case")
        first.setdefault(key, name)


def check(kb: KnowledgeBase, d: Diagnostics) -> None:
    c_names("class", "RB_KB_CLASS_", [(c, kb.class_locs[c]) for c in kb.classes], d)
    c_names("output", "RB_KB_OUT_", [(v.name, v.loc) for v in kb.outputs], d)
    c_names("behaviour", "RB_KB_BEH_", [(b.name, b.loc) for b in kb.behaviours], d)
    # Predicates name a set only (paper Table III), so input set names must be
    # unique across input variables.
    owner = {}
    for v in kb.inputs:
        for s in v.sets:
            if s.name in owner:
                first = owner[s.name]
                d.error(s.loc.file, s.loc.line, f"set name '{s.name}' is used by input variables '{first[0]}' and '{v.name}'; predicates name sets only, so input set names must be unique (first at line {first[1]})")
            else:
                owner[s.name] = (v.name, s.loc.line)
    for v in kb.inputs:
        for s in v.sets:
            if s.kind == "untrapeze" and not v.circular:
                pass  # on a linear input an untrapeze is two shoulders: fine
    for v in kb.inputs:
        # the runtime counts a variable's breakpoints in 8 bits
        # (rb_invar_t.n_knots, the region buckets); only a base whose one
        # variable holds nearly all 64 sets, every point distinct, gets here
        n_pts = len({q4(p) for s in v.sets for p in s.pts})
        if n_pts > MAX_KNOTS:
            d.error(v.loc.file, v.loc.line, f"input variable '{v.name}' has {n_pts} distinct set breakpoints; "
                    f"the limit is {MAX_KNOTS}")
    n_in = sum(len(v.sets) for v in kb.inputs)
    if n_in > 64:
        d.error(kb.loc.file, kb.loc.line, f"{n_in} input sets; the limit is 64 (the runtime keeps one bit per set)")
    roles = {}
    for v in kb.outputs:
        if v.role:
            if v.role in roles:
                d.error(v.loc.file, v.loc.line, f"role '{v.role}' given to '{v.name}' and '{roles[v.role]}'")
            roles[v.role] = v.name
        if len(v.sets) > MAX_OUT_SETS:
            d.error(v.loc.file, v.loc.line, f"output '{v.name}' has {len(v.sets)} sets; the limit is {MAX_OUT_SETS}")
        if not (-MAX_OUT_MAGNITUDE <= v.lo and v.hi <= MAX_OUT_MAGNITUDE):
            d.error(v.loc.file, v.loc.line, f"output '{v.name}': domain [{v.lo:g}, {v.hi:g}] reaches past "
                    f"+-{MAX_OUT_MAGNITUDE}; the runtime's fixed-point moments hold no more (RB_KB_MAX_OUT_Q4)")
        for s in v.sets:
            if s.kind == "untrapeze" and not v.circular:
                d.error(s.loc.file, s.loc.line, f"output set '{s.name}': an untrapeze needs a circular output; '{v.name}' is linear")
            if v.circular and s.kind != "untrapeze" and s.pts[3] - s.pts[0] >= (v.hi - v.lo) / 2:
                d.error(s.loc.file, s.loc.line, f"output set '{s.name}' spans half a turn or more; a circular output's sets must be narrower than {(v.hi - v.lo) / 2:g}")
            if v.circular and s.kind == "untrapeze" and (s.pts[1] - v.lo) + (v.hi - s.pts[2]) >= (v.hi - v.lo) / 2:
                d.error(s.loc.file, s.loc.line, f"output set '{s.name}' spans half a turn or more; a circular output's sets must be narrower than {(v.hi - v.lo) / 2:g}")
            if s.kind == "singleton" and v.defuzz == "centroid":
                d.error(s.loc.file, s.loc.line, f"output set '{s.name}' is a singleton, which has no area: use defuzzifier=\"height\" for '{v.name}'")
    if kb.robot_file is not None:
        for r in ROLES:
            if r not in roles:
                d.error(kb.loc.file, kb.loc.line, f"no output has role=\"{r}\"; the robot's kinematics needs speed, direction and rotation")
    nrules = sum(len(b.rules) for b in kb.behaviours)
    if nrules > MAX_RULES:
        d.error(kb.loc.file, kb.loc.line, f"{nrules} rules; the limit is {MAX_RULES}")

    used_in, used_out = set(), set()

    def visit(node):
        if isinstance(node, Pred):
            used_in.add(node.set)
        elif isinstance(node, Op) and node.kind == "and":
            seen = {}
            for c in node.children:
                if isinstance(c, Pred):
                    key = (c.cls, c.var)
                    if key in seen:
                        d.error(c.loc.file, c.loc.line, f"<and> names {c.cls} {c.var} twice ('{seen[key]}' and '{c.set}'): one map cell holds one set of each variable of the same object")
                    else:
                        seen[key] = c.set

    def deep(node, what):
        n = stack_depth(node)
        if n > MAX_STACK:
            d.error(node.loc.file, node.loc.line, f"{what} needs a program stack of {n} entries; the limit is {MAX_STACK} "
                    "(RB_CFG_MAX_STACK of robutt-sim): nest a long <and> or <or> in smaller ones")

    for b in kb.behaviours:
        if b.trigger is not None:
            _walk(b.trigger, visit)
            deep(b.trigger, f"behaviour '{b.name}': the trigger")
        for r in b.rules:
            _walk(r.ante, visit)
            deep(r.ante, "antecedent")
            for (o, s, _loc) in r.cons:
                used_out.add((o, s))
        # a behaviour without <rule> never gets here: rules.xsd requires one

    # Warnings only where the facts are complete: a variable whose sets file
    # failed or whose sets were rejected has gaps because of that error, and
    # usage is unknown when rules were left out.
    usage_known = not kb.rules_failed and not any(b.dropped for b in kb.behaviours)
    # The height method reads only each output set's peak (and needs
    # singletons, which cover no interval): parts of such an output's domain
    # under no set are its design, not a defect, so they are not warned of.
    for v in kb.inputs + [o for o in kb.outputs if o.defuzz != "height"]:
        if v.sets_failed or v.rejected:
            continue
        for lo, hi in _gaps(v):
            d.warning(v.loc.file, v.loc.line, f"variable '{v.name}': no set is above 0 in [{lo:g}, {hi:g}]")
    for v in kb.inputs if usage_known else []:
        for s in v.sets:
            if s.name not in used_in:
                d.warning(s.loc.file, s.loc.line, f"input set '{s.name}' of '{v.name}' is not used by any rule or trigger")
    for v in kb.outputs if usage_known else []:
        for s in v.sets:
            if (v.name, s.name) not in used_out:
                d.warning(s.loc.file, s.loc.line, f"output set '{s.name}' of '{v.name}' is not used by any rule")
