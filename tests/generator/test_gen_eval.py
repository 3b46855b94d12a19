"""`robutt-gen eval` (the float reference evaluator) against values computed
by hand on bases/small and on variants of it.

Closed forms used in the comments (generator/robutt_gen/reference.py):
  trapeze(a,b,c,d) at x: 0 outside [a,d], 1 on [b,c], linear on the edges;
  untrapeze = 1 - trapeze; triangle(a,b,c) = trapeze(a,b,b,c).
  A symmetric triangle of half-width w clipped at h has area w*h*(2 - h) and
  its centroid at its centre. Centroid output = sum(area_i * centroid_i) /
  sum(area_i) over the clipped output sets (a sum, not a union).
  Height output = sum(h_i * centre_i) / sum(h_i).
  Desirability D = weight * trigger; scale: alpha = strength * D,
  clip: alpha = min(strength, D).
Sets of bases/small: distance close = trapeze(0,0,100,300), far =
trapeze(100,300,1000,1000); heading N = untrapeze(0,45,315,360), NE, E, W, NW
triangles of half-width 45, S = trapeze(90,135,225,270). speed: stop, slow,
fast triangles (w = 100) centred 0, 100, 300. phy: N (the wrapped triangle
-45,0,45), NE, E, S, W, NW triangles (w = 45). jog (height): left, zero,
right centred -15, 0, 15.
"""
from __future__ import annotations

import pytest

from genlib import SMALL, evaluate, variant
from robutt_gen import pipeline, reference
from robutt_gen.diag import Diagnostics

T, O = "target", "obstacle"
EPS = 1e-4  # outputs are printed with 4 decimals
DEG = 1e-6  # activations with 6


def probes(tmp, triggers, kb_subs=(), name="probe"):
    """Behaviours of weight 0 whose trigger degree (printed as activation)
    is the quantity under test; their rules add nothing to the outputs."""
    rules = ['<?xml version="1.0"?>', "<rules>"]
    for bname, (xml, attrs) in triggers.items():
        rules.append(f'  <behaviour name="{bname}" weight="0" {attrs}><trigger>{xml}</trigger>'
                     "<rule><speed>stop</speed><target>close</target></rule></behaviour>")
    rules.append("</rules>")
    return variant(tmp, name, subs=kb_subs, files={"rules.xml": "\n".join(rules) + "\n"})


# ---- fuzzification ---------------------------------------------------------
@pytest.mark.parametrize("dist,radius,close,far", [
    (0, 0, 1.0, 0.0),
    (100, 0, 1.0, 0.0),      # end of close's shoulder, foot of far
    (150, 0, 0.75, 0.25),    # (300 - 150) / 200; (150 - 100) / 200
    (200, 0, 0.5, 0.5),
    (299, 0, 0.005, 0.995),  # 1 / 200 from the foot
    (300, 0, 0.0, 1.0),
    (1000, 0, 0.0, 1.0),
    (1500, 0, 0.0, 1.0),     # beyond the domain: clamped to 1000
    (250, 50, 0.5, 0.5),     # clearance = 250 - 50 = 200
    (30, 50, 1.0, 0.0),      # inside the object: clearance clamped at 0
])
def test_trapezoid_edges_and_clearance(dist, radius, close, far, tmp_path):
    kb = probes(tmp_path, {"close": ("<target>close</target>", ""), "far": ("<target>far</target>", "")})
    out = evaluate(kb, [(T, dist, 0, radius)], tmp_path)
    assert out.activation["close"] == pytest.approx(close, abs=DEG)
    assert out.activation["far"] == pytest.approx(far, abs=DEG)


