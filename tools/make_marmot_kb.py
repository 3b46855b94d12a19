#!/usr/bin/env python3
"""Write MARMOT's navigation knowledge, the default base (knowledge/marmot/robot_input.xml,
robot_output.xml, rules.xml), from the few geometric ideas below.

The knowledge is plain XML in the paper's Table II / III form; this script
only saves writing the same rule for each target sector by hand. Every rule
is written once in the *target's frame* (offsets from the sector the target
lies in) and turned to each of the target sectors (6; 8 with 16 directions). Edit this script, run
it, commit its output (tests/generator/test_gen_marmot_script.py checks that
the files are this script's output).

The knobs below the layouts (HYST, KEEP_W, NEAR_T, CLOSE_IN_W, FAST, FLOOR,
GO_ON_W, JOG, JOG_WIDE, KEEP_FREE, OFFSETS, WEIGHTS, KEEP_DIST, CLOSE_SPEED,
KEEP_SPIN, KEEP_TRIG, KEEP_SPEED, KEEP_FAST_AT, KEEP_FAST_SPEED, ASYM, FLEE,
DODGE, DODGE_ALL, DODGE_JOG, SLIDE, SLIDE_CONTACT, BACK_OFF, SLIDE_TIE) hold
the committed values; the others tried on the tuning fields, and why they
were left, are in docs/navigation.md.

Usage: tools/make_marmot_kb.py [--directions 12|16] [OUT_DIR]   (default 12,
knowledge/marmot; OUT_DIR is created if missing; the two layouts:
docs/navigation.md, *Two layouts*)
"""
from __future__ import annotations

import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Two layouts of the same ideas (docs/navigation.md, *Two layouts*):
# - 12 directions, 30 degrees apart (the default, the one committed):
#   every heading corner (k * 30 degrees plus or minus an even number of
#   degrees) lies on a 2-degree grid, the step of the heading's lookup
#   tables (docs/knowledge-format.md, *Lookup tables*): a quarter of the
#   entries that 22.5-degree corners need, every corner still exact, and
#   the firmware fits the board's 64 KiB;
# - 16 directions, 22.5 degrees apart (--directions 16): finer detours,
#   more fields reached, but a 0.5-degree grid and about 67 KB of tables.
# An obstacle *blocks* a direction when it lies inside a cone around that
# direction, and the nearer the obstacle the wider the cone: a direction
# an angle delta from an obstacle of radius r at clearance c (centre distance
# minus r) passes its centre at (c + r) sin(delta), which must exceed
# r + 250 mm (MARMOT's disc) plus a margin. BLOCK rows:
#   (distance set, its shoulder c, its end d [mm of clearance],
#    cone plateau, cone end [deg either side])
# A cone's ramp must not cross north (a circular set's non-constant part
# cannot wrap), so each ramp lies within one step between directions.
# The 12-direction rows follow that curve at four distances (round 5,
# docs/navigation.md): for r = 100 it is 30 degrees at 600 mm, 44 at 400,
# 61 at 300 and 90 at contact (250), so o_close and o_touch block 40 / 60
# degrees, not 50 / 70 (a gap a little wider than MARMOT stays open), and
# o_contact, under 276-308 mm, blocks the whole half-plane towards the
# obstacle (without it the knowledge alone touched three times as often).
LAYOUTS = {
    12: dict(S=12, TARGET_SECTORS=6, STEP=0.25, MAX_OFFSET=3, BLOCK=[
        ("o_near", 600, 800, 30, 40),
        ("o_close", 400, 500, 40, 60),
        ("o_touch", 300, 380, 60, 90),
        ("o_contact", 276, 308, 90, 110),
    ]),
    16: dict(S=16, TARGET_SECTORS=8, STEP=0.2, MAX_OFFSET=6, BLOCK=[
        ("o_near", 600, 800, 22.5, 45),
        ("o_close", 400, 500, 45, 67.5),
        ("o_touch", 300, 380, 67.5, 90),
    ]),
}


def use(n: int):
    """Set the module's layout globals: S directions, W degrees apart, NAMES
    (N, then each direction's bearing in whole degrees), TARGET_SECTORS
    (the target's bearing sectors), STEP (weight lost per step of detour),
    MAX_OFFSET (widest detour tried, in steps), BLOCK."""
    g = globals()
    g.update(LAYOUTS[n])
    g["W"] = 360 / n
    g["NAMES"] = ["N"] + [f"h{int(k * 360 / n):03d}" for k in range(1, n)]


