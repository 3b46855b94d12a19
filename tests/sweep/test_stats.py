"""Wilson intervals and McNemar's test against values computed by hand."""
import pytest

from robutt_sweep.stats import mcnemar_exact, wilson


def test_wilson_hand_values():
    # k = 40, n = 100: p = 0.4, z^2 = 3.8415; centre (0.4 + 0.019207) / 1.038415 = 0.403700,
    # half 1.96 * sqrt(0.0024 + 0.00009604) / 1.038415 = 0.094296
    lo, hi = wilson(40, 100)
    assert lo == pytest.approx(0.3094, abs=1e-4) and hi == pytest.approx(0.4980, abs=1e-4)
    assert wilson(0, 10)[0] == 0.0 and wilson(0, 10)[1] == pytest.approx(0.2775, abs=1e-4)
    assert wilson(10, 10)[1] == 1.0 and wilson(10, 10)[0] == pytest.approx(0.7225, abs=1e-4)
    assert wilson(0, 0) == (0.0, 1.0)


def test_mcnemar_hand_values():
    # b = 1, c = 9: 2 * (C(10,0) + C(10,1)) / 2^10 = 22 / 1024
    assert mcnemar_exact(1, 9) == pytest.approx(22 / 1024)
    assert mcnemar_exact(9, 1) == mcnemar_exact(1, 9)
    assert mcnemar_exact(5, 5) == 1.0 and mcnemar_exact(0, 0) == 1.0
    # b = 0, c = 6: 2 / 64
    assert mcnemar_exact(0, 6) == pytest.approx(1 / 32)
