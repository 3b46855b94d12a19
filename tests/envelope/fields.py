"""Random dense fields for the safety envelope's property test: seeded and
deterministic (one random.Random per seed), written as robutt-sim scenarios.

The family is issue 15's, made denser: a target 2.5-4 m away in any
direction, 5-24 obstacles of radius 40-150 mm in a band 1.2-1.8 m wide
along the way, centres 450-900 mm apart (closer than the issue's 650-900,
so that the knowledge alone often drives into one), a 500 mm robot. Every
obstacle stands still (the guarantee is for static obstacles), and none
starts within 150 mm of the envelope's reserve (robot radius + margin) of
the robot: the guarantee starts from a robot that is clear.

A field need not have a free path to the target: the property is "no
contact", not "reached".
"""
from __future__ import annotations

import math
import random

ROBOT_RADIUS = 250.0
START_CLEAR = 250.0 + 50.0 + 150.0   # obstacle edge to robot centre at t = 0, mm


def field(seed: int) -> dict:
    rnd = random.Random(seed)
    dist = rnd.uniform(2500.0, 4000.0)
    bearing = rnd.uniform(0.0, 360.0)           # clockwise from north
    b = math.radians(bearing)
    ax, ay = math.sin(b), math.cos(b)           # along the way
    nx, ny = ay, -ax                            # across it
    tx, ty = dist * ax, dist * ay
    width = rnd.uniform(1200.0, 1800.0)
    spacing = rnd.uniform(450.0, 900.0)
    want = rnd.randint(5, 24)
    obstacles: list[tuple[float, float, float]] = []
    for _ in range(40 * want):                  # bounded rejection sampling
        if len(obstacles) == want:
            break
        s = rnd.uniform(0.1, 0.95) * dist
        c = rnd.uniform(-width / 2.0, width / 2.0)
        r = rnd.uniform(40.0, 150.0)
        x, y = s * ax + c * nx, s * ay + c * ny
        if math.hypot(x, y) - r < START_CLEAR:
            continue
        if math.hypot(x - tx, y - ty) - r < 300.0:
            continue
        if any(math.hypot(x - ox, y - oy) < spacing for ox, oy, _ in obstacles):
            continue
        obstacles.append((x, y, r))
    return dict(seed=seed, heading=rnd.uniform(0.0, 360.0), target=(tx, ty), obstacles=obstacles)


def scenario_xml(f: dict, name: str, timeout_loops: int = 1500) -> str:
    lines = ['<?xml version="1.0"?>', f'<scenario name="{name}">',
             f'  <description>dense static field, seed {f["seed"]}</description>',
             f'  <robot x="0" y="0" heading="{f["heading"]:.3f}" radius="{ROBOT_RADIUS:g}"/>',
             f'  <target name="T1" x="{f["target"][0]:.3f}" y="{f["target"][1]:.3f}" radius="5"/>']
    for i, (x, y, r) in enumerate(f["obstacles"], 1):
        lines.append(f'  <obstacle name="O{i}" x="{x:.3f}" y="{y:.3f}" radius="{r:.3f}"/>')
    lines += ['  <time_slice>0.01</time_slice>', f'  <timeout_loops>{timeout_loops}</timeout_loops>',
              '  <reach_distance>50</reach_distance>', '</scenario>', '']
    return "\n".join(lines)
