"""The corpus of broken knowledge bases (tests/generator/broken/<case>/).

Each case is a full copy of bases/small with one defect (several_defects has
five). `robutt-gen build` must print exactly the listed diagnostics - file,
line and message - and no other error, exit with 2, print no traceback, and
leave the output folder as it was. Messages are written out in full here:
a changed message or line is a changed user interface and must be
reviewed. Line numbers were checked by hand against the case's files.
"""
from __future__ import annotations

import os

import pytest

from genlib import BROKEN, SMALL, WARNINGS, robutt_gen, variant

SETS_IN = "E, N, NE, NW, S, W, close, far"
LAUGHS = "DOCTYPE is not allowed: knowledge files never use DTDs or entities"

WHEELS = ("4 <wheel> elements in <wheels>: Robutt drives three omniwheels (a three-wheel holonomic base, "
          "one CiA 402 drive each), so robot.xml lists exactly three")

CASES = {
    # -- robot description ---------------------------------------------------
    "unsupported_wheel_layout": [f"robot.xml:13: error: {WHEELS}"],
    # -- names ------------------------------------------------------------
    "undefined_set": [
        f"rules.xml:8: error: input set 'farr' is not defined (defined: {SETS_IN}; did you mean 'far'?)"],
    "undefined_class": [
        "rules.xml:8: error: 'targt' is not an object class or operator "
        "(defined: and, not, obstacle, or, target; did you mean 'target'?)"],
    "undefined_output_set": [
        "rules.xml:19: error: output 'speed' has no set 'stopp' (defined: fast, slow, stop; did you mean 'stop'?)"],
    "undefined_output": [
        "rules.xml:19: error: 'sped' is neither an output variable nor an object class "
        "(defined: jog, obstacle, phy, speed, target; did you mean 'speed'?)"],
    "undeclared_variable": [
        "robot_input.xml:2: error: variable 'heading' declared in undeclared_variable/kb.xml has no sets in <robot_input>",
        "robot_input.xml:7: error: variable 'headin' is not declared in undeclared_variable/kb.xml "
        "(defined: distance, heading; did you mean 'heading'?)"],
    "duplicate_set": [
        "robot_input.xml:5: error: duplicate set 'close' in variable 'distance' (first defined at line 4)"],
    "duplicate_variable": [
        "kb.xml:16: error: duplicate input variable 'distance' (first defined at line 15)"],
    "duplicate_variable_in_sets": [
        "robot_input.xml:15: error: duplicate variable 'distance' (first at line 3)"],
    "duplicate_class": [
        "kb.xml:13: error: duplicate class 'target' (first defined at line 11)"],
    "duplicate_behaviour": [
        "rules.xml:22: error: duplicate behaviour 'seek' (first defined at line 6)"],
    "shared_set_name": [
        "robot_input.xml:10: error: set name 'close' is used by input variables 'distance' and 'heading'; "
        "predicates name sets only, so input set names must be unique (first at line 4)"],
    # -- the robot's safety envelope (bases/small with MARMOT's robot.xml) ---
    "envelope_unknown_class": [
        "robot.xml:100: error: envelope: obstacle class 'wall' is not a class of the knowledge base "
        "(its classes: target, obstacle)",
        "robot.xml:101: error: envelope: obstacle class 'obstacle' is listed twice (first at line 99)"],
    "envelope_arithmetic": [
        "robot.xml:97: error: envelope: robot_radius + margin above 1 km",
        "robot.xml:99: error: envelope: speed limit 2000 mm/s with deceleration 900000 mm/s^2 is beyond the "
        "envelope's 32-bit arithmetic (keep (sqrt(2) speed + 2 deceleration * period)^2 below 2^32 in Q4)",
        "robot.xml:99: warning: envelope deceleration 900000 mm/s^2 is above the ramp's 1000: the ramp itself "
        "never brakes that hard"],
    "envelope_tiny_deceleration": [
        "robot.xml:99: error: envelope deceleration 0.001 mm/s^2 is below one Q4 step per control period"],
    # -- sets ---------------------------------------------------------------
    "too_many_breakpoints": [  # one variable, 64 sets, 256 distinct points
        "kb.xml:15: error: input variable 'distance' has 256 distinct set breakpoints; the limit is 255"],
    "set_outside_domain": [
        "robot_input.xml:5: error: set 'far' [100, 1200] lies outside the domain of 'distance' [0, 1000]"],
    "tables_beyond_16_bits": [
        "kb.xml:5: error: the input sets' lookup tables take 39633 entries; table format 4 reads at most 32767: "
        "lower limits@resolution, or use fewer distinct set shapes"],
    "table_far_into_domain": [
        "kb.xml:13: error: input variable 'distance': a set's table starts 118000 steps into the domain; "
        "table format 4 reads at most 32768: narrow the domain, or put the sets' corners on a coarser grid",
        "kb.xml:13: warning: variable 'distance': no set is above 0 in [0, 59000]"],
    "points_not_ascending": [
        "robot_input.xml:4: error: set 'close': points 0, 0, 300, 100 are not in ascending order"],
    "zero_width_set": [
        "robot_input.xml:4: error: set 'close' has zero width; use a singleton"],
    "unknown_set_type": [
        "robot_input.xml:9: error: set 'NE': unknown type 'triangel' "
        "(defined: singleton, trapeze, triangle, untrapeze; did you mean 'triangle'?)"],
    "missing_point": [
        "robot_input.xml:10: error: set 'E': missing point <c> of a triangle"],
    "foreign_point": [
        "robot_input.xml:10: error: set 'E': <d> is not a point of a triangle (it takes a, b, c)"],
    "missing_type": [
        "robot_input.xml:10: error: set 'E' has no <type> (one of trapeze, untrapeze, triangle, singleton)"],
    "min_not_below_max": [
        "kb.xml:15: error: variable 'distance': min 1000 must be below max 0"],
    "default_outside_domain": [
        "kb.xml:19: error: variable 'speed': default 500 is outside its domain [-100, 400]"],
    # -- behaviours ---------------------------------------------------------
    "threshold_outside": ["rules.xml:23: error: trigger threshold 1.5 is outside [0, 1]"],
    "weight_outside": ["rules.xml:6: error: behaviour weight -0.1 is outside [0, 1]"],
    "hysteresis_outside": ["rules.xml:23: error: trigger hysteresis -0.25 is outside [0, 1]"],
    "hysteresis_above_threshold": [
        "rules.xml:23: error: behaviour 'avoid': hysteresis 0.75 is larger than the threshold 0.5"],
    # -- rules --------------------------------------------------------------
    "consequent_or": ["rules.xml:19: error: consequent with <or>: consequents are combined with AND only"],
    "consequent_not": ["rules.xml:19: error: consequent with <not>: consequents are combined with AND only"],
    "consequent_or_then": ["rules.xml:20: error: consequent with <or>: consequents are combined with AND only"],
    "output_named_twice": [
        "rules.xml:19: error: rule names output 'speed' twice ('stop' and 'slow'): a rule gives each output at most one set"],
    "output_in_antecedent": [
        "rules.xml:20: error: output 'phy' inside an antecedent: a consequent stands directly in <rule> "
        "and is combined with AND only"],
    "no_consequent": [
        "rules.xml:19: error: rule has no consequent (name at least one output: speed, phy, jog)"],
    "two_antecedents": [
        "rules.xml:19: error: rule holds 2 antecedents; it takes exactly one (combine them with <and> or <or>)"],
    "and_one_operand": ["rules.xml:20: error: <and> takes at least two operands, found 1"],
    "not_two_operands": ["rules.xml:20: error: <not> takes exactly one operand, found 2"],
    "and_same_variable_twice": [
        "rules.xml:8: error: <and> names target distance twice ('far' and 'close'): "
        "one map cell holds one set of each variable of the same object"],
    "nesting_too_deep": ["rules.xml:20: error: antecedent nests deeper than 16 levels"],
    "stack_too_deep": [
        "rules.xml:22: error: antecedent needs a program stack of 17 entries; the limit is 16 "
        "(RB_CFG_MAX_STACK of robutt-sim): nest a long <and> or <or> in smaller ones",
        "rules.xml:26: error: behaviour 'avoid': the trigger needs a program stack of 18 entries; the limit is 16 "
        "(RB_CFG_MAX_STACK of robutt-sim): nest a long <and> or <or> in smaller ones"],
    # -- outputs ------------------------------------------------------------
    "untrapeze_linear_output": [
        "kb.xml:19: warning: variable 'speed': no set is above 0 in [100, 200]",
        "robot_output.xml:5: error: output set 'slow': an untrapeze needs a circular output; 'speed' is linear"],
    "singleton_centroid": [
        "kb.xml:19: warning: variable 'speed': no set is above 0 in [100, 200]",
        "robot_output.xml:5: error: output set 'slow' is a singleton, which has no area: "
        "use defuzzifier=\"height\" for 'speed'"],
    "output_domain_too_wide": [
        "kb.xml:19: error: output 'speed': domain [-100, 70000] reaches past +-65536; "
        "the runtime's fixed-point moments hold no more (RB_KB_MAX_OUT_Q4)",
        "kb.xml:19: warning: variable 'speed': no set is above 0 in [400, 70000]"],
    "circular_half_turn": [
        "robot_output.xml:12: error: output set 'S' spans half a turn or more; "
        "a circular output's sets must be narrower than 180"],
    # -- numbers ------------------------------------------------------------
    "non_numeric": ["robot_input.xml:10: error: set 'E' point c: '13S' is not a number"],
    "non_finite_inf": ["robot_input.xml:10: error: set 'E' point c: 'inf' is not a finite number"],
    "non_finite_nan": ["rules.xml:6: error: behaviour weight: 'NaN' is not a finite number"],
    # -- XML and schema -----------------------------------------------------
    "malformed_xml": [
        "robot_output.xml:20: error: malformed XML: Opening and ending tag mismatch: zero line 18 and jog, line 20, column 9"],
    "billion_laughs": [f"robot_input.xml:2: error: {LAUGHS}"],
    "xxe": [f"robot_input.xml:2: error: {LAUGHS}"],
    "external_dtd": [f"rules.xml:2: error: {LAUGHS}"],
    "undefined_entity": [
        "rules.xml:6: error: malformed XML: entities are not allowed (Entity 'half' not defined, line 6, column 45)"],
    "schema_bad_enum": [
        "kb.xml:8: error: schema: Element 'operators', attribute 'tnorm': [facet 'enumeration'] "
        "The value 'avg' is not an element of the set {'min', 'product', 'lukasiewicz'}."],
    "schema_missing_attr": [
        "kb.xml:15: error: schema: Element 'variable': The attribute 'min' is required but missing."],
    # -- files --------------------------------------------------------------
    "missing_kb_xml": [
        "kb.xml: error: no kb.xml: a knowledge base is a folder with a kb.xml manifest"],
    "missing_rules_file": [
        "kb.xml:23: error: <rules file=\"rule.xml\">: no such file in the knowledge base folder"],
    "missing_input_file": [
        "kb.xml:14: error: <inputs file=\"robot_inputs.xml\">: no such file in the knowledge base folder"],
    "file_outside_folder": [  # a base reads nothing outside its folder
        "kb.xml:23: error: <rules file=\"../../../../etc/passwd\">: the path leaves the knowledge base folder"],
    "file_absolute": [
        "kb.xml:14: error: <inputs file=\"/etc/passwd\">: the path leaves the knowledge base folder"],
    "file_symlink_outside": [  # robot_input.xml -> ../../bases/small/robot_input.xml
        "kb.xml:14: error: <inputs file=\"robot_input.xml\">: the path leaves the knowledge base folder"],
    "robot_directory": [  # was a raw "[Errno 21]" and exit 1
        "robot.xml: error: cannot read file: Is a directory"],
    # -- what reaches C and XML ---------------------------------------------
    "file_name_markup": [  # RB_KB_RULES_FILE goes into the trace's <fired at="...">
        "kb.xml:23: error: <rules file=\"r&d<1>.xml\">: a file name holds only letters, digits and _ - . / "
        "(it is written into C strings and XML)"],
    "file_name_quote": [
        "kb.xml:18: error: <outputs file=\"out\"put.xml\">: a file name holds only letters, digits and _ - . / "
        "(it is written into C strings and XML)"],
    "case_collision_class": [
        "kb.xml:13: error: class 'Target' and 'target' are one name in C (RB_KB_CLASS_TARGET): "
        "names must differ in more than case"],
    "case_collision_output": [
        "kb.xml:22: error: output 'JOG' and 'jog' are one name in C (RB_KB_OUT_JOG): "
        "names must differ in more than case"],  # a singleton output warns of no gap (issue 22)
    "case_collision_behaviour": [
        "rules.xml:29: error: behaviour 'Seek' and 'seek' are one name in C (RB_KB_BEH_SEEK): "
        "names must differ in more than case"],
    "max_objects_255": [  # 255 passed here and stopped the C build at rb_envlink.h's #error
        "kb.xml:9: error: limits max_objects 255 must be a whole number in 1..254 "
        "(the objects one CAN snapshot carries)"],
    # -- all of them at once ------------------------------------------------
    "several_defects": [
        "kb.xml:13: error: duplicate class 'obstacle' (first defined at line 12)",
        "robot_input.xml:10: error: set 'E' point c: '1e999' is not a finite number",
        "robot_output.xml:5: error: duplicate set 'stop' in variable 'speed' (first defined at line 4)",
        "rules.xml:8: error: input set 'NNE' is not defined (defined: N, NE, NW, S, W, close, far; did you mean 'NE'?)",
        "rules.xml:23: error: trigger threshold 2 is outside [0, 1]"],
}


