"""Fixed-point conventions shared by the compiler and the reference evaluator.

These mirror firmware/include/rb_fixed.h: crisp values are Q4 (x16), degrees
of truth Q15 with 1.0 = 32768. The reference evaluator quantises its inputs
exactly like the runtime does, so both see the same environment.
"""
from __future__ import annotations

import math

FRAC_BITS = 4
ONE_RAW = 1 << FRAC_BITS
Q15_ONE = 32768


def q4(v: float) -> int:
    """Nearest Q4 integer, halves away from zero (matches the readers)."""
    return int(math.floor(abs(v) * ONE_RAW + 0.5)) * (1 if v >= 0 else -1)


def q15(mu: float) -> int:
    return int(math.floor(mu * Q15_ONE + 0.5))


def interp(p0: int, p1: int, f: int, shift: int) -> int:
    """The runtime's table interpolation, bit for bit (rb_engine_fuzzify.c)."""
    if p1 >= p0:
        return p0 + (((p1 - p0) * f) >> shift)
    return p0 - (((p0 - p1) * f) >> shift)