@pytest.mark.parametrize("heading,north,nw", [
    (0, 1.0, 0.0),
    (22.5, 0.5, 0.0),          # 1 - 22.5 / 45
    (45, 0.0, 0.0),
    (180, 0.0, 0.0),
    (315, 0.0, 1.0),
    (337.5, 0.5, 0.5),         # (337.5 - 315) / 45; NW: (360 - 337.5) / 45
    (359, 44 / 45, 1 / 45),
    (360, 1.0, 0.0),           # normalised to 0
    (-22.5, 0.5, 0.5),         # = 337.5
    (382.5, 0.5, 0.0),         # = 22.5
    (720, 1.0, 0.0),
])
def test_untrapeze_wraps_at_0_and_360(heading, north, nw, tmp_path):
    kb = probes(tmp_path, {"N": ("<target>N</target>", ""), "NW": ("<target>NW</target>", "")})
    out = evaluate(kb, [(T, 500, heading, 0)], tmp_path)
    assert out.activation["N"] == pytest.approx(north, abs=DEG)
    assert out.activation["NW"] == pytest.approx(nw, abs=DEG)


# ---- operators --------------------------------------------------------------
TWO_CLASSES = {
    "and_min": ("<and><target>close</target><obstacle>close</obstacle></and>", 'tnorm="min"'),
    "and_product": ("<and><target>close</target><obstacle>close</obstacle></and>", 'tnorm="product"'),
    "and_lukasiewicz": ("<and><target>close</target><obstacle>close</obstacle></and>", 'tnorm="lukasiewicz"'),
    "or_max": ("<or><target>close</target><obstacle>close</obstacle></or>", 'tconorm="max"'),
    "or_probsum": ("<or><target>close</target><obstacle>close</obstacle></or>", 'tconorm="probsum"'),
    "or_bounded": ("<or><target>close</target><obstacle>close</obstacle></or>", 'tconorm="bounded"'),
    "not": ("<not><target>close</target></not>", ""),
}


@pytest.mark.parametrize("t_dist,o_dist,expect", [
    # x = target close = 0.75, y = obstacle close = 0.5
    (150, 200, dict(and_min=0.5, and_product=0.375, and_lukasiewicz=0.25,       # .75+.5-1
                    or_max=0.75, or_probsum=0.875, or_bounded=1.0, **{"not": 0.25})),  # .75+.5-.375
    # x = 0.25, y = 0.5: the bounded sum does not saturate, Lukasiewicz AND is 0
    (250, 200, dict(and_min=0.25, and_product=0.125, and_lukasiewicz=0.0,
                    or_max=0.5, or_probsum=0.625, or_bounded=0.75, **{"not": 0.75})),
])
def test_behaviour_tnorms_and_tconorms(t_dist, o_dist, expect, tmp_path):
    """Cells of two classes are combined by the behaviour's operators."""
    kb = probes(tmp_path, TWO_CLASSES)
    out = evaluate(kb, [(T, t_dist, 0, 0), (O, o_dist, 0, 0)], tmp_path)
    for name, value in expect.items():
        assert out.activation[name] == pytest.approx(value, abs=DEG), name


@pytest.mark.parametrize("tnorm,tconorm,cell,lone", [
    # cell: one target, close 0.5 (clearance 200) AND N 0.75 (heading 11.25)
    # lone: two targets, close 0.5 and 0.25, OR over the objects
    ("min", "max", 0.5, 0.5),
    ("product", "probsum", 0.375, 0.625),      # .5*.75; .5+.25-.125
    ("lukasiewicz", "bounded", 0.25, 0.75),    # .5+.75-1; .5+.25
])
def test_kb_operators_inside_map_cells(tnorm, tconorm, cell, lone, tmp_path):
    kb_subs = [("kb.xml", 'tnorm="min" tconorm="max"', f'tnorm="{tnorm}" tconorm="{tconorm}"')]
    kb = probes(tmp_path, {"cell": ("<and><target>close</target><target>N</target></and>", "")},
                kb_subs, name="cell")
    out = evaluate(kb, [(T, 200, 11.25, 0)], tmp_path)
    assert out.activation["cell"] == pytest.approx(cell, abs=DEG)
    kb = probes(tmp_path, {"lone": ("<target>close</target>", "")}, kb_subs, name="lone")
    out = evaluate(kb, [(T, 200, 0, 0), (T, 250, 90, 0)], tmp_path)
    assert out.activation["lone"] == pytest.approx(lone, abs=DEG)