def test_corpus_is_complete():
    on_disk = sorted(p.name for p in BROKEN.iterdir() if p.is_dir())
    assert on_disk == sorted(CASES), "every broken/<case> has its expectation here, and back"
    assert len(CASES) >= 30


def _sentinel(out):
    out.mkdir()
    keep = out / "robutt_kb.h"
    keep.write_text("/* an older build: must survive a failed one */\n")
    os.utime(keep, (1_000_000_000, 1_000_000_000))
    return keep


@pytest.mark.parametrize("case", sorted(CASES))
def test_broken_base(case, tmp_path):
    out = tmp_path / "out"
    keep = _sentinel(out)
    res = robutt_gen("build", case, "-o", out, cwd=BROKEN)
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr
    lines = res.stderr.splitlines()
    n_err = sum(1 for x in CASES[case] if ": error: " in x)
    assert lines[-1] == f"robutt-gen: {n_err} error{'s' if n_err != 1 else ''}; nothing written"
    assert lines[:-1] == [f"{case}/{x}" for x in CASES[case]]
    # nothing written, nothing left half-written, the old file untouched
    assert sorted(p.name for p in out.iterdir()) == ["robutt_kb.h"]
    assert keep.read_text() == "/* an older build: must survive a failed one */\n"
    assert keep.stat().st_mtime == 1_000_000_000
    assert res.stdout == ""


