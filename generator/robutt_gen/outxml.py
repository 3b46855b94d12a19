"""The engine's output file: crisp actuator values, status and behaviour
activations (paper section III: "a new XML formatted file containing
information that the robot controller must simply transfer to its
actuators")."""
from __future__ import annotations


def to_xml(kb, res) -> str:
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
    lines.append("</output>")
    return "\n".join(lines) + "\n"
