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

A cell's error is taken as its table's (the worst table, plus 1.5 LSB of
rounding and interpolation): exact for a base of min and max, which is
every shipped one; with product or a sum across a cell's sets and
objects, the cell's own operators could add more, which this bound does
not count (docs/navigation.md, *Round 8*).

A program (trigger or antecedent) carries that error through its
operators, walked as the runtime runs the postfix code: NOT (1 - x),
min and max are exact on Q15 integers and move a result by no more than the
worst of their operands' errors, so a min/max program of any length is as
far off as its worst cell; any other T-norm or T-conorm (product,
Lukasiewicz, probabilistic and bounded sums) may add its operands' errors
(each has slopes at most 1 in every operand) plus 1 LSB of rounding a step.

A degree error e moves a centroid by at most e / h_max of the distance
between the contributing sets, where h_max >= min_activation is the largest
set activation (smaller activations mean "no rule fired"). The bound below
is that propagation with the degree error of the worst program.
"""
from __future__ import annotations

from .compile import OP_AND, OP_CELL, OP_CONST, OP_NOT, TCONORM, TNORM, Tables

LSB = 1.0 / 32768


def program_error(t: Tables, prog: dict, tnorm: int, tconorm: int, cell: float) -> float:
    """The error of one program's result, each cell off by at most `cell`."""
    stack = []
    for insn in t.code[prog["code"]:prog["code"] + prog["len"]]:
        op, arg = insn >> 12, insn & 0x0FFF
        if op == OP_CELL:
            stack.append(cell)
        elif op == OP_CONST:
            stack.append(0.0)  # the constant 1, exact
        elif op != OP_NOT:  # NOT: 1 - x, exact
            xs = stack[-arg:]
            del stack[-arg:]
            exact = tnorm == TNORM["min"] if op == OP_AND else tconorm == TCONORM["max"]
            stack.append(max(xs) if exact else sum(xs) + (arg - 1) * LSB)
    return stack[0]


def degree_error(t: Tables) -> float:
    # a cell: its table's error + table rounding (0.5 LSB) + interpolation (1 LSB)
    cell = max(t.mf_error.values(), default=0.0) + 1.5 * LSB
    worst = cell
    for b in t.behaviours:
        progs = [b["trigger"]] + [r["ante"] for r in t.rules[b["first_rule"]:b["first_rule"] + b["n_rules"]]]
        worst = max([worst] + [program_error(t, p, b["tnorm"], b["tconorm"], cell) for p in progs])
    # + the desirability product and the aggregation, 1 LSB each
    return worst + 2 * LSB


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