@pytest.mark.parametrize("case", ["undefined_set", "several_defects", "xxe"])
def test_check_agrees_with_build_and_creates_nothing(case, tmp_path):
    res = robutt_gen("check", case, cwd=BROKEN)
    assert res.returncode == 2
    assert res.stderr.splitlines()[:-1] == [f"{case}/{x}" for x in CASES[case]]
    out = tmp_path / "never"
    assert robutt_gen("build", case, "-o", out, cwd=BROKEN).returncode == 2
    assert not out.exists(), "a failed build must not even create the output folder"


def test_depth_16_is_accepted(tmp_path):
    """The limit is 16 levels: the antecedent element itself is level 1, so
    15 <not> around a predicate is the deepest accepted tree."""
    deep = "<not>" * 15 + "<target>close</target>" + "</not>" * 15
    kb = variant(tmp_path, "deep16", subs=[("rules.xml", "<target>close</target></rule>", deep + "</rule>")])
    res = robutt_gen("check", kb)
    assert res.returncode == 0, res.stderr


def test_stack_16_is_accepted_and_sized(tmp_path):
    """A flat <or> of 16 predicates needs 16 stack entries, the most
    robutt-sim holds: accepted, and the generated RB_KB_MAX_STACK is 16
    (one more predicate is stack_too_deep)."""
    wide = "<or>" + "<target>close</target>" * 16 + "</or>"
    kb = variant(tmp_path, "wide16", subs=[("rules.xml", "<target>close</target></rule>", wide + "</rule>")])
    out = tmp_path / "gen"
    res = robutt_gen("build", kb, "-o", out)
    assert res.returncode == 0, res.stderr
    assert "#define RB_KB_MAX_STACK 16\n" in (out / "robutt_kb.h").read_text()


