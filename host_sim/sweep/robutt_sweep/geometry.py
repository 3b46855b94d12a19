"""geometry.py - placing discs along the way from the start (0, 0) to a target.

Frames as in docs/scenario-format.md: x east, y north [mm], bearings clockwise
from north. "along" is the distance along the start->target line, "off" the
signed distance to its right.
"""
from __future__ import annotations

import math
import random

from .scenario_xml import Disc

ATTEMPTS_PER_DISC = 400   # rejection-sampling budget (bounded, deterministic)
GIVE_UP_AFTER = 300       # consecutive rejections that mean "the band is full"


class Way:
    """The straight line from the start (0, 0) towards `bearing` [deg]."""

    def __init__(self, bearing: float, length: float):
        self.bearing, self.length = bearing, length
        b = math.radians(bearing)
        self.ux, self.uy = math.sin(b), math.cos(b)     # along
        self.nx, self.ny = math.cos(b), -math.sin(b)    # to the right

    def point(self, along: float, off: float) -> tuple[float, float]:
        return (along * self.ux + off * self.nx, along * self.uy + off * self.ny)

    def target(self) -> tuple[float, float]:
        return self.point(self.length, 0.0)


def rnd(v: float) -> float:
    """Round a drawn coordinate to whole mm, the resolution of the files."""
    return float(round(v))


def place(rng: random.Random, n: int, way: Way, along: tuple[float, float], off: tuple[float, float],
          radius: tuple[float, float], spacing: float, keep_clear: list[tuple[float, float, float]],
          others: list[Disc] = ()) -> list[Disc]:
    """Up to n discs with centres in the band along x off, radius drawn in
    `radius` (whole mm), centres at least `spacing` apart (from each other and
    from `others`), and each edge at least c mm from every (x, y, c) of
    keep_clear. Stops at n, or after GIVE_UP_AFTER rejections in a row (a
    dense draw keeps what fits)."""
    out: list[Disc] = []
    misses = 0
    for _ in range(ATTEMPTS_PER_DISC * max(n, 1)):
        if len(out) == n or misses >= GIVE_UP_AFTER:
            break
        misses += 1
        a, o = rng.uniform(*along), rng.uniform(*off)
        r = float(round(rng.uniform(*radius)))
        x, y = way.point(a, o)
        x, y = rnd(x), rnd(y)
        if any(math.hypot(x - cx, y - cy) < c + r for cx, cy, c in keep_clear):
            continue
        if any(math.hypot(x - d.x, y - d.y) < spacing for d in (*others, *out)):
            continue
        out.append(Disc(x, y, r))
        misses = 0
    return out


def set_moving(rng: random.Random, discs: list[Disc], share: float, max_speed: float) -> list[Disc]:
    """Give round(share * len) of the discs (chosen at random) a constant
    velocity in a random direction, speed uniform in [0.1, 1] x max_speed."""
    k = int(round(share * len(discs)))
    chosen = set(rng.sample(range(len(discs)), k)) if k else set()
    out = []
    for i, d in enumerate(discs):
        if i in chosen:
            v = rng.uniform(0.1, 1.0) * max_speed
            h = math.radians(rng.uniform(0.0, 360.0))
            d = Disc(d.x, d.y, d.r, rnd(v * math.sin(h)), rnd(v * math.cos(h)))
        out.append(d)
    return out


def posts(way: Way, along: tuple[float, float], off: float, pitch: float, r: float) -> list[Disc]:
    """A row of posts parallel to the way (a wall), `pitch` mm apart."""
    n = int(math.floor((along[1] - along[0]) / pitch)) + 1
    return [Disc(rnd(x), rnd(y), r) for x, y in (way.point(along[0] + i * pitch, off) for i in range(n))]


def cross_posts(way: Way, along: float, off: tuple[float, float], pitch: float, r: float) -> list[Disc]:
    """A row of posts across the way at `along`, from off[0] to off[1]."""
    n = int(math.floor((off[1] - off[0]) / pitch)) + 1
    return [Disc(rnd(x), rnd(y), r) for x, y in (way.point(along, off[0] + i * pitch) for i in range(n))]
