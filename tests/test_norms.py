"""T-norms, S-norms and hedges against hand-computed values; reductions equal folds."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyengine.dsl.statements import HEDGES as DECLARED_HEDGES
from fuzzyengine.fuzzy.norms import HEDGES, SNORMS, TNORMS, aggregate, apply_hedges

A, B = 0.6, 0.7
# (name, expected norm(0.6, 0.7)) -- arithmetic in the comments
T_CASES = [
    ("min", 0.6),
    ("product", 0.42),                               # 0.6 * 0.7
    ("bounded_difference", 0.3),                     # max(0, 0.6 + 0.7 - 1)
    ("drastic_product", 0.0),                        # max(a, b) != 1
    ("einstein_product", 0.42 / 1.12),               # 0.42 / (2 - (1.3 - 0.42))
    ("hamacher_product", 0.42 / 0.88),               # 0.42 / (1.3 - 0.42)
    ("nilpotent_minimum", 0.6),                      # a + b > 1 -> min
]
S_CASES = [
    ("max", 0.7),
    ("probabilistic_sum", 0.88),                     # 1.3 - 0.42
    ("bounded_sum", 1.0),                            # min(1, 1.3)
    ("drastic_sum", 1.0),                            # min(a, b) != 0
    ("einstein_sum", 1.3 / 1.42),                    # 1.3 / (1 + 0.42)
    ("hamacher_sum", (1.3 - 0.84) / 0.58),           # (1.3 - 2*0.42) / (1 - 0.42)
    ("nilpotent_maximum", 1.0),                      # a + b >= 1 -> 1
    ("normalized_sum", 1.0),                         # 1.3 / max(1, 1.3)
    ("unbounded_sum", 1.3),
]


@pytest.mark.parametrize(("name", "expected"), T_CASES)
def test_tnorm_values(name, expected):
    assert TNORMS[name].binary(np.float64(A), np.float64(B)) == pytest.approx(expected, abs=1e-15)


@pytest.mark.parametrize(("name", "expected"), S_CASES)
def test_snorm_values(name, expected):
    assert SNORMS[name].binary(np.float64(A), np.float64(B)) == pytest.approx(expected, abs=1e-15)


def test_edge_cases_of_the_piecewise_norms():
    assert TNORMS["drastic_product"].binary(np.float64(1.0), np.float64(0.3)) == 0.3
    assert TNORMS["hamacher_product"].binary(np.float64(0.0), np.float64(0.0)) == 0.0
    assert TNORMS["nilpotent_minimum"].binary(np.float64(0.3), np.float64(0.4)) == 0.0  # 0.7 <= 1
    assert SNORMS["drastic_sum"].binary(np.float64(0.0), np.float64(0.4)) == 0.4
    assert SNORMS["hamacher_sum"].binary(np.float64(1.0), np.float64(1.0)) == 1.0
    assert SNORMS["nilpotent_maximum"].binary(np.float64(0.2), np.float64(0.3)) == 0.3   # 0.5 < 1
    assert SNORMS["normalized_sum"].binary(np.float64(0.2), np.float64(0.3)) == 0.5


@pytest.mark.parametrize("norm", list(TNORMS.values()) + list(SNORMS.values()), ids=lambda n: n.name)
def test_reduce_equals_left_fold(norm):
    values = np.random.default_rng(7).uniform(0, 1, size=(4, 5))
    fold = values[0]
    for row in values[1:]:
        fold = norm.binary(fold, row)
    np.testing.assert_allclose(norm.reduce(values, axis=0), fold, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(norm.reduce(values.T, axis=1), fold, rtol=1e-15, atol=1e-15)


@pytest.mark.parametrize("name", list(TNORMS))
def test_one_is_the_tnorm_identity_and_zero_absorbs(name):
    x = np.linspace(0, 1, 11)
    np.testing.assert_allclose(TNORMS[name].binary(x, np.ones_like(x)), x, atol=1e-15)
    np.testing.assert_array_equal(TNORMS[name].binary(np.zeros_like(x), x), 0.0)


@pytest.mark.parametrize("name", list(TNORMS))
def test_a_tnorm_with_zero_or_nan_is_never_positive(name):
    """Cell firing drops a combination once its degree is not > 0 (firing._cell_firing):
    sound only if T(0, b) and T(NaN, b), either way round, never exceed 0 for b in [0, 1]."""
    b = np.concatenate([np.linspace(0, 1, 11), EDGES])
    for a in (0.0, np.nan):
        with np.errstate(invalid="ignore"):
            t = np.concatenate([TNORMS[name].binary(np.full_like(b, a), b),
                                TNORMS[name].binary(b, np.full_like(b, a))])
        assert not (t > 0).any(), (a, t)


@pytest.mark.parametrize("name", list(SNORMS))
def test_zero_is_the_snorm_identity(name):
    x = np.linspace(0, 1, 11)
    np.testing.assert_allclose(SNORMS[name].binary(np.zeros_like(x), x), x, atol=1e-15)


def test_aggregate_folds_and_handles_no_values():
    # probabilistic sum of 0.5, 0.5, 0.5: 0.75 then 0.75 + 0.5 - 0.375 = 0.875
    assert aggregate("probabilistic_sum", np.array([0.5, 0.5, 0.5])) == pytest.approx(0.875)
    np.testing.assert_array_equal(aggregate("max", np.zeros((0, 3))), [0.0, 0.0, 0.0])


def test_hedges_apply_right_to_left():
    x = np.array([0.2, 0.8])
    np.testing.assert_allclose(HEDGES["very"](x), [0.04, 0.64])
    np.testing.assert_allclose(HEDGES["somewhat"](x), np.sqrt(x))
    # extremely: 2 * 0.2^2 = 0.08; 1 - 2 * 0.2^2 = 0.92
    np.testing.assert_allclose(HEDGES["extremely"](x), [0.08, 0.92])
    # very not 0.2 = (1 - 0.2)^2 = 0.64; not very 0.2 = 1 - 0.04 = 0.96
    np.testing.assert_allclose(apply_hedges(("very", "not"), x[:1]), [0.64])
    np.testing.assert_allclose(apply_hedges(("not", "very"), x[:1]), [0.96])
    assert set(HEDGES) == set(DECLARED_HEDGES)


EDGES = np.array([0.0, np.nextafter(0.0, 1.0), 1e-300, 0.5, np.nextafter(1.0, 0.0), 1.0])
"""0, 1 and one ulp from each (and a tiny normal number): where formulas cancel or divide."""


ROUNDED_AT_ONE = {"bounded_difference", "nilpotent_minimum"}
"""T-norms whose fuzzylite formula sums its operands, kept as fuzzylite has it (the conformance
tests compare with it): 1 + b rounds to 1 for b below 1.1e-16, so T(1, b) is 0 there, and
bounded_difference(1, 1 - u) = (1 + 1 - u) - 1 rounds to 1, an ulp above the minimum.  An input
a rule does not mention is never folded in as a 1 (tests/test_inference.py)."""


@pytest.mark.parametrize("name", list(TNORMS))
def test_tnorms_at_the_edges_stay_between_zero_and_the_minimum(name):
    """A t-norm lies in [0, min(a, b)], is commutative, and has 1 as identity, at every pair
    of edge values (exactly: these are comparisons, not approximations)."""
    a, b = np.meshgrid(EDGES, EDGES)
    t = TNORMS[name].binary(a, b)
    slack = np.spacing(1.0) / 2 if name in ROUNDED_AT_ONE else 0.0   # one ulp below 1
    above = t > np.minimum(a, b) + slack
    assert np.all((t >= 0.0) & ~above), (a[above], b[above])
    np.testing.assert_array_equal(t, TNORMS[name].binary(b, a))
    identity = TNORMS[name].binary(np.ones_like(EDGES), EDGES)
    if name in ROUNDED_AT_ONE:   # within an ulp of 1 (0 for the tiny ones, 1 for 1 - u)
        np.testing.assert_allclose(identity, EDGES, rtol=0, atol=np.spacing(1.0))
    else:
        np.testing.assert_array_equal(identity, EDGES)


@pytest.mark.parametrize("name", [n for n in SNORMS if n != "unbounded_sum"])
def test_snorms_at_the_edges_stay_between_the_maximum_and_one(name):
    """An s-norm lies in [max(a, b), 1], is commutative, has 0 as identity and 1 absorbs,
    at every pair of edge values (the plain sum is not bounded by 1)."""
    a, b = np.meshgrid(EDGES, EDGES)
    s = SNORMS[name].binary(a, b)
    assert np.all((s <= 1.0) & (s >= np.maximum(a, b))), (a[s > 1.0], b[s > 1.0])
    np.testing.assert_array_equal(s, SNORMS[name].binary(b, a))
    np.testing.assert_array_equal(SNORMS[name].binary(np.zeros_like(EDGES), EDGES), EDGES)
    np.testing.assert_array_equal(SNORMS[name].binary(np.ones_like(EDGES), EDGES), 1.0)


@pytest.mark.parametrize("name", list(TNORMS))
def test_a_fold_leaves_out_the_identities_it_is_told_to(name):
    """T(1, 2.6e-18) is 0 for the summing t-norms (ROUNDED_AT_ONE), but a reduction told that
    the 1 is only a filler gives the other value whole, as every t-norm's identity says."""
    values = np.array([[1.0, 2.6e-18], [2.6e-18, 1.0]])      # rows: the filler first, last
    used = np.array([[False, True], [True, False]])
    np.testing.assert_array_equal(TNORMS[name].reduce(values, axis=1, where=used), 2.6e-18)
