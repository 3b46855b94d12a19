"""families.py - the seeded scenario families of robutt-sweep.

    FAMILIES[name].generate(seed, index, params) -> text of a scenario file

Each field is drawn from random.Random seeded with the family name, the seed
and the index (a string seed: the same on every machine and Python run), so a
field depends on (seed, index, params) only and fields can be drawn in any
order on any worker. Fields of families with obstacles in the way have a
collision-free path at t = 0 (freepath.py); a draw without one is drawn again
from the same stream. docs/sweep.md documents every family.
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass
from typing import Callable

from .freepath import has_free_path
from .geometry import Way, cross_posts, place, posts, rnd, set_moving
from .params import FamilyError, Param, resolve
from .scenario_xml import Disc, Field, render

REDRAWS = 40          # draws per field before giving up (bounded)
START_MARGIN = 150.0  # obstacle edge to robot rim at the start [mm]
GOAL_MARGIN = 100.0   # obstacle edge to robot rim with the robot on the target [mm]


@dataclass(frozen=True)
class Family:
    name: str
    doc: str
    params: dict[str, Param]
    ordered: tuple[tuple[str, str], ...]
    draw: Callable[[random.Random, dict, int], Field]
    free_path: bool = True

    @property
    def defaults(self) -> dict:
        return {k: p.default for k, p in self.params.items()}

    def resolve(self, params: dict | None) -> dict:
        """The full parameter set, checked (FamilyError on a bad one)."""
        return resolve(self.name, self.params, params, self.ordered)

    def generate(self, seed: int, index: int, params: dict | None = None) -> str:
        for what, v in (("seed", seed), ("index", index)):
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise FamilyError(f"{what} must be a whole number >= 0, not {v!r}")
        p = self.resolve(params)
        rng = random.Random(f"robutt-sweep/{self.name}/{seed}/{index}")
        for _ in range(REDRAWS):
            f = self.draw(rng, p, index)
            if not self.free_path or has_free_path((0.0, 0.0), (f.target.x, f.target.y),
                                                   f.obstacles, f.robot_radius):
                f.name = f"{self.name}-{seed}-{index}"
                f.description = f"robutt-sweep family {self.name}, seed {seed}, index {index}: {f.description}"
                return render(f)
        raise FamilyError(f"family {self.name}: no field with a free path in {REDRAWS} draws "
                          f"(seed {seed}, index {index}): the parameters are too dense")


# ---- shared parameters -------------------------------------------------------

def _common(dmin: float, dmax: float, timeout: int = 1500) -> dict[str, Param]:
    return {
        "distance_min": Param(dmin, "nearest target distance from the start [mm]", 500, 20000),
        "distance_max": Param(dmax, "farthest target distance from the start [mm]", 500, 20000),
        "robot_radius": Param(250, "robot radius [mm] (250: the 500 mm robot)", 50, 1000),
        "timeout_loops": Param(timeout, "loops before a time-out (0.01 s each)", 10, 1000000, whole=True),
    }


def _clutter_params(count=(5, 20), radius=(40, 150), band=1800, spacing=(650, 900),
                    moving_every=4, moving_share=0.5, max_speed=200) -> dict[str, Param]:
    return {
        "count_min": Param(count[0], "fewest obstacles drawn", 0, 60, whole=True),
        "count_max": Param(count[1], "most obstacles drawn (a dense draw keeps what fits)", 0, 60, whole=True),
        "radius_min": Param(radius[0], "smallest obstacle radius [mm]", 1, 2000),
        "radius_max": Param(radius[1], "largest obstacle radius [mm]", 1, 2000),
        "band": Param(band, "width of the band along the way that holds the centres [mm]", 0, 20000),
        "spacing_min": Param(spacing[0], "smallest centre-to-centre spacing drawn per field [mm]", 0, 10000),
        "spacing_max": Param(spacing[1], "largest centre-to-centre spacing drawn per field [mm]", 0, 10000),
        "moving_every": Param(moving_every, "every Nth field (index % N == N - 1) has moving obstacles; 0: none",
                              0, 1000, whole=True),
        "moving_share": Param(moving_share, "share of the obstacles that move in such a field", 0, 1),
        "max_speed": Param(max_speed, "top obstacle speed [mm/s] (speeds 0.1-1 x this)", 0, 10000),
    }


_CLUTTER_ORDER = (("distance_min", "distance_max"), ("count_min", "count_max"),
                  ("radius_min", "radius_max"), ("spacing_min", "spacing_max"))


def _way(rng: random.Random, p: dict) -> Way:
    return Way(rng.uniform(0.0, 360.0), rng.uniform(p["distance_min"], p["distance_max"]))


def _clear_zones(way: Way, p: dict) -> list[tuple[float, float, float]]:
    tx, ty = way.target()
    return [(0.0, 0.0, p["robot_radius"] + START_MARGIN), (tx, ty, p["robot_radius"] + GOAL_MARGIN)]


def _target(way: Way) -> Disc:
    tx, ty = way.target()
    return Disc(rnd(tx), rnd(ty), 5.0)


def _band_obstacles(rng: random.Random, p: dict, way: Way, index: int, others=()) -> list[Disc]:
    n = rng.randint(p["count_min"], p["count_max"])
    spacing = rng.uniform(p["spacing_min"], p["spacing_max"])
    half = p["band"] / 2.0
    obs = place(rng, n, way, (0.0, way.length), (-half, half), (p["radius_min"], p["radius_max"]),
                spacing, _clear_zones(way, p), list(others))
    every = p["moving_every"]
    if every and index % every == every - 1:
        obs = set_moving(rng, obs, p["moving_share"], p["max_speed"])
    return obs


def _field(p: dict, way: Way, obstacles: list[Disc], desc: str, heading: float = 0.0) -> Field:
    return Field(name="", description=desc, target=_target(way), obstacles=obstacles,
                 robot_radius=p["robot_radius"], robot_heading=heading, timeout_loops=p["timeout_loops"])


# ---- clutter: issue 15's family --------------------------------------------------

def _draw_clutter(rng: random.Random, p: dict, index: int) -> Field:
    way = _way(rng, p)
    obs = _band_obstacles(rng, p, way, index)
    moving = sum(o.moving for o in obs)
    return _field(p, way, obs, f"target {way.length:.0f} mm at {way.bearing:.0f} deg, "
                               f"{len(obs)} obstacles ({moving} moving)")


# ---- sparse: the shipped clutter-NN rules ------------------------------------------

_HEADINGS = (0.0, 45.0, 90.0, 180.0, 270.0)


def _draw_sparse(rng: random.Random, p: dict, index: int) -> Field:
    way = _way(rng, p)
    obs = _band_obstacles(rng, p, way, index)
    heading = _HEADINGS[rng.randrange(len(_HEADINGS))]
    return _field(p, way, obs, f"target {way.length:.0f} mm at {way.bearing:.0f} deg, "
                               f"{len(obs)} small obstacles, heading {heading:.0f}", heading)


# ---- paper: Table V ------------------------------------------------------------------

_PAPER_CASES = (("T", "0.01"), ("T50", "0.01"), ("T", "0.10"), ("T50", "0.10"))


def _draw_paper(rng: random.Random, p: dict, index: int) -> Field:
    case, ts = _PAPER_CASES[index % len(_PAPER_CASES)]
    obs: list[Disc] = []
    if case == "T50":
        # the box and clearances of host_sim/tools/make_scenarios.py's T50
        # (start 600 mm, target 450 mm, plus the radius), a fresh layout per
        # field; heading 0, so "along" is y and "off" is x
        obs = place(rng, p["obstacles"], Way(0.0, 999.0), (-2500.0, 3500.0), (-3000.0, 3000.0),
                    (5.0, p["radius_max"]), p["spacing"], [(0.0, 0.0, 600.0), (0.0, 999.0, 450.0)])
    return Field(name="", description=f"paper Table V case {case}, time slice {ts} s",
                 target=Disc(0.0, 999.0, 5.0), obstacles=obs, robot_radius=250.0, time_slice=ts,
                 timeout_loops=p["timeout_loops"])


# ---- corridor ------------------------------------------------------------------------

def _draw_corridor(rng: random.Random, p: dict, index: int) -> Field:
    way = _way(rng, p)
    half = p["width"] / 2.0
    a0, a1 = p["entry"], max(p["entry"], way.length - p["exit"])
    walls = (posts(way, (a0, a1), -half, p["post_pitch"], p["post_radius"])
             + posts(way, (a0, a1), half, p["post_pitch"], p["post_radius"]))
    n = rng.randint(p["count_min"], p["count_max"])
    inner_off = max(0.0, half - p["post_radius"] - p["radius_max"] - 50.0)
    inner = place(rng, n, way, (a0 + 300.0, max(a0 + 300.0, a1 - 300.0)), (-inner_off, inner_off),
                  (p["radius_min"], p["radius_max"]), p["spacing"], _clear_zones(way, p), walls)
    return _field(p, way, walls + inner, f"corridor {p['width']:.0f} mm wide between posts, "
                                         f"target {way.length:.0f} mm at {way.bearing:.0f} deg, {len(inner)} inside")


# ---- gap -------------------------------------------------------------------------------

def _draw_gap(rng: random.Random, p: dict, index: int) -> Field:
    way = _way(rng, p)
    at = way.length * rng.uniform(0.4, 0.6)
    gap = rng.uniform(p["gap_min"], p["gap_max"])
    centre = rng.uniform(-p["offset_max"], p["offset_max"])
    r, pitch, half = p["post_radius"], p["post_pitch"], p["wall_half"]
    lo_edge, hi_edge = centre - gap / 2.0 - r, centre + gap / 2.0 + r   # post centres flanking the gap
    wall = (cross_posts(way, at, (lo_edge - math.floor((lo_edge + half) / pitch) * pitch, lo_edge), pitch, r)
            + cross_posts(way, at, (hi_edge, hi_edge + math.floor((half - hi_edge) / pitch) * pitch), pitch, r))
    n = rng.randint(p["count_min"], p["count_max"])
    extra = place(rng, n, way, (0.0, way.length), (-900.0, 900.0), (40.0, 100.0), 700.0,
                  _clear_zones(way, p) + [(x, y, 400.0) for x, y in (way.point(at, centre),)], wall)
    return _field(p, way, wall + extra, f"a wall of posts across the way at {at:.0f} mm with a "
                                        f"{gap:.0f} mm gap at {centre:.0f} mm, {len(extra)} more obstacles")


# ---- crossing --------------------------------------------------------------------------

def _draw_crossing(rng: random.Random, p: dict, index: int) -> Field:
    way = _way(rng, p)
    zones = _clear_zones(way, p)
    crossers: list[Disc] = []
    for _ in range(rng.randint(p["crossers_min"], p["crossers_max"])):
        at = way.length * rng.uniform(0.25, 0.85)
        r = float(round(rng.uniform(60.0, 150.0)))
        v = rng.uniform(p["speed_min"], p["speed_max"])
        t_cross = max(0.5, at / p["robot_speed"] + rng.uniform(-1.0, 1.0))
        side = rng.choice((-1.0, 1.0))
        off = side * min(4000.0, max(p["robot_radius"] + r + 300.0, v * t_cross))
        x, y = way.point(at, off)
        vx, vy = (-side * v * way.nx, -side * v * way.ny)   # towards the line, across it
        crossers.append(Disc(rnd(x), rnd(y), r, rnd(vx), rnd(vy)))
    crossers = [c for c in crossers if all(math.hypot(c.x - x, c.y - y) >= cl + c.r for x, y, cl in zones)]
    n = rng.randint(p["count_min"], p["count_max"])
    static = place(rng, n, way, (0.0, way.length), (-900.0, 900.0), (40.0, 150.0), 750.0, zones, crossers)
    return _field(p, way, crossers + static, f"{len(crossers)} obstacles crossing the way, "
                                             f"{len(static)} static, target {way.length:.0f} mm at {way.bearing:.0f} deg")


# ---- the table ---------------------------------------------------------------------------

FAMILIES: dict[str, Family] = {
    "paper": Family(
        "paper", "The paper's Table V cases: the target alone 999 mm north (T) and with 50 obstacles (T50), "
                 "at time slices 0.01 s and 0.10 s; index % 4 picks T/0.01, T50/0.01, T/0.10, T50/0.10, each "
                 "T50 a fresh layout by the rules of host_sim/tools/make_scenarios.py.",
        {"obstacles": Param(50, "obstacles of a T50 case", 0, 60, whole=True),
         "spacing": Param(600, "T50 centre-to-centre spacing [mm]", 0, 5000),
         "radius_max": Param(30, "largest T50 obstacle radius [mm] (smallest 5)", 5, 1000),
         "timeout_loops": Param(600, "loops before a time-out", 10, 1000000, whole=True)},
        (), _draw_paper),
    "sparse": Family(
        "sparse", "Today's random fields (the shipped clutter-NN scenarios' rules): 12-25 small obstacles "
                  "(radius 5-40 mm) 900 mm apart in a 3 m band along the way to a target 2-3.5 m away, "
                  "robot heading 0, 45, 90, 180 or 270 deg, all static.",
        {**_common(2000, 3500), **_clutter_params((12, 25), (5, 40), 3000, (900, 900), 0, 0.0, 0)},
        _CLUTTER_ORDER, _draw_sparse),
    "clutter": Family(
        "clutter", "Issue 15's family: a target 2.5-4 m away in any direction; 5-20 obstacles of radius "
                   "40-150 mm with centres in a 1.8 m band along the way, 650-900 mm apart (one spacing drawn "
                   "per field); a 500 mm robot; every fourth field half of the obstacles moving at up to "
                   "200 mm/s; a collision-free path at t = 0 in every field.",
        {**_common(2500, 4000), **_clutter_params()}, _CLUTTER_ORDER, _draw_clutter),
    "corridor": Family(
        "corridor", "Two walls of posts along the way (a corridor), a few obstacles inside it, "
                    "the target beyond its far end.",
        {**_common(2500, 4000),
         "width": Param(1400, "centre-to-centre distance of the two walls [mm]", 300, 10000),
         "post_radius": Param(50, "wall post radius [mm]", 5, 500),
         "post_pitch": Param(250, "distance between wall posts [mm]", 50, 5000),
         "entry": Param(600, "corridor start along the way [mm]", 0, 20000),
         "exit": Param(500, "corridor end before the target [mm]", 0, 20000),
         "count_min": Param(0, "fewest obstacles inside", 0, 20, whole=True),
         "count_max": Param(2, "most obstacles inside", 0, 20, whole=True),
         "radius_min": Param(40, "smallest inside obstacle radius [mm]", 1, 1000),
         "radius_max": Param(100, "largest inside obstacle radius [mm]", 1, 1000),
         "spacing": Param(900, "inside obstacles' centre spacing (and to the posts) [mm]", 0, 10000)},
        (("distance_min", "distance_max"), ("count_min", "count_max"), ("radius_min", "radius_max")),
        _draw_corridor),
    "gap": Family(
        "gap", "A wall of posts across the way, half way (40-60 %), with one gap; a few more obstacles.",
        {**_common(2500, 4000),
         "gap_min": Param(800, "narrowest gap between post edges [mm]", 0, 10000),
         "gap_max": Param(1400, "widest gap between post edges [mm]", 0, 10000),
         "offset_max": Param(600, "largest sideways offset of the gap's centre [mm]", 0, 10000),
         "wall_half": Param(2000, "the wall's half length [mm]", 0, 20000),
         "post_radius": Param(50, "wall post radius [mm]", 5, 500),
         "post_pitch": Param(250, "distance between wall posts [mm]", 50, 5000),
         "count_min": Param(0, "fewest more obstacles", 0, 20, whole=True),
         "count_max": Param(3, "most more obstacles", 0, 20, whole=True)},
        (("distance_min", "distance_max"), ("gap_min", "gap_max"), ("count_min", "count_max")),
        _draw_gap),
    "crossing": Family(
        "crossing", "Obstacles that cross the way at right angles, timed to meet a robot going at "
                    "robot_speed (within 1 s), plus a few static ones.",
        {**_common(2500, 4000),
         "crossers_min": Param(1, "fewest crossing obstacles", 0, 20, whole=True),
         "crossers_max": Param(3, "most crossing obstacles", 0, 20, whole=True),
         "speed_min": Param(100, "slowest crossing speed [mm/s]", 0, 10000),
         "speed_max": Param(300, "fastest crossing speed [mm/s]", 0, 10000),
         "robot_speed": Param(500, "robot speed assumed for the timing [mm/s]", 10, 10000),
         "count_min": Param(0, "fewest static obstacles", 0, 20, whole=True),
         "count_max": Param(4, "most static obstacles", 0, 20, whole=True)},
        (("distance_min", "distance_max"), ("crossers_min", "crossers_max"), ("speed_min", "speed_max"),
         ("count_min", "count_max")),
        _draw_crossing),
}


def family(name: str) -> Family:
    try:
        return FAMILIES[name]
    except KeyError:
        raise FamilyError(f"unknown family '{name}' (known: {', '.join(FAMILIES)})") from None
