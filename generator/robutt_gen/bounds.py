"""Error bounds of the fixed-point runtime against the float reference.

The reference and the runtime see the same Q4 inputs. What differs:
  * membership degrees: the table error measured per table by the compiler
    (zero at grid points; at most the interpolation error at a knot that is
    not on the grid) plus Q15 rounding of table entries and interpolation;
  * each t-norm / t-conorm / NOT / desirability step: at most 1 LSB (2^-15);
  * the defuzzifier: Q4 set geometry is exact (breakpoints are whole
    sixteenths), areas and moments are exact integers in 64 bits, and the
    final quotient is taken with the denominator normalised to 14 bits,
    a relative error of at most 2^-13 of the output's span.

A degree error e moves a centroid by at most e / h_max of the distance
between the contributing sets, where h_max >= min_activation is the largest
set activation (smaller activations mean "no rule fired"). The bound below
is that propagation with the degree error of the deepest program.
"""
from __future__ import annotations

from .compile import Tables

LSB = 1.0 / 32768


def degree_error(t: Tables) -> float:
    worst_mf = max(t.mf_error.values(), default=0.0)
    depth = max([r["ante"]["len"] for r in t.rules] + [b["trigger"]["len"] for b in t.behaviours])
    # table rounding (0.5 LSB) + interpolation (1 LSB) + one LSB per instruction
    # + desirability product + aggregation
    return worst_mf + (1.5 + depth + 2) * LSB


def output_bounds(kb, t: Tables) -> dict:
    """Per output: the bound in output units."""
    e = degree_error(t)
    out = {}
    for v, ov in zip(kb.outputs, t.outvars):
        span = v.hi - v.lo
        # the two heaviest sets can be at most half a turn apart on a circular
        # output (unwrapping), and at most the span apart on a linear one
        spread = span / 2 if v.circular else span
        centroid = spread * e / kb.min_activation * 0.25
        division = 2 * span * 2.0 ** -13
        out[v.name] = centroid + division + 1.0 / 16
    return out