# ---- object maps --------------------------------------------------------------
def test_map_cell_takes_both_degrees_from_one_object(tmp_path):
    """One obstacle close but east, one far but north: 'close AND N' is the
    OR over obstacles of each one's own AND, max(min(1, 0), min(0, 1)) = 0,
    not min(max close, max N) = 1. Both avoid rules read 0; seek sees no
    target. Nothing fires, so every output takes its default (the stop)."""
    objs = [(O, 50, 90, 0), (O, 800, 0, 0)]
    out = evaluate(SMALL, objs, tmp_path)
    assert out.activation["avoid"] == pytest.approx(1.0)   # lone 'close': OR over obstacles
    assert out.active == {"seek": True, "avoid": True}
    assert out.rules_evaluated == 9
    assert out.status == "defaulted" and out.defaults == ["jog", "phy", "speed"]
    assert out.value == {"speed": 0.0, "phy": 0.0, "jog": 0.0}
    kb = pipeline.load(SMALL, Diagnostics())[0]
    res = reference.Evaluator(kb).evaluate([reference.Obj(*o) for o in objs])
    assert res.rule_strength[7] == 0.0
    # the same close obstacle moved north: now its own degrees are 1 and 1,
    # rule 1 of avoid fires at 1 * D(1): slow, S, zero alone
    out = evaluate(SMALL, [(O, 50, 0, 0), (O, 800, 0, 0)], tmp_path)
    assert out.status == "ok"
    assert out.value == {"speed": pytest.approx(100.0, abs=EPS), "phy": pytest.approx(180.0, abs=EPS),
                         "jog": pytest.approx(0.0, abs=EPS)}


def test_predicates_under_different_operators_are_separate_cells(tmp_path):
    """Obstacle A: close 0.75 (150), N 0.5 (22.5); B: close 0.25 (250), N 1 (0)."""
    kb = probes(tmp_path, {
        # one cell: max(min(.75, .5), min(.25, 1)) = 0.5
        "cell": ("<and><obstacle>close</obstacle><obstacle>N</obstacle></and>", ""),
        # close and N are in different operators: min(max(.75,.25), max(max(.5,1), 0)) = 0.75
        "split": ("<and><obstacle>close</obstacle><or><obstacle>N</obstacle><obstacle>S</obstacle></or></and>", ""),
        # lone predicates: OR over objects
        "lone_N": ("<obstacle>N</obstacle>", ""),
        "not_close": ("<not><obstacle>close</obstacle></not>", ""),   # 1 - 0.75
    })
    out = evaluate(kb, [(O, 150, 22.5, 0), (O, 250, 0, 0)], tmp_path)
    assert out.activation == pytest.approx({"cell": 0.5, "split": 0.75, "lone_N": 1.0, "not_close": 0.25}, abs=DEG)


# ---- triggering ---------------------------------------------------------------
def test_threshold_skips_rules(tmp_path):
    """avoid: threshold 0.5 on 'obstacle close'. At 250 mm close is 0.25:
    avoid is off and its two rules are not evaluated (7 of 9)."""
    out = evaluate(SMALL, [(O, 250, 0, 0)], tmp_path)
    assert out.activation["avoid"] == pytest.approx(0.25, abs=DEG)
    assert out.active == {"seek": True, "avoid": False}
    assert out.rules_evaluated == 7
    out = evaluate(SMALL, [(O, 200, 0, 0)], tmp_path)   # 0.5 >= 0.5: on
    assert out.active["avoid"] and out.rules_evaluated == 9


