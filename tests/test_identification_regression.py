"""Linear regression (thesis 4.3.3): planted parameters, the covariance by hand, the fit (4.19),
refusals."""
import numpy as np
import pytest

from rigtools.identification import linear_regression

THETA = np.array([12.1, -3.4, 0.75])
NAMES = ("K_s", "b_s", "c")


def planted(n=200, sigma=0.5, seed=0):
    rng = np.random.default_rng(seed)
    ys = rng.uniform(0, 9, n)  # potentiometer voltage of Fig. 6.1, say
    phi = np.column_stack([ys, np.ones(n), np.sin(ys)])
    return phi, phi @ THETA + rng.normal(0, sigma, n)


def test_recovers_planted_parameters():
    phi, y = planted()
    fit = linear_regression(phi, y, NAMES)
    assert fit.names == NAMES
    assert np.all(np.abs(fit.theta - THETA) < 3 * fit.std_errors)
    assert fit["K_s"] == fit.theta[0] and fit.std_error("b_s") == fit.std_errors[1]
    # the normal equations (4.36) by hand
    np.testing.assert_allclose(fit.theta, np.linalg.solve(phi.T @ phi, phi.T @ y), rtol=1e-10)
    assert fit.sigma == pytest.approx(0.5, rel=0.15)


def test_covariance_by_hand():
    phi, y = planted(n=60, seed=1)
    fit = linear_regression(phi, y, NAMES)
    resid = y - phi @ fit.theta
    sigma2 = resid @ resid / (60 - 3)
    np.testing.assert_allclose(fit.covariance, sigma2 * np.linalg.inv(phi.T @ phi), rtol=1e-10)
    np.testing.assert_allclose(fit.residual, resid, rtol=0, atol=1e-12)
    assert fit.sigma == pytest.approx(np.sqrt(sigma2), rel=1e-12)


def test_covariance_is_calibrated():
    # over repeated noise on a fixed design, the spread of theta is sigma^2 (Phi^T Phi)^-1
    phi, _ = planted(n=80, seed=2)
    rng = np.random.default_rng(3)
    est = np.array([linear_regression(phi, phi @ THETA + rng.normal(0, 0.5, 80)).theta for _ in range(400)])
    true_cov = 0.25 * np.linalg.inv(phi.T @ phi)
    np.testing.assert_allclose(np.var(est, axis=0, ddof=1), np.diag(true_cov), rtol=0.2)
    assert np.all(np.abs(est.mean(axis=0) - THETA) < 4 * np.sqrt(np.diag(true_cov) / 400))


def test_fit_is_4_19():
    phi, y = planted(seed=4)
    fit = linear_regression(phi, y)
    y_hat = phi @ fit.theta
    expected = 100 * (1 - np.linalg.norm(y - y_hat) / np.linalg.norm(y - y.mean()))
    assert fit.fit_percent == pytest.approx(expected, rel=1e-12)
    assert 90 < fit.fit_percent < 100
    assert fit.names == ("theta1", "theta2", "theta3")


def test_noise_free_is_exact():
    phi, _ = planted(seed=5)
    fit = linear_regression(phi, phi @ THETA, NAMES)
    np.testing.assert_allclose(fit.theta, THETA, rtol=1e-12)
    assert fit.fit_percent == pytest.approx(100.0, abs=1e-9)


def test_rank_deficient_is_refused_naming_parameters():
    phi, y = planted(seed=6)
    bad = np.column_stack([phi[:, 0], phi[:, 1], 2 * phi[:, 0] - phi[:, 1]])
    with pytest.raises(ValueError, match="rank 2 < 3") as info:
        linear_regression(bad, y, NAMES)
    for name in NAMES:
        assert name in str(info.value)
    # an unexciting record: the input constant, so gain and bias are one column
    flat = np.column_stack([np.full(50, 4.0), np.ones(50)])
    with pytest.raises(ValueError, match="K_s, b_s"):
        linear_regression(flat, np.ones(50), ("K_s", "b_s"))


def test_bad_shapes_and_values_refused():
    phi, y = planted(n=20, seed=7)
    with pytest.raises(ValueError, match="20 rows but y has 19"):
        linear_regression(phi, y[:19])
    with pytest.raises(ValueError, match="finite"):
        linear_regression(phi, np.r_[y[:-1], np.nan])
    with pytest.raises(ValueError, match="2 names for 3"):
        linear_regression(phi, y, ("a", "b"))
    with pytest.raises(ValueError, match="3 rows cannot identify 3"):
        linear_regression(phi[:3], y[:3])