def test_consequent_and_of_outputs_is_accepted(tmp_path):
    """<and> of outputs is a consequent (AND is the one allowed operator)."""
    kb = variant(tmp_path, "and_cons", subs=[
        ("rules.xml", "<rule><speed>stop</speed><jog>zero</jog>",
         "<rule><and><speed>stop</speed><jog>zero</jog></and>")])
    res = robutt_gen("check", kb)
    assert res.returncode == 0, res.stderr


def test_rule_limit(tmp_path):
    """4096 rules is one above the limit (12-bit instruction arguments)."""
    rule = "<rule><speed>stop</speed><target>close</target></rule>\n"
    kb = variant(tmp_path, "many", subs=[
        ("rules.xml", "<behaviour name=\"avoid\"", "<behaviour name=\"bulk\">" + rule * 4087 +
         "</behaviour>\n  <behaviour name=\"avoid\"")])
    res = robutt_gen("check", kb)
    assert res.returncode == 2
    assert f"{kb}/kb.xml:7: error: 4096 rules; the limit is 4095" in res.stderr.splitlines()


WARN = {
    "domain_gap": ["kb.xml:15: warning: variable 'distance': no set is above 0 in [80, 100]"],
    "unused_sets": [
        "robot_input.xml:5: warning: input set 'mid' of 'distance' is not used by any rule or trigger",
        "robot_output.xml:6: warning: output set 'cruise' of 'speed' is not used by any rule"],
}