def test_hysteresis_keeps_a_running_behaviour_on():
    """Once on, avoid stays on down to 0.5 - 0.25 = 0.25."""
    kb = pipeline.load(SMALL, Diagnostics())[0]
    ev = reference.Evaluator(kb)
    at = lambda d, prev: ev.evaluate([reference.Obj(O, d, 0, 0)], prev_active=prev)  # noqa: E731
    assert not at(250, None).active["avoid"]                    # 0.25, off
    assert at(250, {"avoid": True}).active["avoid"]             # 0.25 >= 0.25, stays on
    assert not at(260, {"avoid": True}).active["avoid"]         # 0.20 < 0.25, off
    assert at(260, {"avoid": True}).rules_evaluated == 7


# ---- blending -------------------------------------------------------------------
# ENV1: target far (500 mm) at 22.5 deg: far 1, N 0.5, NE 0.5, so seek's
# rules 1 and 2 have strength 0.5 and D(seek) = 0.5 * 1. Obstacle close
# (50 mm) dead ahead: avoid's trigger 1, D = 1, its rule 1 strength 1.
ENV1 = [(T, 500, 22.5, 0), (O, 50, 0, 0)]


def test_desirability_scale(tmp_path):
    """scale: seek's sets at 0.5 * 0.5 = 0.25; avoid's at 1.
    speed: slow h=1 area 100, fast h=.25 area 100*.25*1.75 = 43.75
           (100*100 + 43.75*300) / 143.75 = 160.8696
    phy:   S h=1 area 45 at 180, N and NE h=.25 area 19.6875 at 0 and 45;
           mean direction ~129 deg, nearest set centre E (90): window
           (-90, 270], (45*180 + 19.6875*45) / 84.375 = 106.5
    jog:   zero = max(1, .25) = 1 at 0, right .25 at 15: 3.75 / 1.25 = 3"""
    out = evaluate(SMALL, ENV1, tmp_path)
    assert out.value == pytest.approx({"speed": 160.8696, "phy": 106.5, "jog": 3.0}, abs=EPS)
    assert out.status == "ok" and out.rules_evaluated == 9


def test_desirability_clip(tmp_path):
    """clip: seek's sets at min(0.5, 0.5) = 0.5.
    speed: fast area 100*.5*1.5 = 75: (10000 + 22500) / 175 = 185.7143
    phy:   N, NE area 45*.5*1.5 = 33.75; mean direction ~62, nearest NE (45):
           window (-135, 225], (45*180 + 33.75*45) / 112.5 = 85.5
    jog:   (0*1 + 15*.5) / 1.5 = 5"""
    kb = variant(tmp_path, "clip", subs=[("rules.xml", 'desirability="scale"', 'desirability="clip"')])
    out = evaluate(kb, ENV1, tmp_path)
    assert out.value == pytest.approx({"speed": 185.7143, "phy": 85.5, "jog": 5.0}, abs=EPS)


def test_competitive_winner_takes_all(tmp_path):
    kb = variant(tmp_path, "comp", subs=[("rules.xml", 'arbitration="cooperative"', 'arbitration="competitive"')])
    # D(avoid) = 1 > D(seek) = 0.5: avoid alone, seek's 7 rules not evaluated;
    # only slow / S / zero at 1: speed 100, phy 180, jog 0
    out = evaluate(kb, ENV1, tmp_path)
    assert out.active == {"seek": False, "avoid": True}
    assert out.rules_evaluated == 2
    assert out.value == pytest.approx({"speed": 100.0, "phy": 180.0, "jog": 0.0}, abs=EPS)
    # tie: obstacle at 200 mm, close 0.5 = threshold, D(avoid) = 0.5 = D(seek):
    # the first behaviour wins. Target far dead ahead: rule 1 at 1 * .5:
    # fast / N / zero alone: 300, 0, 0
    out = evaluate(kb, [(T, 500, 0, 0), (O, 200, 0, 0)], tmp_path)
    assert out.active == {"seek": True, "avoid": False}
    assert out.rules_evaluated == 7
    assert out.value == pytest.approx({"speed": 300.0, "phy": 0.0, "jog": 0.0}, abs=EPS)
    # the same scene, cooperative: avoid adds slow at min(.5, 1) * .5 = .25:
    # (43.75*100 + 75*300) / 118.75 = 226.3158
    out = evaluate(SMALL, [(T, 500, 0, 0), (O, 200, 0, 0)], tmp_path)
    assert out.rules_evaluated == 9
    assert out.value["speed"] == pytest.approx(226.3158, abs=EPS)


