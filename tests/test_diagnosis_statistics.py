"""Statistics of the diagnosis: the fit (4.19), whiteness, k-fold splits, the improvement test,
effective samples and the structure test, against closed forms and planted truths."""
import numpy as np
import pytest
from scipy import stats

from rigtools.diagnosis.statistics import (
    effective_samples,
    fit_percent,
    improvement_test,
    kfold_indices,
    structure_test,
    whiteness,
)


def ar1(n, rho, seed):
    rng = np.random.default_rng(seed)
    e = rng.standard_normal(n + 200)
    x = np.empty_like(e)
    x[0] = e[0]
    for k in range(1, e.size):
        x[k] = rho * x[k - 1] + e[k]
    return x[200:]


# --- fit_percent (4.19) -------------------------------------------------------------------------

Y = np.array([1.0, 4.0, 2.0, 8.0, 5.0, 7.0])


def test_fit_percent_closed_forms():
    assert fit_percent(Y, Y) == 100.0
    assert fit_percent(Y, np.full_like(Y, Y.mean())) == pytest.approx(0.0, abs=1e-12)
    for c in (0.3, -0.5, 2.0):
        # ||y - y_hat|| = |c| ||y - mean||  ->  100 (1 - |c|)
        assert fit_percent(Y, Y + c * (Y - Y.mean())) == pytest.approx(100 * (1 - abs(c)), abs=1e-10)
    # by hand: y_hat off by 1 everywhere
    expected = 100 * (1 - np.sqrt(Y.size) / np.sqrt(np.sum((Y - Y.mean()) ** 2)))
    assert fit_percent(Y, Y + 1.0) == pytest.approx(expected, rel=1e-12)


def test_fit_percent_refuses():
    with pytest.raises(ValueError, match="6 values but y_hat has 5"):
        fit_percent(Y, Y[:5])
    with pytest.raises(ValueError, match="constant"):
        fit_percent(np.full(5, 3.0), np.arange(5.0))
    with pytest.raises(ValueError, match="at least two"):
        fit_percent([1.0], [1.0])


# --- whiteness --------------------------------------------------------------------------------

def test_whiteness_bound():
    w = whiteness(np.random.default_rng(1).standard_normal(400))
    assert w.bound == pytest.approx(stats.norm.ppf(0.975) / np.sqrt(400), rel=1e-12)
    assert w.bound == pytest.approx(1.96 / 20, abs=1e-5)
    assert w.autocorrelation.shape == (20,)
    assert whiteness(np.random.default_rng(1).standard_normal(400), confidence=0.99).bound == pytest.approx(
        2.5758 / 20, abs=1e-4)


def test_whiteness_of_white_noise():
    w = whiteness(np.random.default_rng(11).standard_normal(400))
    assert w.fraction_outside <= 0.15
    assert w.p_value > 0.01


def test_whiteness_p_value_is_calibrated():
    # under white noise, p < 0.05 in about 5 % of records
    rng = np.random.default_rng(12)
    rejections = np.mean([whiteness(rng.standard_normal(400)).p_value < 0.05 for _ in range(300)])
    assert 0.015 < rejections < 0.10


def test_whiteness_of_ar1():
    w = whiteness(ar1(4000, 0.8, seed=3), max_lag=10)
    assert w.autocorrelation[0] == pytest.approx(0.8, abs=0.05)
    assert w.autocorrelation[1] == pytest.approx(0.64, abs=0.07)
    assert w.p_value < 1e-6
    assert w.fraction_outside == 1.0


def test_whiteness_ljung_box_by_hand():
    e = ar1(300, 0.3, seed=4)
    w = whiteness(e, max_lag=5)
    d = e - e.mean()
    r = np.array([d[k:] @ d[:-k] for k in range(1, 6)]) / (d @ d)
    q = 300 * 302 * np.sum(r**2 / (300 - np.arange(1, 6)))
    np.testing.assert_allclose(w.autocorrelation, r, rtol=1e-12)
    assert w.q == pytest.approx(q, rel=1e-12)
    assert w.p_value == pytest.approx(stats.chi2.sf(q, 5), rel=1e-10)


def test_whiteness_refuses():
    with pytest.raises(ValueError, match="too few"):
        whiteness(np.ones(30), max_lag=20)
    with pytest.raises(ValueError, match="zero"):
        whiteness(np.zeros(100))


# --- kfold_indices ------------------------------------------------------------------------------

@pytest.mark.parametrize("n, k", [(10, 5), (37, 5), (100, 3), (8, 4)])
def test_kfold_partitions(n, k):
    folds = kfold_indices(n, k, seed=0)
    assert len(folds) == k
    tests = np.concatenate([test for _, test in folds])
    np.testing.assert_array_equal(np.sort(tests), np.arange(n))  # every row tested exactly once
    sizes = [test.size for _, test in folds]
    assert max(sizes) - min(sizes) <= 1
    for train, test in folds:
        np.testing.assert_array_equal(np.sort(np.concatenate([train, test])), np.arange(n))
        assert np.intersect1d(train, test).size == 0


