"""The engine's output file: crisp actuator values, status and behaviour
activations (paper section III: "a new XML formatted file containing
information that the robot controller must simply transfer to its
actuators"), with the fired rules as robutt-sim prints them
(docs/output-format.md): rule N is the N-th <rule> of the rules file,
counting from 1; explain adds the map cells above 0 and each rule's alpha."""
from __future__ import annotations

from xml.sax.saxutils import quoteattr


def to_xml(kb, res, explain=None, objs=()) -> str:
    """explain: None, or Evaluator.explain_cells(objs) of the same objects."""
    status = "ok" if all(res.fired.values()) else "defaulted"
    lines = ['<?xml version="1.0"?>', "<output>"]
    for v in kb.outputs:
        lines.append(f"  <{v.name}>{res.values[v.name]:.4f}</{v.name}>")
    lines.append(f"  <status>{status}</status>")
    for v in kb.outputs:
        if not res.fired[v.name]:
            lines.append(f'  <default output="{v.name}"/>')
    for b in kb.behaviours:
        lines.append(f'  <behaviour name="{b.name}" activation="{res.activation[b.name]:.6f}" '
                     f'active="{"true" if res.active[b.name] else "false"}"/>')
    lines.append(f"  <rules_evaluated>{res.rules_evaluated}</rules_evaluated>")
    if explain is not None:
        lines.append("  <cells>" if explain else "  <cells/>")
        for cls, sets, degree, k in explain:
            name = objs[k].name if k < len(objs) else ""
            named = f" name={quoteattr(name)}" if name else ""
            lines.append(f'    <cell class="{cls}" sets="{" ".join(sets)}" degree="{degree:.6f}" '
                         f'object="{k + 1}"{named}/>')
        if explain:
            lines.append("  </cells>")
    rules = [r for b in kb.behaviours for r in b.rules]
    for i, (r, w) in enumerate(zip(rules, res.rule_strength)):
        if w <= 0.0:
            continue
        alpha = f' alpha="{res.rule_alpha[i]:.6f}"' if explain is not None else ""
        lines.append(f'  <fired rule="{i + 1}" at="{kb.rules_file}:{r.loc.line}" strength="{w:.6f}"{alpha}/>')
    lines.append("</output>")
    return "\n".join(lines) + "\n"