# ---- defuzzification ----------------------------------------------------------------
def test_circular_centroid_ne_plus_nw_is_north(tmp_path):
    """Two far targets at 45 and 315: NE and NW at 0.5 each. Their linear
    mean would be 180 (straight back); the circular centroid is 0."""
    out = evaluate(SMALL, [(T, 500, 45, 0), (T, 500, 315, 0)], tmp_path)
    assert out.value == pytest.approx({"speed": 300.0, "phy": 0.0, "jog": 0.0}, abs=EPS)


def test_circular_centroid_unequal_and_height(tmp_path):
    """Target 1 at 45, 200 mm: far .5, close .5; target 2 at 315, 500 mm.
    seek: NE rule .5 -> .25, NW rule 1 -> .5, stop rule (close .5) -> .25.
    phy: NE area 45*.25*1.75 = 19.6875, NW area 45*.5*1.5 = 33.75; mean
         direction ~ -15, nearest N: NW unwraps to -45:
         45 * (19.6875 - 33.75) / 53.4375 = -11.8421 -> 348.1579
    speed: stop area 100*.25*1.75 = 43.75 at 0, fast h .5 area 75 at 300:
         22500 / 118.75 = 189.4737
    jog (height): right .25 at 15, left .5 at -15, zero .25 at 0:
         (3.75 - 7.5) / 1 = -3.75"""
    out = evaluate(SMALL, [(T, 200, 45, 0), (T, 500, 315, 0)], tmp_path)
    assert out.value == pytest.approx({"speed": 189.4737, "phy": 348.1579, "jog": -3.75}, abs=EPS)


def test_opposite_sets_that_cancel_are_near_a_decision():
    """E at 1.0 against W at 0.997 (found by hypothesis): a triangle's
    clipped area is flat near its top (the centroid weights differ by 9e-6
    of either), so the directions cancel within the runtime's rounding; the
    fixed-point runtime, which then takes another window, found 0 where
    the mean about E is 90. The reference says: near a decision (not
    compared). With W at 0.5 the direction is clear: E, 90, not near."""
    kb, _robot, _fp = pipeline.load(SMALL, Diagnostics())
    phy = next(v for v in kb.outputs if v.name == "phy")
    e, w = (next(s for s in phy.sets if s.name == n) for n in ("E", "W"))
    assert reference.defuzzify(phy, [(e, 1.0), (w, 0.997)])[1] is True
    value, amb = reference.defuzzify(phy, [(e, 1.0), (w, 0.5)])
    assert amb is False and value == pytest.approx(90.0, abs=EPS)
    # at equal weight they cancel: no mean direction, unsure (the runtime's
    # NO_WINDOW), and a decision edge
    assert reference.defuzzify(phy, [(e, 1.0), (w, 1.0)]) == (None, True)


def test_directions_that_cancel_are_unsure(tmp_path):
    """A target at 90 and one at 270, both at the same distance: reach's
    E and W fire at the same degree, the weighted directions cancel, so
    eval (the reference) calls phy unsure, and speed, following the
    direction, takes the stop too; as the runtime does (rb_defuzz.c)."""
    out = evaluate(SMALL, [(T, 600, 90, 0), (T, 600, 270, 0)], tmp_path)
    assert "phy" in out.defaults and "speed" in out.defaults
    assert out.value["speed"] == 0.0


