"""Nonlinear least squares (thesis 4.6): Gauss-Newton and Levenberg-Marquardt against closed forms,
against scipy's least_squares, and the curve fit's covariance and refusals."""
import numpy as np
import pytest
from scipy.optimize import least_squares

from rigtools.identification import linear_regression
from rigtools.identification.nls import curve_fit_at, fit_curve, gauss_newton, levenberg_marquardt, numerical_jacobian
from rigtools.physics.mount import transmissibility_db


def decay_problem(seed=0, n=40, sigma=0.01):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 4.0, n)
    y = 2.5 * np.exp(-0.8 * t) + 0.3 + sigma * rng.standard_normal(n)

    def residual(x):
        return y - (x[0] * np.exp(-x[1] * t) + x[2])

    def jac(x):
        e = np.exp(-x[1] * t)
        return -np.column_stack([e, -x[0] * t * e, np.ones_like(t)])

    return t, y, residual, jac


def mount_problem(seed=0):
    rng = np.random.default_rng(seed)
    f = np.geomspace(3.0, 25.0, 30)
    y = transmissibility_db(f, 8.0, 0.05) + 0.05 * rng.standard_normal(f.size)
    return f, y, (lambda th: y - transmissibility_db(f, th[0], th[1]))


def test_gauss_newton_solves_a_linear_problem_in_one_step():
    rng = np.random.default_rng(1)
    phi = rng.normal(size=(25, 3))
    y = phi @ np.array([1.0, -2.0, 0.5]) + 0.1 * rng.normal(size=25)
    res = gauss_newton(lambda x: y - phi @ x, np.zeros(3), jac=lambda x: -phi)
    exact = np.linalg.lstsq(phi, y, rcond=None)[0]
    np.testing.assert_allclose(res.path[1], exact, rtol=1e-12, atol=1e-12)
    assert res.converged and res.iterations <= 2


