"""params.py - a family's parameters: defaults, documentation, checks.

Every bad value becomes one FamilyError with a one-line message; the CLI
prints it as `robutt-sweep: error: ...` and exits 2.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


class FamilyError(ValueError):
    """A bad family name or parameter (one line, no traceback)."""


@dataclass(frozen=True)
class Param:
    default: float
    doc: str
    lo: float
    hi: float
    whole: bool = False   # a whole number (a count, a period)


def _convert(family: str, name: str, spec: Param, value) -> float:
    if isinstance(value, bool):
        raise FamilyError(f"family {family}: parameter {name}: '{value}' is not a number")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise FamilyError(f"family {family}: parameter {name}: '{value}' is not a number") from None
    if not math.isfinite(v) or not spec.lo <= v <= spec.hi:
        raise FamilyError(f"family {family}: parameter {name} = {value} is outside [{spec.lo:g}, {spec.hi:g}]")
    if spec.whole:
        if v != int(v):
            raise FamilyError(f"family {family}: parameter {name} = {value} must be a whole number")
        return int(v)
    return v


def resolve(family: str, specs: dict[str, Param], given: dict | None,
            ordered: tuple[tuple[str, str], ...] = ()) -> dict:
    """Defaults overlaid with `given` (values may be strings from the command
    line); unknown names, non-numbers, values out of range and min > max
    pairs (`ordered`) are errors."""
    given = dict(given or {})
    unknown = sorted(set(given) - set(specs))
    if unknown:
        raise FamilyError(f"family {family}: unknown parameter '{unknown[0]}' "
                          f"(known: {', '.join(sorted(specs))})")
    out = {k: (_convert(family, k, s, given[k]) if k in given else s.default) for k, s in specs.items()}
    for lo, hi in ordered:
        if out[lo] > out[hi]:
            raise FamilyError(f"family {family}: parameter {lo} = {out[lo]:g} is greater than {hi} = {out[hi]:g}")
    return out


def parse_assignments(items: list[str]) -> dict[str, str]:
    """`NAME=VALUE` strings from the command line."""
    out = {}
    for it in items:
        name, sep, value = it.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise FamilyError(f"--param '{it}': expected NAME=VALUE")
        out[name.strip()] = value.strip()
    return out
