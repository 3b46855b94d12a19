"""scenario_xml.py - the text of one scenario file (docs/scenario-format.md).

Numbers are written with at most one decimal so that a field is the same text
on every machine (the family's random draws are rounded before they get here).
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Disc:
    """An object of the world: a disc at (x, y) [mm], optionally moving at
    (vx, vy) [mm/s] from t = 0."""
    x: float
    y: float
    r: float
    vx: float = 0.0
    vy: float = 0.0

    @property
    def moving(self) -> bool:
        return self.vx != 0.0 or self.vy != 0.0


@dataclass
class Field:
    name: str
    description: str
    target: Disc
    obstacles: list[Disc] = field(default_factory=list)
    robot_radius: float = 250.0
    robot_heading: float = 0.0
    time_slice: str = "0.01"
    timeout_loops: int = 1500
    reach_distance: float = 50.0


def num(v: float) -> str:
    """One decimal at most, no trailing '.0', no '-0'."""
    s = f"{round(float(v), 1):.1f}"
    s = s[:-2] if s.endswith(".0") else s
    return "0" if s == "-0" else s


def _motion(d: Disc) -> str:
    return f' vx="{num(d.vx)}" vy="{num(d.vy)}"' if d.moving else ""


def render(f: Field) -> str:
    desc = f.description.replace("&", "and").replace("<", "(").replace(">", ")")
    out = ['<?xml version="1.0"?>',
           f'<scenario name="{f.name}">',
           f"  <description>{desc}</description>",
           f'  <robot x="0" y="0" heading="{num(f.robot_heading)}" radius="{num(f.robot_radius)}"/>',
           f'  <target name="T1" x="{num(f.target.x)}" y="{num(f.target.y)}" radius="{num(f.target.r)}"'
           f'{_motion(f.target)}/>']
    for i, o in enumerate(f.obstacles, 1):
        out.append(f'  <obstacle name="O{i}" x="{num(o.x)}" y="{num(o.y)}" radius="{num(o.r)}"{_motion(o)}/>')
    out += [f"  <time_slice>{f.time_slice}</time_slice>",
            f"  <timeout_loops>{f.timeout_loops}</timeout_loops>",
            f"  <reach_distance>{num(f.reach_distance)}</reach_distance>",
            "</scenario>", ""]
    return "\n".join(out)