def test_height_with_singletons(tmp_path):
    """jog as singletons at -20, 0, 20 (height only): same heights as above,
    (.25*20 - .5*20) / 1 = -5."""
    jog = ("<left><type>singleton</type><a>-20</a></left>\n    <zero><type>singleton</type><a>0</a></zero>\n"
           "    <right><type>singleton</type><a>20</a></right>")
    old = ("<left><type>triangle</type><a>-30</a><b>-15</b><c>0</c></left>\n"
           "    <zero><type>triangle</type><a>-15</a><b>0</b><c>15</c></zero>\n"
           "    <right><type>triangle</type><a>0</a><b>15</b><c>30</c></right>")
    kb = variant(tmp_path, "single", subs=[("robot_output.xml", old, jog)])
    out = evaluate(kb, [(T, 200, 45, 0), (T, 500, 315, 0)], tmp_path)
    assert out.value["jog"] == pytest.approx(-5.0, abs=EPS)


@pytest.mark.parametrize("dist,speed,defaults", [
    (290, 0.0, ["jog", "phy", "speed"]),   # close .05 < .0625: default (stop)
    (287.5, 300.0, ["jog"]),               # close .0625 = min_activation: fires
    (280, 300.0, ["jog"]),                 # close .1: fires, fast alone
])
def test_min_activation_gives_the_default(dist, speed, defaults, tmp_path):
    # speed and phy come from the same rule: with no direction the speed
    # would be forced to the stop (test_no_direction_forces_the_stop)
    rules = ('<?xml version="1.0"?>\n<rules><behaviour name="only">'
             "<rule><speed>fast</speed><phy>N</phy><target>close</target></rule></behaviour></rules>\n")
    kb = variant(tmp_path, "minact", files={"rules.xml": rules})
    out = evaluate(kb, [(T, dist, 0, 0)], tmp_path)
    assert out.value["speed"] == pytest.approx(speed, abs=EPS)
    assert out.defaults == defaults and out.status == "defaulted"


def test_no_direction_forces_the_stop(tmp_path):
    # speed fires (close .1 -> fast at 300 mm/s) but no rule names phy: the
    # robot must not drive off towards phy's default, so speed is the stop
    rules = ('<?xml version="1.0"?>\n<rules><behaviour name="only">'
             "<rule><speed>fast</speed><target>close</target></rule></behaviour></rules>\n")
    kb = variant(tmp_path, "nodir", files={"rules.xml": rules})
    out = evaluate(kb, [(T, 280, 0, 0)], tmp_path)
    assert out.value["speed"] == 0.0
    assert out.defaults == ["jog", "phy", "speed"] and out.status == "defaulted"


def test_no_objects_is_a_safe_stop(tmp_path):
    out = evaluate(SMALL, [], tmp_path)
    assert out.value == {"speed": 0.0, "phy": 0.0, "jog": 0.0}
    assert out.status == "defaulted"
    assert out.activation == {"seek": 1.0, "avoid": 0.0}


def test_eval_output_text(tmp_path):
    """The whole output file for ENV1, checked by hand once (again for the
    fired rules, issue 22)."""
    out = evaluate(SMALL, ENV1, tmp_path)
    assert out.text == (
        '<?xml version="1.0"?>\n<output>\n  <speed>160.8696</speed>\n  <phy>106.5000</phy>\n'
        "  <jog>3.0000</jog>\n  <status>ok</status>\n"
        '  <behaviour name="seek" activation="1.000000" active="true"/>\n'
        '  <behaviour name="avoid" activation="1.000000" active="true"/>\n'
        "  <rules_evaluated>9</rules_evaluated>\n"
        # the fired rules as robutt-sim prints them (issue 22): seek's 1 and
        # 2 (far 1 AND N / NE 0.5 at 22.5 deg), avoid's first, the 8th
        # <rule> of the file (close 1 AND N 1 dead ahead)
        '  <fired rule="1" at="rules.xml:7" strength="0.500000"/>\n'
        '  <fired rule="2" at="rules.xml:9" strength="0.500000"/>\n'
        '  <fired rule="8" at="rules.xml:24" strength="1.000000"/>\n</output>\n')
