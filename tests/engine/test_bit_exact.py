"""The engine's outputs, bit for bit, on six variants of each frozen test
base (tests/engine/variants.py): a hash of every status, output,
activation, behaviour state and rule strength over 20,000 stateful steps.
The hashes are those of the engine before issue 20 (table format 2, with
and without its speed copies: the same bits), but for one deliberate
change of the runtime's semantics, noted at its hash; a change of the runtime or
of the tables it reads must leave them as they are. A deliberate change of
a base's XML changes its hashes: then check the base against the float
reference (test_agreement.py) and print the new ones with
`.venv/bin/python tests/engine/variants.py NAME`. MARMOT, the living
default, is not pinned here (its tuning moves); test_map_steps.py and the
agreement test cover it."""
from __future__ import annotations

import pytest

import variants as V

GOLDEN = {
    ("product", "whole"): "3cf68bfc84709474",
    ("product", "flat"): "500e2ca5c02dca64",
    ("product", "beh0"): "a01eb5fa0fad051b",
    ("product", "beh1"): "a2ffe6887e806fe7",
    ("product", "clip"): "67d0f6cb3034669d",
    ("product", "height"): "39efba297c5ce97e",
    ("lukasiewicz", "whole"): "2d71096b15983e8a",
    ("lukasiewicz", "flat"): "acb5e01350266966",
    ("lukasiewicz", "beh0"): "d7dc57123f724ee0",
    ("lukasiewicz", "beh1"): "8e0c53d2178f500a",
    ("lukasiewicz", "clip"): "2d71096b15983e8a",
    ("lukasiewicz", "height"): "d1b01272970d38bb",
    ("stages", "whole"): "bc74c9f0673835d7",
    ("stages", "flat"): "05f865cb49418b44",
    ("stages", "beh0"): "e32d384294495985",
    ("stages", "beh1"): "7ff2a2300a165839",
    ("stages", "clip"): "dab038e711121378",
    ("stages", "height"): "f4d3996271abdf87",
    ("wide", "whole"): "23b4d82776a0f1d2",
    ("wide", "flat"): "85c61ffc6423ab70",
    ("wide", "beh0"): "67c622e8e3763db6",
    ("wide", "beh1"): "a6e876a38cca7c94",
    # 2026-12-25: 88bd2ea91526d246 before a circular output whose weighted
    # directions cancel exactly became unsure (rb_defuzz.c, NO_WINDOW): 6
    # of the 20,000 steps differ, each one the float reference calls near a
    # decision, each one from speed 190 mm/s at phy 0 (the first set, N,
    # that no rule chose) to every output defaulted (the stop)
    ("wide", "clip"): "50e8b504dbf6cf9a",
    ("wide", "height"): "24fc5640ad3a7546",
}


@pytest.mark.parametrize("name,kind", sorted(GOLDEN))
def test_outputs_are_the_pinned_bits(name, kind, tmp_path):
    assert V.variant_hash(V.BASES[name], kind, tmp_path) == GOLDEN[(name, kind)]