use(12)
DESIRABILITY = "clip"
THRESHOLD = 0.1
HYST = 0
KEEP_W = 0.2
NEAR_T = False  # near the target (t_close) only an obstacle about to touch blocks reach_target
CLOSE_IN_W = 0   # weight of close_in (the last 300 mm to the target), 0: no such behaviour
FAST = 500       # the fast speed's peak, mm/s (the set runs 150 below it to 100 above)
FLOOR = 0.1      # the widest detours weigh FLOOR plus 0.02 a step short of behind
GO_ON_W = 0.7    # weight of go_on (keep heading for the front), 0: no such behaviour
JOG = 40         # deg/s the front turns towards the direction driven, 0: never
JOG_WIDE = None  # from this many steps off the front, the front turns twice as fast (None: never)
KEEP_FREE = "touch"  # keep_clear pushes where that way is "free", or only "touch"-free (no obstacle about to touch)
OFFSETS = None   # the detours tried (steps from the target's sector), None: 1 to MAX_OFFSET
WEIGHTS = {}     # a detour's weight by its offset, where not the rule below
KEEP_DIST = "o_touch"  # how near an obstacle must be for keep_clear to push away from it
CLOSE_SPEED = "creep"  # reach_target's speed once the target is t_close
KEEP_SPIN = False  # keep_clear also turns the front while an obstacle is about to touch
KEEP_TRIG = "touch"  # keep_clear's trigger: "touch" (an obstacle about to touch) or "push" (one it can push away from)
KEEP_SPEED = "slow"  # how fast keep_clear pushes away
KEEP_FAST_AT = None  # a distance set: an obstacle that near, keep_clear pushes away at KEEP_FAST_SPEED
KEEP_FAST_SPEED = "fast"
ASYM = 0.01  # how much less an anticlockwise detour weighs than its clockwise mirror (a tie is not a coin toss)
FLEE = None  # a distance set: with the target t_close, an obstacle that near anywhere turns reach_target off
DODGE = ("o_touch", "fast", 1.0)  # (distance set, speed, weight): at the target (t_close) an obstacle that near drives MARMOT away from it, None: no dodge
DODGE_ALL = True  # every candidate yields to dodge, not only reach_target (the detours dither at the target)
DODGE_JOG = True  # dodge holds the front (jog zero)
SLIDE = "slow"  # a speed: squeezed between two obstacles about to touch on opposite sides, keep_clear slides along them on the target's side; None: never
SLIDE_CONTACT = True  # no slide towards an obstacle in contact (o_contact) within 90 degrees of the way
BACK_OFF = (0.15, "slow", "free")  # (weight, speed, way): every candidate's way blocked, back off away from the target where that way is "free" (or only "touch"-free); None: never
SLIDE_TIE = False  # True: the target in the obstacle's own sector names its clockwise tangent too (round 7)

TARGET_SETS = [  # the target's grades (name, type, points)
    ("touch", "trapeze", (0, 0, 20, 60)),
    ("t_close", "trapeze", (0, 0, 100, 300)),
    ("t_near", "trapeze", (100, 300, 500, 800)),
    ("t_far", "trapeze", (500, 800, 4000, 4000)),
]
SPEED_SETS = [  # creep: the paper's slow, for the last 300 mm to the target
    ("stop", "triangle", (-50, 0, 50)),
    ("creep", "triangle", (0, 100, 200)),
    ("slow", "triangle", (100, 200, 300)),
    ("medium", "triangle", (250, 400, 550)),
    ("fast", "trapeze", (350, 500, 600, 600)),
]


def speed_sets():
    """SPEED_SETS with fast peaking at FAST"""
    return SPEED_SETS[:-1] + [("fast", "trapeze", (FAST - 150, FAST, FAST + 100, FAST + 100))]


