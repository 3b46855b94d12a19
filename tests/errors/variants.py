"""Bad knowledge bases and robot descriptions made from good ones at run
time (tests/errors/collect.py checks each with `robutt-gen check`): one
edit of tests/generator/bases/small or knowledge/marmot_paper per case, for the
messages whose input is easier to state as an edit than to commit as a
copy of a whole base (65 sets, 4096 rules, a FIFO, a 4 MiB file, ...).

A case is (name, base, edits): an edit is (file, old, new) with `old`
occurring exactly once in the file, (file, None, text) for a whole new
file, or (file, "fifo", None) for a FIFO in the file's place.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BASES = {"small": ROOT / "tests" / "generator" / "bases" / "small", "marmot": ROOT / "knowledge" / "marmot_paper"}
ROBOT_XML = (BASES["marmot"] / "robot.xml").read_text()


def _tri(name, a, b, c):
    return f"<{name}><type>triangle</type><a>{a}</a><b>{b}</b><c>{c}</c></{name}>"


def _many_input_sets() -> str:
    sets = ["<close><type>trapeze</type><a>0</a><b>0</b><c>100</c><d>300</d></close>",
            "<far><type>trapeze</type><a>100</a><b>300</b><c>1000</c><d>1000</d></far>"]
    sets += [_tri(f"d{i}", 10 * i, 10 * i + 5, 10 * i + 10) for i in range(63)]
    text = (BASES["small"] / "robot_input.xml").read_text()
    head = text[text.index("  <heading>"):]
    return '<?xml version="1.0"?>\n<robot_input>\n  <distance>\n    ' + "\n    ".join(sets) + "\n  </distance>\n" + head


def _many_output_sets() -> str:
    text = (BASES["small"] / "robot_output.xml").read_text()
    extra = "\n    ".join(_tri(f"v{i}", -100 + i, -99 + i, -98 + i) for i in range(62))
    return text.replace("  </speed>", "    " + extra + "\n  </speed>", 1)


def _rules(n: int) -> str:
    rule = "<rule><speed>stop</speed><target>close</target></rule>\n"
    return ('<?xml version="1.0"?>\n<rules>\n<behaviour name="bulk">\n' + rule * n
            + "</behaviour>\n</rules>\n")


SDO = "<sdo><name>x</name><index>0x{:04X}</index><subindex>0</subindex><size>1</size><value>0</value></sdo>"
STARTUP_END = "</startup>"
RPDO_TRANS = "<cob_id>0x200</cob_id>\n      <transmission>1</transmission>"
TPDO_TRANS = "<cob_id>0x180</cob_id>\n      <transmission>1</transmission>"
MODE = ("<sdo><name>modes of operation: profile velocity</name><index>0x6060</index><subindex>0</subindex>"
        "<size>1</size><value>3</value></sdo>")
TARGET_VEL = "<map><name>target_velocity</name><index>0x60FF</index><subindex>0</subindex><bits>32</bits></map>"
STATUS = "<map><name>statusword</name><index>0x6041</index><subindex>0</subindex><bits>16</bits></map>"

KNOWLEDGE = [
    ("trigger_two_conditions", "small", [("rules.xml", "<obstacle>close</obstacle></trigger>",
                                          "<obstacle>close</obstacle><obstacle>N</obstacle></trigger>")]),
    ("predicate_with_elements", "small", [("rules.xml", "<target>close</target></rule>",
                                           "<target>close<b/></target></rule>")]),
    ("then_not_an_output", "small", [("rules.xml", "<rule><speed>stop</speed><jog>zero</jog>\n      <target>close</target></rule>",
                                      "<rule><if><target>close</target></if><then><sped>stop</sped></then></rule>")]),
    ("rules_4096", "small", [("rules.xml", None, _rules(4096))]),
    ("input_sets_65", "small", [("robot_input.xml", None, _many_input_sets())]),
    ("output_sets_65", "small", [("robot_output.xml", None, _many_output_sets())]),
    ("variable_no_sets", "small", [("robot_output.xml", "<jog>\n", "<jog/>\n  <jog_unused>\n"),
                                   ("robot_output.xml", "</jog>", "</jog_unused>")]),
    ("set_point_twice", "small", [("robot_input.xml", "<close><type>trapeze</type><a>0</a>",
                                   "<close><type>trapeze</type><a>0</a><a>0</a>")]),
    ("circular_not_heading", "small", [("kb.xml", 'max="1000" unit="mm"', 'max="1000" unit="mm" circular="true"')]),
    ("heading_not_circular", "small", [("kb.xml", 'unit="deg" circular="true"/>\n  </inputs>', 'unit="deg"/>\n  </inputs>')]),
    ("circular_domain", "small", [("kb.xml", 'source="heading" min="0" max="360"', 'source="heading" min="0" max="720"')]),
    ("class_named_like_variable", "small", [("kb.xml", '<class name="obstacle"/>', '<class name="obstacle"/>\n    <class name="speed"/>')]),
    ("role_twice", "small", [("kb.xml", 'role="rotation"', 'role="speed"')]),
    ("robot_without_role", "small", [("kb.xml", '<rules file="rules.xml"/>', '<rules file="rules.xml"/>\n  <robot file="robot.xml"/>'),
                                     ("kb.xml", ' role="rotation"', ""), ("robot.xml", None, ROBOT_XML)]),
    ("resolution_8", "small", [("kb.xml", 'max_objects="8"', 'max_objects="8" resolution="8"')]),
    ("rules_fifo", "small", [("rules.xml", "fifo", None)]),
    ("rules_too_large", "small", [("rules.xml", None, '<?xml version="1.0"?>\n<rules>' + " " * (4 << 20) + "</rules>\n")]),
]

ROBOT = [(name, "marmot", [("robot.xml", old, new)]) for name, old, new in [
    ("node_used", "<node_id>2</node_id>", "<node_id>1</node_id>"),
    ("node_master", "<node_id>3</node_id>", "<node_id>127</node_id>"),
    ("angle_past_a_turn", "<angle>240</angle>", "<angle>400</angle>"),
    ("wheel_name_twice", "<name>rear_left</name>", "<name>front</name>"),
    ("wheel_name_case", "<name>rear_left</name>", "<name>FRONT</name>"),
    ("singular", "<angle>120</angle>", "<angle>0</angle>"),
    ("tiny_wheel", "<wheel_radius>50</wheel_radius>", "<wheel_radius>0.0001</wheel_radius>"),
    ("counts_without_encoder", "<velocity_unit>rpm</velocity_unit>", "<velocity_unit>counts/s</velocity_unit>"),
    ("wheel_speed_low", "<wheel_speed>1500</wheel_speed>", "<wheel_speed>0.001</wheel_speed>"),
    ("wheel_speed_high", "<wheel_speed>1500</wheel_speed>", "<wheel_speed>1000000000</wheel_speed>"),
    ("speed_high", "<speed>2000</speed>", "<speed>70000</speed>"),
    ("jog_high", "<jog>360</jog>", "<jog>70000</jog>"),
    ("acceleration_high", "<acceleration>500</acceleration>", "<acceleration>2000000</acceleration>"),
    ("acceleration_low", "<acceleration>500</acceleration>", "<acceleration>0.01</acceleration>"),
    ("period_long", "<control_period>10</control_period>", "<control_period>2000</control_period>"),
    ("env_timeout_short", "<environment_timeout>100</environment_timeout>", "<environment_timeout>5</environment_timeout>"),
    ("master_timeout", "<master_timeout>50</master_timeout>", "<master_timeout>20</master_timeout>"),
    ("drive_timeout", "<drive_timeout>120</drive_timeout>", "<drive_timeout>40</drive_timeout>"),
    ("sdo_timeout", "<sdo_timeout>50</sdo_timeout>", "<sdo_timeout>5</sdo_timeout>"),
    ("pdo_timeout", "<pdo_timeout>30</pdo_timeout>", "<pdo_timeout>10</pdo_timeout>"),
    ("enable_timeout", "<enable_timeout>500</enable_timeout>", "<enable_timeout>20</enable_timeout>"),
    ("bitrate", "<bitrate>1000000</bitrate>", "<bitrate>999</bitrate>"),
    ("cob_range", "<cob_id>0x180</cob_id>", "<cob_id>0x580</cob_id>"),
    ("cob_same", "<cob_id>0x200</cob_id>", "<cob_id>0x180</cob_id>"),
    ("rpdo_80_bits", TARGET_VEL, TARGET_VEL + TARGET_VEL.replace("target_velocity", "x").replace("0x60FF", "0x2000")),
    ("tpdo_map_twice", STATUS, STATUS + STATUS),
    ("tpdo_bad_index", STATUS, STATUS + STATUS.replace("0x6041", "0x10000")),
    ("rpdo_no_velocity", TARGET_VEL, ""),
    ("rpdo_controlword_32", "<index>0x6040</index><subindex>0</subindex><bits>16</bits>",
     "<index>0x6040</index><subindex>0</subindex><bits>32</bits>"),
    ("rpdo_reserved_transmission", RPDO_TRANS, RPDO_TRANS.replace(">1<", ">250<")),
    ("tpdo_asynchronous", TPDO_TRANS, TPDO_TRANS.replace(">1<", ">254<")),
    ("tpdo_velocity_16", "<index>0x606C</index><subindex>0</subindex><bits>32</bits>",
     "<index>0x606C</index><subindex>0</subindex><bits>16</bits>"),
    ("sdo_bad_index", "<index>0x6085</index>", "<index>0x10000</index>"),
    ("sdo_value_too_big", "<size>2</size><value>2</value>", "<size>1</size><value>300</value>"),
    ("sdo_owned", "<index>0x6083</index>", "<index>0x1017</index>"),
    ("sdo_twice", "<index>0x6084</index>", "<index>0x6083</index>"),
    ("sdo_no_mode", MODE, ""),
    ("sdo_mode_1", MODE, MODE.replace("<value>3</value>", "<value>1</value>")),
    ("sdo_too_many", STARTUP_END, "".join(SDO.format(0x2000 + i) for i in range(19)) + STARTUP_END),
    # a gear ratio whose inverse coefficient (drive units per mm/s) passes Q16
    ("geometry_past_q16", "<gear_ratio>16</gear_ratio>", "<gear_ratio>1000000</gear_ratio>"),
]] + [  # the jog alone takes the wheels past 2^31: the speed stays inside the envelope's 32-bit bound
    ("limits_past_2_31", "marmot", [("robot.xml", "<gear_ratio>16</gear_ratio>", "<gear_ratio>100000</gear_ratio>"),
                                    ("robot.xml", "<jog>360</jog>", "<jog>60000</jog>")])]

CASES = KNOWLEDGE + ROBOT


def make(tmp: Path, name: str, base: str, edits) -> Path:
    d = tmp / "variants" / name
    shutil.copytree(BASES[base], d)
    for fname, old, new in edits:
        p = d / fname
        if old == "fifo":
            p.unlink()
            os.mkfifo(p)
        elif old is None:
            p.write_text(new)
        else:
            text = p.read_text()
            assert text.count(old) == 1, f"{name}: {fname}: '{old}' occurs {text.count(old)} times"
            p.write_text(text.replace(old, new))
    return d
