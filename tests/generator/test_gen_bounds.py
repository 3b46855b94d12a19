"""The fixed-point error bound's propagation through a program (bounds.py):
min, max and NOT pass the worst operand's error on unchanged, whatever the
program's length; the other operators add their operands' errors and one
LSB of rounding a step. Hand-computed on small postfix programs."""
from pathlib import Path
from types import SimpleNamespace

import pytest

from robutt_gen import bounds, compile as lower_mod, pipeline
from robutt_gen.compile import OP_AND, OP_CELL, OP_CONST, OP_NOT, OP_OR, TCONORM, TNORM
from robutt_gen.diag import Diagnostics

LSB = bounds.LSB
ROOT = Path(__file__).resolve().parents[2]
MIN, PRODUCT, LUKA = TNORM["min"], TNORM["product"], TNORM["lukasiewicz"]
MAX, PROBSUM, BOUNDED = TCONORM["max"], TCONORM["probsum"], TCONORM["bounded"]


def run(code, tnorm, tconorm, cell=3 * LSB):
    t = SimpleNamespace(code=code)
    return bounds.program_error(t, dict(code=0, len=len(code)), tnorm, tconorm, cell)


def cell(i):
    return (OP_CELL << 12) | i


# AND(c0, OR(c1, NOT c2), c3): postfix c0 c1 c2 NOT OR/2 c3 AND/3
NESTED = [cell(0), cell(1), cell(2), OP_NOT << 12, (OP_OR << 12) | 2, cell(3), (OP_AND << 12) | 3]


def test_min_max_not_keep_the_worst_cell_error():
    assert run(NESTED, MIN, MAX) == pytest.approx(3 * LSB)


def test_a_long_min_max_program_is_no_worse_than_one_cell():
    # OR of 40 ANDs of 5 cells: 240 instructions, still one cell's error
    code = []
    for k in range(40):
        code += [cell(5 * k + j) for j in range(5)] + [(OP_AND << 12) | 5]
    code.append((OP_OR << 12) | 40)
    assert len(code) == 241
    assert run(code, MIN, MAX) == pytest.approx(3 * LSB)


def test_product_adds_its_operands_errors_and_one_lsb_a_step():
    # the inner OR (max) keeps 3; AND/3 by product: 3 + 3 + 3 + 2 steps
    assert run(NESTED, PRODUCT, MAX) == pytest.approx(11 * LSB)
    assert run(NESTED, LUKA, MAX) == pytest.approx(11 * LSB)


def test_probsum_and_bounded_sum_add_too():
    # the inner OR: 3 + 3 + 1 = 7; the outer AND (min): the worst of 3, 7, 3
    assert run(NESTED, MIN, PROBSUM) == pytest.approx(7 * LSB)
    assert run(NESTED, MIN, BOUNDED) == pytest.approx(7 * LSB)
    # both: OR 7, then AND by product 3 + 7 + 3 + 2 = 15
    assert run(NESTED, PRODUCT, PROBSUM) == pytest.approx(15 * LSB)


def test_the_constant_one_is_exact():
    assert run([(OP_CONST << 12) | 1], PRODUCT, PROBSUM) == 0.0
    assert run([(OP_CONST << 12) | 1, cell(0), (OP_AND << 12) | 2], PRODUCT, MAX) == pytest.approx(4 * LSB)


def test_marmot_degree_error_is_its_worst_cell_plus_two_steps():
    """MARMOT is min/max throughout: its bound does not grow with its
    programs (its triggers are 54 instructions long)."""
    kb, _robot, fp = pipeline.load(ROOT / "knowledge" / "marmot", Diagnostics())
    t = lower_mod.lower(kb, fp)
    assert max(b["trigger"]["len"] for b in t.behaviours) >= 54
    worst_cell = max(t.mf_error.values()) + 1.5 * LSB
    assert bounds.degree_error(t) == pytest.approx(worst_cell + 2 * LSB)