def candidates():
    """Directions tried, as offsets (steps of W degrees) from the target's
    sector, with the weight that says how much MARMOT prefers each: straight
    at the target first, then ever wider detours; clockwise a little before
    anticlockwise, so that a mirror-image tie is not a coin toss."""
    out = [(0, 1.0)]
    for m in OFFSETS or range(1, MAX_OFFSET + 1):
        w = WEIGHTS.get(m, max(1.0 - STEP * m, FLOOR + 0.02 * (S // 2 - m)))
        out.append((m, round(w, 2)))
        if m != S // 2:
            out.append((-m, round(w - ASYM, 2)))
    return out


def cone(k: int, row: int) -> str:
    """the cone of BLOCK[row] around direction k"""
    return f"{NAMES[k % S]}_{int(BLOCK[row][4])}"


def target_sector(t: int) -> str:
    return NAMES[(t * S // TARGET_SECTORS) % S]


# --- sets ---------------------------------------------------------------

def set_xml(name: str, kind: str, pts) -> list:
    out = [f"    <{name}>", f"      <type>{kind}</type>"]
    for tag, v in zip("abcd", pts):
        out.append(f"      <{tag}>{v:g}</{tag}>")
    out.append(f"    </{name}>")
    return out


def sectors(n: int) -> list:
    """n triangles around the circle; north's wraps through 0 (untrapeze)."""
    w = 360 / n
    out = set_xml(NAMES[0], "untrapeze", (0, w, 360 - w, 360))
    for k in range(1, n):
        out += set_xml(NAMES[k * S // n], "triangle", ((k - 1) * w, k * w, (k + 1) * w))
    return out


def cones(row: int) -> list:
    """A cone 1 on [k - plateau, k + plateau] and 0 from k +- end on; one
    that crosses north is the untrapeze of its complement."""
    out = []
    plateau, end = BLOCK[row][3], BLOCK[row][4]
    for k in range(S):
        p1, p2 = k * W - plateau, k * W + plateau
        f1, f2 = k * W - end, k * W + end
        if f1 >= 0 and f2 <= 360:
            out += set_xml(cone(k, row), "trapeze", (f1, p1, p2, f2))
        elif f1 < 0:
            out += set_xml(cone(k, row), "untrapeze", (p2, f2, f1 + 360, p1 + 360))
        else:
            out += set_xml(cone(k, row), "untrapeze", (p2 - 360, f2 - 360, f1, p1))
    return out


HEAD = ['<?xml version="1.0"?>', "<!-- generated by tools/make_marmot_kb.py: edit the script, not this file -->"]


def robot_input() -> str:
    out = HEAD + ["<robot_input>",
                  "  <!-- distance is clearance: centre distance minus the object's radius;",
                  "       MARMOT's own 250 mm are part of the breakpoints. touch, t_close,",
                  "       t_near, t_far grade the target; o_near, o_close, o_touch say how",
                  "       near an obstacle is (each 1 from 0 up to its shoulder). -->",
                  "  <distance>"]
    for name, kind, pts in TARGET_SETS:
        out += set_xml(name, kind, pts)
    for name, c, d, _, _ in BLOCK:
        out += set_xml(name, "trapeze", (0, 0, c, d))
    out += ["  </distance>",
            f"  <!-- the target's sector ({TARGET_SECTORS} of {360 / TARGET_SECTORS:g} degrees), and the cones",
            "       an obstacle blocks: " + ", ".join(f"X_{int(e)}" for *_, e in BLOCK) + " are 1 within "
            + ", ".join(f"{p:g}" for *_, p, _ in BLOCK) + " degrees",
            "       of direction X and 0 beyond " + ", ".join(f"{e:g}" for *_, e in BLOCK) + " -->",
            "  <heading>"]
    out += sectors(TARGET_SECTORS)
    for row in range(len(BLOCK)):
        out += cones(row)
    out += ["  </heading>", "</robot_input>", ""]
    return "\n".join(out)


def robot_output() -> str:
    out = HEAD + ["<robot_output>", "  <speed>"]
    for name, kind, pts in speed_sets():
        out += set_xml(name, kind, pts)
    out += ["  </speed>", f"  <!-- {S} directions, {W:g} degrees apart -->", "  <phy>"]
    out += sectors(S)
    out += ["  </phy>", "  <jog>"]
    if JOG:
        out += set_xml("ccw", "triangle", (-2 * JOG, -JOG, 0))
        out += set_xml("zero", "triangle", (-JOG, 0, JOG))
        out += set_xml("cw", "triangle", (0, JOG, 2 * JOG))
        if JOG_WIDE:
            out += set_xml("ccw2", "trapeze", (-2 * JOG, -2 * JOG, -2 * JOG, -JOG))
            out += set_xml("cw2", "trapeze", (JOG, 2 * JOG, 2 * JOG, 2 * JOG))
    else:
        out += set_xml("zero", "triangle", (-30, 0, 30))
    out += ["  </jog>", "</robot_output>", ""]
    return "\n".join(out)


# --- antecedents ----------------------------------------------------------

def AND(*xs: str) -> str:
    return "<and>" + "".join(xs) + "</and>"


def OR(*xs: str) -> str:
    return "<or>" + "".join(xs) + "</or>"


def NOT(x: str) -> str:
    return "<not>" + x + "</not>"


def tree(op, xs: list) -> str:
    """op (AND or OR) of xs, nested two by two: the same degree as op(*xs)
    for min and max, on a stack of about log2(len(xs)) more than one term's"""
    if len(xs) == 1:
        return xs[0]
    if len(xs) == 2:
        return op(*xs)
    h = (len(xs) + 1) // 2
    return op(tree(op, xs[:h]), tree(op, xs[h:]))


def cell(dist: str, k: int, row: int) -> str:
    """'one obstacle is within dist and in BLOCK[row]'s cone around k'"""
    return AND(f"<obstacle>{dist}</obstacle>", f"<obstacle>{cone(k, row)}</obstacle>")


def blocked(k: int) -> str:
    return OR(*[cell(b[0], k, row) for row, b in enumerate(BLOCK)])


def free(k: int) -> str:
    return NOT(blocked(k))


def touch_free(k: int) -> str:
    """no obstacle about to touch (o_touch) in direction k's 90-degree cone"""
    return NOT(cell("o_touch", k, 2))


def push_away(L: list, j: int, speed: str, near: str, *conds: str, jog: bool = True):
    """the rule that drives MARMOT straight away from an obstacle `near` in
    direction j (keep_clear, dodge), at `speed`, while every one of conds
    holds (the way out, ...)"""
    outs = {"speed": speed, "phy": NAMES[(j + S // 2) % S], **({"jog": "zero"} if jog else {})}
    rule(L, outs, AND(cell(near, j, 0), *conds))


def way(k: int, m: int) -> str:
    """how free direction k is for candidate m: reach_target, with NEAR_T,
    heeds only an obstacle about to touch once the target is t_close"""
    if m == 0 and NEAR_T:
        return OR(free(k), AND("<target>t_close</target>", touch_free(k)))
    return free(k)


def rule(lines: list, outs: dict, ante: str):
    lines.append("    <rule>")
    lines.append("      " + "".join(f"<{k}>{v}</{k}>" for k, v in outs.items()))
    lines.append("      " + ante)
    lines.append("    </rule>")


def turn(k: int) -> str:
    """the jog that turns the front towards direction k"""
    k %= S
    if not JOG or k == 0:
        return "zero"
    wide = "2" if JOG_WIDE and min(k, S - k) >= JOG_WIDE else ""
    return ("cw" if k <= S // 2 else "ccw") + wide


def speed_rules(L: list, k: int, far: list):
    """speed from the clearance ahead in direction k"""
    near = cell("o_near", k, 1)
    close = cell("o_close", k, 2)
    rule(L, {"speed": "fast"}, AND(*far, NOT(near)) if far else NOT(near))
    rule(L, {"speed": "medium"}, AND(*far, near, NOT(close)))
    rule(L, {"speed": "slow"}, AND(*far, close) if far else close)


def behaviour_name(m: int) -> str:
    if m == 0:
        return "reach_target"
    deg = f"{abs(m) * W:g}".replace(".", "_")
    return f"detour_{'cw' if m > 0 else 'ccw'}_{deg}"


def block_text() -> list:
    """The rules' header lines that say what blocks a direction."""
    parts = [f"within {b[0]} and in k's {b[4]:g}-degree cone" for b in BLOCK]
    text = "one obstacle is " + ", ".join(parts[:-1]) + ", or " + parts[-1] + "; *free* is NOT blocked."
    return textwrap.wrap(text, 76, initial_indent="     form. Direction k is *blocked* when ",
                         subsequent_indent="     ", break_on_hyphens=False, break_long_words=False)


def rules() -> str:
    L = HEAD + [
        "<!-- MARMOT behaviours (paper sections IV and V), in the paper's Table III",
        *block_text(),
        "     Each behaviour but go_on, keep_clear, back_off and dodge is one",
        "     candidate direction, an offset from the target's sector: its trigger",
        "     is how free that direction is,",
        "     its weight how much MARMOT prefers it. Arbitration is competitive:",
        "     the candidate with the highest weight x freedom alone drives, so two",
        "     ways round an obstacle are never averaged into the way through it.",
        "     Speed drops with the clearance ahead in the chosen direction. The",
        "     front turns towards the direction driven (jog), and go_on keeps",
        "     heading for the front while it is free: that holds a detour once",
        "     chosen instead of dithering between two. -->",
        "<rules>",
        f'  <blending desirability="{DESIRABILITY}" arbitration="competitive"/>']
    for m, w in candidates():
        what = "head for the target" if m == 0 else f"go {abs(m) * W:g} degrees {'clockwise' if m > 0 else 'anticlockwise'} of the target"
        L.append(f"  <!-- {behaviour_name(m)}: {what} while that way is free -->")
        L.append(f'  <behaviour name="{behaviour_name(m)}" weight="{w:g}">')
        L.append(f'    <trigger threshold="{THRESHOLD:g}" hysteresis="{HYST:g}">')
        ways = OR(*[AND(f"<target>{target_sector(t)}</target>", way(t * S // TARGET_SECTORS + m, m))
                    for t in range(TARGET_SECTORS)])
        if m == 0 and FLEE:
            ways = AND(ways, NOT(AND("<target>t_close</target>", f"<obstacle>{FLEE}</obstacle>")))
        if DODGE and (m == 0 or DODGE_ALL):
            ways = AND(ways, NOT(dodge_trigger()))
        L.append("      " + ways)
        L.append("    </trigger>")
        if m == 0:
            # the target's distance alone sets these speeds, whichever its
            # sector (one rule each, not one a sector: the board's flash)
            rule(L, {"speed": "stop"}, "<target>touch</target>")
            rule(L, {"speed": CLOSE_SPEED}, AND("<target>t_close</target>", NOT("<target>touch</target>")))
            rule(L, {"speed": "medium"}, "<target>t_near</target>")
        for t in range(TARGET_SECTORS):
            T = f"<target>{target_sector(t)}</target>"
            k = t * S // TARGET_SECTORS + m
            rule(L, {"phy": NAMES[k % S], "jog": turn(k)}, AND(T, way(k, m)))
            if m == 0:
                far = ["<target>t_far</target>", T]
            else:
                far = [T]
            speed_rules(L, k, far)
        L.append("  </behaviour>")
    if CLOSE_IN_W:
        L.append("  <!-- close_in: once the target is t_close, head for it unless an obstacle")
        L.append("       is about to touch that way (one beyond the target blocks nothing) -->")
        L.append(f'  <behaviour name="close_in" weight="{CLOSE_IN_W:g}">')
        L.append(f'    <trigger threshold="{THRESHOLD:g}" hysteresis="{HYST:g}">')
        L.append("      " + OR(*[AND(f"<target>{target_sector(t)}</target>", "<target>t_close</target>",
                                     touch_free(t * S // TARGET_SECTORS)) for t in range(TARGET_SECTORS)]))
        L.append("    </trigger>")
        rule(L, {"speed": "stop"}, "<target>touch</target>")
        for t in range(TARGET_SECTORS):
            k = t * S // TARGET_SECTORS
            T = f"<target>{target_sector(t)}</target>"
            rule(L, {"phy": NAMES[k], "jog": "zero"}, AND(T, touch_free(k)))
            rule(L, {"speed": "creep"}, AND(T, NOT("<target>touch</target>")))
        L.append("  </behaviour>")
    if GO_ON_W:
        ahead = [f"<target>{target_sector(t)}</target>" for t in (-1, 0, 1)]
        L.append("  <!-- go_on: keep heading for the front while it is free and the target")
        L.append("       lies within 120 degrees of it: the front turns towards the way")
        L.append("       driven, so it remembers a detour chosen and holds it -->")
        L.append(f'  <behaviour name="go_on" weight="{GO_ON_W:g}">')
        L.append(f'    <trigger threshold="{THRESHOLD:g}" hysteresis="{HYST:g}">')
        L.append("      " + AND(OR(*ahead), free(0)))
        L.append("    </trigger>")
        rule(L, {"phy": NAMES[0], "jog": "zero"}, free(0))
        speed_rules(L, 0, [])
        L.append("  </behaviour>")
    L.append("  <!-- keep_clear: when nothing better is free, an obstacle about to touch")
    L.append("       pushes MARMOT straight away from it, if " + ("that way is free" if KEEP_FREE == "free" else
             "no other obstacle is about to touch that way") + ": pushes")
    L.append("       from all sides would average to a direction that none of them")
    L.append("       gives (then no rule fires, and MARMOT, unsure, stops)" + (";" if SLIDE else " -->"))
    if SLIDE:
        L.append("       squeezed between two about opposite, it slides along them on the")
        L.append("       target's side instead, its pushes kept still -->")
    L.append(f'  <behaviour name="keep_clear" weight="{KEEP_W:g}">')
    L.append(f'    <trigger threshold="{THRESHOLD:g}" hysteresis="0">')
    if KEEP_TRIG == "push":
        L.append("      " + OR(*[AND(cell("o_touch", j, 0), free(j + S // 2)) for j in range(S)]))
    else:
        L.append(f"      <obstacle>{KEEP_DIST}</obstacle>")
    L.append("    </trigger>")
    if KEEP_SPIN and JOG:
        # turning the front changes what go_on sees: a way out it can take
        rule(L, {"jog": "cw"}, "<obstacle>o_touch</obstacle>")
    # squeezed, each push runs into the other obstacle: a weak one, its way out
    # only partly blocked, would still pull the slide's direction off
    still = [NOT(squeezed())] if SLIDE else []
    for j in range(S):
        way_out = free(j + S // 2) if KEEP_FREE == "free" else touch_free(j + S // 2)
        if KEEP_FAST_AT:
            push_away(L, j, KEEP_SPEED, KEEP_DIST, NOT(cell(KEEP_FAST_AT, j, 0)), way_out, *still)
            push_away(L, j, KEEP_FAST_SPEED, KEEP_FAST_AT, way_out, *still)
        else:
            push_away(L, j, KEEP_SPEED, KEEP_DIST, way_out, *still)
    if SLIDE:
        slide_rules(L)
    L.append("  </behaviour>")
    if BACK_OFF:
        back_off(L)
    if DODGE:
        dist, speed, w = DODGE
        L.append("  <!-- dodge: at the target, nothing to steer round; an obstacle coming near")
        L.append("       drives MARMOT straight away from it, where no other is about to touch -->")
        L.append(f'  <behaviour name="dodge" weight="{w:g}">')
        L.append(f'    <trigger threshold="{THRESHOLD:g}" hysteresis="0">')
        L.append("      " + dodge_trigger())
        L.append("    </trigger>")
        for j in range(S):
            push_away(L, j, speed, dist, touch_free(j + S // 2), jog=DODGE_JOG)
        L.append("  </behaviour>")
    L += ["</rules>", ""]
    return "\n".join(L)


def slide_rules(L: list):
    """keep_clear's slide (round 7, docs/navigation.md). Squeezed between an
    obstacle about to touch and another about opposite (150 degrees apart or
    more), both pushes run into the other obstacle and every direction within
    90 degrees of either is blocked, so before round 7 no rule fired and
    MARMOT, unsure, stopped for good. Sliding along the pair at right angles
    brings it closer to neither: take the tangent on the target's side (an
    obstacle straight away from the target names none, nor, since round 8,
    one straight towards it: SLIDE_TIE), where no third obstacle is about to touch
    (o_touch in the tangent's 60-degree cone) and none is in contact
    within 90 degrees of it (the tangent of a 60-degree sector can be 30
    degrees off). The obstacle's bearing is graded by the target's sectors,
    6 triangles that sum to 1, so the centroid of two neighbouring
    sectors' tangents follows it; the 12 cones overlap too much for that."""
    n, q = TARGET_SECTORS, S // 4
    # the 16-direction layout has no o_contact row (docs/navigation.md, *Two layouts*)
    contact = SLIDE_CONTACT and any(b[0] == "o_contact" for b in BLOCK)
    for s in range(n):
        j = s * S // n
        pair = AND("<obstacle>o_touch</obstacle>", f"<obstacle>{target_sector(s)}</obstacle>",
                   cell("o_touch", j + S // 2, 0))
        # the target's sector 60 or 120 degrees clockwise of the obstacle's: its
        # clockwise tangent; 240 or 300: its anticlockwise one; 180 (the obstacle
        # straight away from the target) and 0 (towards it): neither, the
        # neighbouring sectors' memberships decide (0 named the clockwise one
        # with SLIDE_TIE, also when the target was only partly in that sector)
        d = [(t * S // n - j) % S for t in range(n)]
        for side in (1, -1):
            k = j + side * q
            ts = [t for t in range(n) if d[t] != S // 2 and (d[t] != 0 or SLIDE_TIE) and (d[t] < S // 2) == (side == 1)]
            T = OR(*[f"<target>{target_sector(t)}</target>" for t in ts])
            guard = [NOT(cell("o_touch", k, 1))] + ([NOT(cell("o_contact", k, 2))] if contact else [])
            rule(L, {"speed": SLIDE, "phy": NAMES[k % S], "jog": "zero"}, AND(pair, T, *guard))


def back_off(L: list):
    """back_off (round 8, docs/navigation.md). With every candidate's way
    blocked (the target beyond a wall of obstacles, within 90 degrees
    either side), no candidate is triggered; keep_clear, if an obstacle is
    about to touch, weighs 0.2 x its degree, under min_activation for one
    100 mm off, so before round 8 no rule fired and MARMOT, unsure, stood
    there for good. back_off's trigger is how blocked the worst-off of the
    candidates is (the min over the 7 of each one's blocked, in the
    target's sector); it drives away from the target, 120-240 degrees off,
    where that way is free, until a candidate is free again. Its weight is
    low (0.15): above keep_clear's for an obstacle less than 75 % about to
    touch, below every candidate's once that one is half free."""
    w, speed, guard = BACK_OFF
    ms = [m for m, _ in candidates()]
    n = TARGET_SECTORS
    L.append("  <!-- back_off: every candidate's way blocked, drive away from the target")
    L.append("       where that way is free, until a candidate is free again -->")
    L.append(f'  <behaviour name="back_off" weight="{w:g}">')
    L.append(f'    <trigger threshold="{THRESHOLD:g}" hysteresis="0">')
    # nested two by two: a flat AND of 7 (16 directions: 13) ORs of cells
    # needs a stack of 6 + 4, and the OR of the sectors 5 more; nested, the
    # program keeps within 11 (the host's maximum is 16, mk/50-host.mk)
    L.append("      " + tree(OR, [tree(AND, [*[blocked(t * S // n + m) for m in ms], f"<target>{target_sector(t)}</target>"])
                                  for t in range(n)]))
    L.append("    </trigger>")
    back = range(MAX_OFFSET + 1, S - MAX_OFFSET)
    for t in range(n):
        T = f"<target>{target_sector(t)}</target>"
        for m in back:
            k = t * S // n + m
            ok = free(k) if guard == "free" else touch_free(k)
            rule(L, {"speed": speed, "phy": NAMES[k % S], "jog": "zero"}, AND(T, ok))
    L.append("  </behaviour>")


def squeezed() -> str:
    """a pair about to touch in the narrow cones (X_40) of two opposite directions"""
    return OR(*[AND(cell("o_touch", j, 0), cell("o_touch", j + S // 2, 0)) for j in range(S // 2)])


def dodge_trigger() -> str:
    return AND("<target>t_close</target>", f"<obstacle>{DODGE[0]}</obstacle>")


def main(argv) -> int:
    argv = list(argv)
    if len(argv) > 2 and argv[1] == "--directions":
        if argv[2] not in ("12", "16"):
            print(f"make_marmot_kb.py: error: --directions is 12 or 16, not '{argv[2]}'", file=sys.stderr)
            return 2
        use(int(argv[2]))
        del argv[1:3]
    out = Path(argv[1]) if len(argv) > 1 else ROOT / "knowledge" / "marmot"
    out.mkdir(parents=True, exist_ok=True)
    (out / "robot_input.xml").write_text(robot_input())
    (out / "robot_output.xml").write_text(robot_output())
    (out / "rules.xml").write_text(rules())
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