def test_kfold_is_deterministic():
    a, b = kfold_indices(50, 5, seed=3), kfold_indices(50, 5, seed=3)
    for (tr1, te1), (tr2, te2) in zip(a, b):
        np.testing.assert_array_equal(tr1, tr2)
        np.testing.assert_array_equal(te1, te2)
    c = kfold_indices(50, 5, seed=4)
    assert any(not np.array_equal(x[1], y[1]) for x, y in zip(a, c))
    # shuffled, not contiguous blocks
    assert not np.array_equal(a[0][1], np.arange(10))


def test_kfold_refuses_too_few_rows():
    with pytest.raises(ValueError, match="at least 10 rows"):
        kfold_indices(9, 5)
    kfold_indices(10, 5)


# --- improvement_test -------------------------------------------------------------------------

def test_improvement_identical_errors():
    e = np.random.default_rng(5).standard_normal(100)
    imp = improvement_test(e, e.copy(), extra_parameters=2)
    assert imp.p_value == 1.0
    assert imp.reduction == 0.0
    assert not imp.significant(0.05, 0.0)


def test_improvement_half_errors():
    n = 100
    e = np.random.default_rng(6).standard_normal(n)
    imp = improvement_test(e, 0.5 * e, extra_parameters=1)
    assert imp.reduction == pytest.approx(0.5, rel=1e-12)
    # F = ((S - S/4) / 1) / ((S/4) / (n - 2)) = 3 (n - 2)
    assert imp.f == pytest.approx(3 * (n - 2), rel=1e-12)
    assert imp.p_value == pytest.approx(stats.f.sf(3 * (n - 2), 1, n - 2), rel=1e-8)
    assert imp.p_value < 1e-20
    assert imp.n_effective == n
    assert imp.significant(1e-3, 0.05)


def test_improvement_worse_model_is_not_significant():
    e = np.random.default_rng(7).standard_normal(100)
    imp = improvement_test(e, 1.5 * e)
    assert imp.p_value == 1.0 and imp.reduction < 0


def test_improvement_correlated_counts_effective_samples():
    e = ar1(2000, 0.6, seed=8)
    new = 0.9 * e
    white = improvement_test(e, new)
    corr = improvement_test(e, new, correlated=True)
    assert corr.n_effective == pytest.approx(effective_samples(new))
    assert corr.n_effective < 0.5 * white.n_effective
    assert corr.p_value > white.p_value


def test_improvement_refuses_length_mismatch():
    with pytest.raises(ValueError, match="length"):
        improvement_test(np.ones(10), np.ones(9))


# --- effective_samples ------------------------------------------------------------------------

def test_effective_samples_white():
    n = 4000
    assert effective_samples(np.random.default_rng(9).standard_normal(n)) == pytest.approx(n, rel=0.1)


@pytest.mark.parametrize("seed", [10, 11, 12])
def test_effective_samples_ar1(seed):
    n, rho = 4000, 0.6
    expected = n * (1 - rho) / (1 + rho)  # = n / 4
    assert effective_samples(ar1(n, rho, seed)) == pytest.approx(expected, rel=0.3)


# --- structure_test ---------------------------------------------------------------------------

def test_structure_finds_a_quadratic():
    rng = np.random.default_rng(13)
    z = rng.uniform(-10, 10, 500)
    resid = 0.01 * z**2 + rng.normal(0, 0.1, z.size)
    s = structure_test(resid, z, "z")
    assert s.regressor == "z" and s.degree == 3
    assert s.p_value < 1e-6
    # var(0.01 z^2) = 1e-4 (E z^4 - (E z^2)^2) = 1e-4 (2000 - 1111.1) = 0.0889; noise 0.01
    assert 0.86 < s.r_squared < 0.94


def test_structure_of_pure_noise():
    rng = np.random.default_rng(14)
    z = rng.uniform(-10, 10, 500)
    s = structure_test(rng.normal(0, 0.1, z.size), z, "z")
    assert s.p_value > 1e-3
    assert s.r_squared < 0.03


def test_structure_degenerate_regressor():
    # a constant regressor explains nothing; two values allow degree 1 only
    e = np.random.default_rng(15).standard_normal(50)
    assert structure_test(e, np.ones(50), "c").p_value == 1.0
    assert structure_test(e, np.r_[np.zeros(25), np.ones(25)], "two").degree == 1
    with pytest.raises(ValueError, match="length"):
        structure_test(e, np.ones(49), "c")