@pytest.mark.parametrize("case", sorted(WARN))
def test_warnings_do_not_fail(case, tmp_path):
    assert sorted(p.name for p in WARNINGS.iterdir()) == sorted(WARN)
    res = robutt_gen("build", case, "-o", tmp_path / "out", cwd=WARNINGS)
    assert res.returncode == 0, res.stderr
    assert res.stderr.splitlines() == [f"{case}/{x}" for x in WARN[case]]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["robutt_kb.c", "robutt_kb.h", "robutt_kb_image.c"]


def test_small_base_is_clean():
    """The template of the corpus has no warning at all, so every message
    above comes from the case's own defect."""
    res = robutt_gen("check", SMALL)
    assert res.returncode == 0
    assert res.stderr == ""


def test_singleton_outputs_of_the_height_method_give_no_gap_warning(tmp_path):
    """Issue 22: the height method reads only each output set's peak, so
    singletons (which it requires) leave "gaps" a user cannot avoid; no
    warning for them. An input's gap still warns (domain_gap above)."""
    jog = ("<jog>\n    <left><type>singleton</type><a>-15</a></left>\n"
           "    <zero><type>singleton</type><a>0</a></zero>\n"
           "    <right><type>singleton</type><a>15</a></right>\n  </jog>")
    text = (SMALL / "robot_output.xml").read_text()
    start, end = text.index("<jog>"), text.index("</jog>") + len("</jog>")
    kb = variant(tmp_path, "singletons", files={"robot_output.xml": text[:start] + jog + text[end:]})
    res = robutt_gen("check", kb)
    assert res.returncode == 0, res.stderr
    assert res.stderr == ""
    # a centroid output keeps the warning for the same gap
    kb = variant(tmp_path, "centroid_gap", subs=[
        ("robot_output.xml", "<c>400</c></fast>", "<c>300</c></fast>")])
    res = robutt_gen("check", kb)
    assert res.stderr.splitlines() == [f"{kb}/kb.xml:19: warning: variable 'speed': no set is above 0 in [300, 400]"]
