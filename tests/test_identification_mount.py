"""Identifying the linear mount (rigtools.identification.mount): the noise-free fit is exact, the
refusals, the level groups and measured peaks, the starts and the search space."""
import numpy as np
import pytest

from rigtools.identification.mount import (fit_linear_mount, level_groups, linear_mount_space, measured_peaks,
                                           peak_start)
from rigtools.physics.mount import transmissibility
from rigtools.rigs.mount import book_frequencies


def test_level_groups_and_peaks():
    base = np.array([0.49, 0.51, 1.02, 0.98, 2.1, 1.95])
    np.testing.assert_array_equal(level_groups(base), [0, 0, 1, 1, 2, 2])
    data = {"base": base, "f": np.array([7, 8, 7, 8, 8, 9.0]), "y": np.array([1, 2, 5, 3, 4, 9.0])}
    assert measured_peaks(data) == [(0.5, 8.0, 2.0), (1.0, 7.0, 5.0), (2.025, 9.0, 9.0)]


def test_fit_linear_mount_recovers_noise_free_parameters_exactly():
    f = book_frequencies()
    fit = fit_linear_mount(f, np.ones(f.size), transmissibility(f, 8.0, 0.05))
    np.testing.assert_allclose(fit.x, [8.0, 0.05], rtol=1e-7)
    assert fit.fit_percent == pytest.approx(100.0, abs=1e-6)


def test_fit_linear_mount_refuses_what_it_cannot_identify():
    f = book_frequencies()
    with pytest.raises(ValueError, match="did not move"):
        fit_linear_mount(f, np.ones(f.size), np.ones(f.size))
    with pytest.raises(ValueError, match="single frequency"):
        fit_linear_mount(np.full(9, 8.0), np.ones(9), np.ones(9))
    with pytest.raises(ValueError, match="too narrow"):
        fit_linear_mount(np.linspace(7, 9, 9), np.ones(9), transmissibility(np.linspace(7, 9, 9), 8.0, 0.05))
    with pytest.raises(ValueError, match="positive"):
        fit_linear_mount(f, -np.ones(f.size), np.ones(f.size))
    with pytest.raises(ValueError, match="non-finite"):
        fit_linear_mount(f, np.full(f.size, np.nan), np.ones(f.size))


def test_peak_start_and_the_search_space():
    f = np.array([4.0, 6.0, 8.0, 10.0, 14.0])
    y = 20 * np.log10(transmissibility(f, 8.0, 0.1))
    starts = peak_start(f, y)
    assert len(starts) == 6 and starts[0][0] == 8.0
    # |T|max ~ 1 / (2 zeta): the start of zeta from the peak's height
    t = transmissibility(8.0, 8.0, 0.1)
    assert starts[0][1] == pytest.approx(0.5 / np.sqrt(t**2 - 1), rel=1e-12) and starts[1][1] == 3 * starts[0][1]
    assert [s[0] for s in starts[::2]] == [8.0, 6.4, 10.0]
    space = linear_mount_space(f)
    assert space.names == ("fn_Hz", "zeta")
    assert (space["fn_Hz"].lower, space["fn_Hz"].upper) == pytest.approx((1.2, 42.0))
    assert (space["zeta"].lower, space["zeta"].upper) == (1e-3, 2.0)


def test_the_fit_from_a_far_start_and_its_covariance():
    f = book_frequencies()
    rng = np.random.default_rng(2)
    y_noise = 0.05 * rng.standard_normal(f.size)
    top = transmissibility(f, 8.0, 0.05) * 10 ** (y_noise / 20)
    fit = fit_linear_mount(f, np.ones(f.size), top)
    far = fit_linear_mount(f, np.ones(f.size), top, start=[5.0, 0.3])
    np.testing.assert_allclose(far.x, fit.x, rtol=1e-6)
    assert fit["fn_Hz"] == pytest.approx(8.0, abs=3 * fit.std_error("fn_Hz"))
    assert fit.sigma == pytest.approx(0.05, rel=0.35)
