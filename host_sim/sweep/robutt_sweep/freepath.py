"""freepath.py - is there a collision-free path for the robot disc at t = 0?

A grid check, conservative by construction: a cell centre is free when its
distance to every obstacle edge exceeds the robot radius plus half a cell
diagonal, so the straight segment between two free 8-neighbours is free too
(every point of it lies within half a diagonal of one end). A path found on
the grid is therefore a real collision-free path; a "no" may be a false alarm
for gaps within a cell of the robot's width, and the family then draws again.
The grid spans the field's bounding box plus a margin: going round the whole
field is not searched (also conservative).
"""
from __future__ import annotations

import math

import numpy as np

from .scenario_xml import Disc

CELL_MM = 40.0


def _free_mask(xs, ys, obstacles: list[Disc], robot_r: float, cell: float) -> np.ndarray:
    gx, gy = np.meshgrid(xs, ys, indexing="xy")
    free = np.ones(gx.shape, dtype=bool)
    inflate = robot_r + cell * math.sqrt(2.0) / 2.0
    for o in obstacles:
        free &= np.hypot(gx - o.x, gy - o.y) > o.r + inflate
    return free


def has_free_path(start: tuple[float, float], goal: tuple[float, float], obstacles: list[Disc],
                  robot_r: float, margin: float = 600.0, cell: float = CELL_MM) -> bool:
    """True when the robot disc of radius robot_r can go from start to goal
    (both centre positions) without touching a (static, t = 0) obstacle."""
    px = [start[0], goal[0]] + [o.x for o in obstacles]
    py = [start[1], goal[1]] + [o.y for o in obstacles]
    pad = margin + robot_r
    xs = np.arange(min(px) - pad, max(px) + pad + cell, cell)
    ys = np.arange(min(py) - pad, max(py) + pad + cell, cell)
    free = _free_mask(xs, ys, obstacles, robot_r, cell)
    si, sj = int(round((start[1] - ys[0]) / cell)), int(round((start[0] - xs[0]) / cell))
    gi, gj = int(round((goal[1] - ys[0]) / cell)), int(round((goal[0] - xs[0]) / cell))
    if not (free[si, sj] and free[gi, gj]):
        return False
    reach = np.zeros_like(free)
    reach[si, sj] = True
    # flood fill by 8-neighbour dilation; bounded by the number of cells
    for _ in range(free.size):
        grown = reach.copy()
        grown[1:, :] |= reach[:-1, :]
        grown[:-1, :] |= reach[1:, :]
        grown[:, 1:] |= grown[:, :-1].copy()
        grown[:, :-1] |= grown[:, 1:].copy()
        grown &= free
        if grown[gi, gj]:
            return True
        if np.array_equal(grown, reach):
            return False
        reach = grown
    return False