def test_numerical_jacobian_matches_the_analytic_one():
    _, _, residual, jac = decay_problem()
    x = np.array([2.0, 0.5, 0.1])
    np.testing.assert_allclose(numerical_jacobian(residual, x), jac(x), rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("method", [gauss_newton, levenberg_marquardt])
def test_agrees_with_scipy_least_squares(method):
    _, _, residual, jac = decay_problem()
    x0 = np.array([1.0, 0.3, 0.0])
    ours = method(residual, x0)
    ref = least_squares(residual, x0, jac=jac, xtol=1e-14, ftol=1e-14, gtol=1e-14)
    assert ours.converged
    np.testing.assert_allclose(ours.x, ref.x, rtol=1e-6)
    assert ours.cost == pytest.approx(ref.cost, rel=1e-9)
    np.testing.assert_allclose(ours.x, [2.5, 0.8, 0.3], atol=0.05)  # the planted truth


def test_levenberg_marquardt_solves_rosenbrock():
    def residual(x):
        return np.array([10.0 * (x[1] - x[0] ** 2), 1.0 - x[0]])

    res = levenberg_marquardt(residual, [-1.2, 1.0])
    assert res.converged
    np.testing.assert_allclose(res.x, [1.0, 1.0], atol=1e-6)
    assert np.all(np.diff(res.costs) < 0)  # every accepted step lowers the cost (4.84)


def test_gauss_newton_fails_where_levenberg_marquardt_converges():
    _, _, residual = mount_problem()
    x0 = [16.0, 0.01]  # twice the natural frequency, a fifth of the damping
    gn = gauss_newton(residual, x0, line_search=False)  # the fixed step t = 1 of (4.74)
    lm = levenberg_marquardt(residual, x0)
    assert not gn.converged
    assert lm.converged
    assert lm.x[0] == pytest.approx(8.0, rel=2e-3) and abs(lm.x[1]) == pytest.approx(0.05, rel=0.05)


def test_large_damping_steps_along_steepest_descent():
    _, _, residual, jac = decay_problem()
    x0 = np.array([1.0, 0.3, 0.0])
    res = levenberg_marquardt(residual, x0, jac=jac, lambda0=1e8, max_iterations=1)
    step = res.path[1] - res.path[0]
    grad = jac(x0).T @ residual(x0)
    cosine = -step @ grad / (np.linalg.norm(step) * np.linalg.norm(grad))
    assert cosine > 0.9999
    np.testing.assert_allclose(step, -grad / 1e8, rtol=1e-3)


def test_default_damping_exceeds_the_smallest_eigenvalue():
    _, _, residual, jac = decay_problem()
    x0 = np.array([1.0, 0.3, 0.0])
    res = levenberg_marquardt(residual, x0, jac=jac, max_iterations=1)
    hess = jac(x0).T @ jac(x0)
    assert res.damping[0] >= abs(np.linalg.eigvalsh(hess)[0])
    assert res.damping[0] == pytest.approx(max(abs(np.linalg.eigvalsh(hess)[0]), 1e-3 * hess.diagonal().max()))


def test_fit_curve_of_a_linear_model_is_the_linear_regression():
    rng = np.random.default_rng(3)
    phi = np.column_stack([rng.uniform(0, 9, 50), np.ones(50)])
    y = phi @ np.array([12.1, -3.4]) + rng.normal(0, 0.5, 50)
    fit = fit_curve(lambda x, u: u @ x, phi, y, [1.0, 0.0], names=("K", "b"))
    reg = linear_regression(phi, y, ("K", "b"))
    np.testing.assert_allclose(fit.x, reg.theta, rtol=1e-8)
    np.testing.assert_allclose(fit.covariance, reg.covariance, rtol=1e-6)
    assert fit.sigma == pytest.approx(reg.sigma, rel=1e-8)
    assert fit["K"] == fit.x[0] and fit.std_error("b") == pytest.approx(reg.std_error("b"), rel=1e-6)


def test_fit_curve_standard_errors_are_calibrated():
    f = np.geomspace(3.0, 25.0, 30)
    estimates, errors = [], []
    for seed in range(60):
        rng = np.random.default_rng(seed)
        y = transmissibility_db(f, 8.0, 0.05) + 0.3 * rng.standard_normal(f.size)
        fit = fit_curve(lambda th, u: transmissibility_db(u, th[0], th[1]), f, y, [7.0, 0.08],
                        names=("fn_Hz", "zeta"), bounds=([1.0, 1e-3], [50.0, 2.0]))
        estimates.append(fit.x)
        errors.append(fit.std_errors)
    spread = np.std(estimates, axis=0)
    predicted = np.median(errors, axis=0)
    np.testing.assert_allclose(spread, predicted, rtol=0.3)
    np.testing.assert_allclose(np.mean(estimates, axis=0), [8.0, 0.05], rtol=0.02)


def test_fit_curve_refuses_bad_data():
    f = np.geomspace(3.0, 25.0, 10)
    y = transmissibility_db(f, 8.0, 0.05)
    model = lambda th, u: transmissibility_db(u, th[0], th[1])  # noqa: E731
    bad = y.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        fit_curve(model, f, bad, [7.0, 0.1])
    with pytest.raises(ValueError, match="cannot identify 2 parameters"):
        fit_curve(model, f[:2], y[:2], [7.0, 0.1], names=("fn_Hz", "zeta"))
    with pytest.raises(ValueError, match="one-dimensional"):
        fit_curve(model, f, y[:, None], [7.0, 0.1])
    with pytest.raises(ValueError, match="weights"):
        fit_curve(model, f, y, [7.0, 0.1], weights=-np.ones_like(y))


def test_fit_curve_names_the_parameters_it_cannot_identify():
    t = np.linspace(0, 1, 20)
    y = 3.0 * t
    with pytest.raises(ValueError, match="cannot identify a, b"):
        fit_curve(lambda x, u: x[0] * x[1] * u, t, y, [1.0, 1.0], names=("a", "b"))
    with pytest.raises(ValueError, match="cannot identify c"):
        fit_curve(lambda x, u: x[0] * u + x[1] + 0 * x[2], t, y, [1.0, 1.0, 0.0], names=("a", "b", "c"))


def test_curve_fit_at_the_estimate_is_the_curve_fit():
    f = np.geomspace(3.0, 25.0, 30)
    rng = np.random.default_rng(4)
    y = transmissibility_db(f, 8.0, 0.05) + 0.2 * rng.standard_normal(f.size)
    model = lambda th, u: transmissibility_db(u, th[0], th[1])  # noqa: E731
    w = np.linspace(1.0, 2.0, f.size)
    fit = fit_curve(model, f, y, [7.0, 0.08], names=("fn_Hz", "zeta"), weights=w, xtol=1e-14, ftol=1e-14)
    at = curve_fit_at(model, f, y, fit.x, names=("fn_Hz", "zeta"), weights=w)
    np.testing.assert_array_equal(at.x, fit.x)
    np.testing.assert_allclose(at.residual, fit.residual, rtol=1e-12, atol=1e-14)
    assert at.cost == pytest.approx(fit.cost, rel=1e-12) and at.fit_percent == pytest.approx(fit.fit_percent)
    np.testing.assert_allclose(at.covariance, fit.covariance, rtol=1e-4)
    with pytest.raises(ValueError, match="cannot identify 2 parameters"):
        curve_fit_at(model, f[:2], y[:2], fit.x)
