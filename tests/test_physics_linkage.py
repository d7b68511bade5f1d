"""Shaker linkage kinematics (thesis Sections 5.1-5.3, Table 6.1): closed forms against the
thesis's equations, against the numerical routes, and in the limits the thesis takes."""
import numpy as np
import pytest
from scipy.optimize import brentq

from rigtools.physics.linkage import (ShakerGeometry, actuator_length, carriage_distance, crank_angle,
                                      displacement_amplitude, frame_acceleration_basis, frame_displacement_approximate,
                                      frame_position_exact, frame_position_mounted, frame_position_rootfind,
                                      fundamental_amplitude, harmonic_acceleration, harmonic_amplitudes, rocker_angle,
                                      rocker_angle_rootfind)
from rigtools.rigs.shaker import TABLE_6_1

THETA = np.linspace(0.0, 2 * np.pi, 721)
GEOMETRIES = [
    TABLE_6_1,
    TABLE_6_1.with_(r_d=1.0),
    TABLE_6_1.with_(r_A=300.0, r_CA=100.0, r_d=30.0),  # large swing: alpha up to 0.12 rad
]


# --- the rocker angle (5.8a) ------------------------------------------------------------------

@pytest.mark.parametrize("g", GEOMETRIES)
def test_rocker_angle_zero_at_theta_zero(g):
    assert abs(float(rocker_angle(0.0, g))) <= 4e-16
    assert abs(float(rocker_angle(2 * np.pi, g))) <= 1e-14


@pytest.mark.parametrize("g", GEOMETRIES)
def test_rocker_angle_satisfies_5_8a(g):
    alpha = rocker_angle(THETA, g)
    s = np.sqrt(g.r_CA**2 - g.r_d**2)
    # |r_C - r_A| - r_C/A in mm, (5.2)/(5.8a)
    dx = g.r_A + g.r_d * np.cos(THETA) - g.r_A * np.cos(alpha)
    dy = s + g.r_d * np.sin(THETA) - g.r_A * np.sin(alpha)
    assert np.max(np.abs(np.hypot(dx, dy) - g.r_CA)) < 1e-12
    # the branch that oscillates about zero, of the size of the small-angle solution (5.16)
    assert np.max(np.abs(alpha)) < 1.5 * g.r_d / g.r_A
    assert np.max(np.abs(alpha)) > 0.5 * g.r_d / g.r_A


@pytest.mark.parametrize("g", GEOMETRIES)
def test_rocker_angle_equals_rootfind(g):
    theta = THETA[::12]
    closed = rocker_angle(theta, g)
    numeric = np.array([rocker_angle_rootfind(t, g) for t in theta])
    assert np.max(np.abs(closed - numeric)) < 1e-12


def test_rocker_angle_small_angle_limit_5_16():
    # r_d << r_A, r_C/A: alpha -> (r_d / r_A) sin(theta), error of second order in r_d
    g = TABLE_6_1.with_(r_d=0.01)
    alpha = rocker_angle(THETA, g)
    approx = g.r_d / g.r_A * np.sin(THETA)
    assert np.max(np.abs(alpha - approx)) < 1e-4 * np.max(np.abs(approx))


# --- the carriage distance (5.6)/(5.8b) and the frame (5.8c), (5.26) ---------------------------

def test_carriage_distance_in_line_is_5_6():
    g = TABLE_6_1.in_line
    alpha = np.linspace(-0.06, 0.06, 13)
    for x in (5.0, 40.0, 105.0):
        ra = x - g.b - g.x_F  # (5.18): x = r_D/G + x_F + r_a
        # (5.6): r_x = r_D/G + x_F cos(alpha) + sqrt(x_F^2 (cos^2 alpha - 1) + r_a^2), r_D/G = b
        expected = g.b + g.x_F * np.cos(alpha) + np.sqrt(g.x_F**2 * (np.cos(alpha) ** 2 - 1) + ra**2)
        np.testing.assert_allclose(carriage_distance(x, alpha, g), expected, rtol=0, atol=1e-10)


@pytest.mark.parametrize("h", [17.0, -10.0, 30.0])
def test_carriage_distance_at_alpha_zero_is_x(h):
    # (5.27): x is r_x at alpha = 0, whatever the offset
    g = TABLE_6_1.with_(h=h)
    x = np.array([5.0, 33.0, 105.0])
    np.testing.assert_allclose(carriage_distance(x, 0.0, g), x, rtol=0, atol=1e-10)


def test_h_zero_mounted_equals_exact():
    g0 = TABLE_6_1.in_line
    x = np.array([5.0, 25.0, 50.0, 80.0, 105.0])[:, None]
    np.testing.assert_allclose(frame_position_mounted(x, THETA, g0), frame_position_exact(x, THETA, g0),
                               rtol=0, atol=1e-12)
    # frame_position_exact is the in-line linkage whatever h the geometry carries
    np.testing.assert_allclose(frame_position_exact(x, THETA, TABLE_6_1), frame_position_mounted(x, THETA, g0),
                               rtol=0, atol=1e-12)
    # and with h = 17 the two differ (by tenths of a millimetre at small x)
    assert np.max(np.abs(frame_position_mounted(5.0, THETA, TABLE_6_1) - frame_position_exact(5.0, THETA, TABLE_6_1))) > 0.01


@pytest.mark.parametrize("h", [17.0, -10.0, 30.0])
def test_mounted_equals_rootfind(h):
    g = TABLE_6_1.with_(h=h)
    for x in (5.0, 20.0, 45.0, 70.0, 105.0):
        for theta in (0.0, 0.7, 1.9, np.pi, 4.4, 5.9):
            closed = float(frame_position_mounted(x, theta, g))
            numeric = frame_position_rootfind(x, theta, g)
            assert abs(closed - numeric) < 1e-9, (x, theta, h)


def _frame_by_beta(x, theta, g):
    """The thesis's own route for (5.26): alpha from (5.26a), beta from (5.26b) by a root find,
    r_x = h cot(beta) + b (5.26c), y_E from (5.26d)."""
    alpha = rocker_angle_rootfind(theta, g)
    ra = x - g.b - g.x_F  # (5.27)

    def eq_5_26b(beta):
        r = g.h * np.sqrt(1.0 / np.tan(beta) ** 2 + 1.0)
        return (r * np.cos(alpha - beta) - g.x_F) ** 2 + (r * np.sin(alpha - beta) + g.h) ** 2 - ra**2

    beta0 = np.arctan2(g.h, x - g.b)  # (5.21) at alpha = 0
    beta = brentq(eq_5_26b, beta0 - 0.2, beta0 + 0.2, xtol=1e-15)
    rx = g.h / np.tan(beta) + g.b
    return rx * np.sin(alpha) + np.sqrt(g.r_ED**2 - (g.x_E - rx * np.cos(alpha)) ** 2)


def test_mounted_equals_thesis_beta_route():
    g = TABLE_6_1
    for x in (5.0, 30.0, 60.0, 105.0):
        for theta in (0.3, 1.6, 2.8, 4.0, 5.5):
            assert abs(float(frame_position_mounted(x, theta, g)) - _frame_by_beta(x, theta, g)) < 1e-9


@pytest.mark.parametrize("h", [0.0, 17.0])
def test_frame_height_at_alpha_zero(h):
    # theta = 0 gives alpha = 0 and r_x = x, so (5.8c) is y_E = sqrt(r_E/D^2 - (x_E - x)^2)
    g = TABLE_6_1.with_(h=h)
    x = np.array([5.0, 50.0, 101.0, 105.0])
    expected = np.sqrt(g.r_ED**2 - (g.x_E - x) ** 2)
    np.testing.assert_allclose(frame_position_mounted(x, 0.0, g), expected, rtol=0, atol=1e-10)
    if h == 0.0:
        np.testing.assert_allclose(frame_position_exact(x, 0.0, g), expected, rtol=0, atol=1e-10)
    assert float(frame_position_mounted(101.0, 0.0, g)) == pytest.approx(175.0, abs=1e-10)


# --- the approximate solution (5.20) and its limit ------------------------------------------

def test_displacement_amplitude_5_20():
    x = np.array([0.0, 5.0, 50.0, 105.0, 207.0])
    np.testing.assert_allclose(displacement_amplitude(x, TABLE_6_1), x * 9.0 / 207.0, rtol=1e-15)
    # x = r_A gives the full eccentricity r_d (Section 5.1.1)
    assert float(displacement_amplitude(207.0, TABLE_6_1)) == pytest.approx(9.0, rel=1e-15)
    np.testing.assert_allclose(frame_displacement_approximate(50.0, THETA, TABLE_6_1),
                               50.0 * 9.0 / 207.0 * np.sin(THETA), rtol=0, atol=1e-14)


@pytest.mark.parametrize("x", [5.0, 30.0, 60.0, 100.0])
def test_small_angle_limit_of_exact_linkage(x):
    g = TABLE_6_1.with_(r_d=0.01).in_line
    h = harmonic_amplitudes(x, g, n_harmonics=3, mounted=False)
    a = float(displacement_amplitude(x, g))
    assert abs(h[0] / a - 1.0) < 1e-3
    assert h[1] / h[0] < 1e-3
    assert h[2] / h[0] < 1e-3


def test_second_harmonic_grows_with_eccentricity():
    # the same measure is far from zero at the real eccentricity: the limit test can fail
    h = harmonic_amplitudes(5.0, TABLE_6_1, n_harmonics=2, mounted=False)
    assert h[1] / h[0] > 0.05


def test_harmonics_of_a_known_motion():
    # fundamental_amplitude is harmonic 1 of harmonic_amplitudes; the shape is x.shape + (n,)
    x = np.array([[5.0, 50.0], [80.0, 105.0]])
    h = harmonic_amplitudes(x, TABLE_6_1, n_harmonics=4, n_samples=64)
    assert h.shape == (2, 2, 4)
    np.testing.assert_allclose(fundamental_amplitude(x, TABLE_6_1, n_samples=64), h[..., 0], rtol=1e-12)


def test_mounting_offset_matters_at_small_x():
    g = TABLE_6_1  # h = 17 mm
    assert float(fundamental_amplitude(5.0, g)) > float(displacement_amplitude(5.0, g)) * 1.1
    a100 = float(displacement_amplitude(100.0, g))
    assert abs(float(fundamental_amplitude(100.0, g)) / a100 - 1.0) < 0.01
    # in line, the exact linkage stays close to A(x) at small x too
    assert abs(float(fundamental_amplitude(5.0, g, mounted=False)) / float(displacement_amplitude(5.0, g)) - 1) < 0.01


# --- refusals -------------------------------------------------------------------------------

@pytest.mark.parametrize("field", ["r_A", "r_CA", "r_ED", "r_d", "x0"])
@pytest.mark.parametrize("value", [0.0, -3.0, np.nan])
def test_geometry_refuses_non_positive_lengths(field, value):
    with pytest.raises(ValueError, match=field):
        TABLE_6_1.with_(**{field: value})


@pytest.mark.parametrize("field", ["x_E", "x_F", "b", "h"])
def test_geometry_refuses_non_finite_positions(field):
    with pytest.raises(ValueError, match=field):
        TABLE_6_1.with_(**{field: np.inf})


@pytest.mark.parametrize("r_ca", [9.0, 5.0])
def test_geometry_refuses_shank_not_longer_than_eccentricity(r_ca):
    with pytest.raises(ValueError, match="r_CA"):
        TABLE_6_1.with_(r_CA=r_ca, r_d=9.0)
    TABLE_6_1.with_(r_CA=9.001, r_d=9.0)  # just longer is a linkage


def test_unreachable_frame_is_refused():
    # the bar E-D (175 mm) cannot reach the guide at x_E = 101 from x far beyond it
    with pytest.raises(ValueError, match="E-D"):
        frame_position_mounted(400.0, 0.0, TABLE_6_1)


def test_geometry_has_no_defaults():
    # the dimensions are the rig's (rigtools.rigs.shaker), not the law's
    with pytest.raises(TypeError):
        ShakerGeometry()


# --- the crank angle of a rippling motor and the frame's acceleration under it ----------------

def test_crank_angle_without_ripple_is_omega_t():
    t = np.linspace(0.0, 1.0, 11)
    theta, speed, accel = crank_angle(t, 100.0)
    np.testing.assert_array_equal(theta, 100.0 * t)
    assert speed is None and accel is None


def test_crank_angle_derivatives_by_finite_differences():
    # theta(t) = w t + (depth w / w_r) sin(w_r t + psi); speed = theta'/w, accel = theta''/w^2
    w, w_r, depth, psi = 100.0, 12.0, 0.03, 0.7
    dt = 1e-5
    t = np.arange(0.0, 0.5, dt)
    theta, speed, accel = crank_angle(t, w, w_r, depth * np.cos(psi), depth * np.sin(psi))
    np.testing.assert_allclose(theta, w * t + depth * w / w_r * np.sin(w_r * t + psi), rtol=0, atol=1e-12)
    np.testing.assert_allclose(speed, 1 + depth * np.cos(w_r * t + psi), rtol=0, atol=1e-14)
    d1 = np.gradient(theta, dt) / w
    d2 = np.gradient(np.gradient(theta, dt), dt) / w**2
    np.testing.assert_allclose(speed[2:-2], d1[2:-2], rtol=0, atol=1e-8)
    np.testing.assert_allclose(accel[2:-2], d2[2:-2], rtol=0, atol=1e-5)


def test_harmonic_acceleration_is_the_second_derivative():
    # a_k = d^2/dt^2 of -cos(k theta) / (k w)^2, with theta from the rippling crank
    w, w_r, k = 80.0, 9.0, 3
    dt = 1e-5
    t = np.arange(0.0, 0.3, dt)
    theta, speed, accel = crank_angle(t, w, w_r, 0.02, -0.01)
    ac, asn = harmonic_acceleration(k, theta, speed, accel)
    for col, motion in ((ac, -np.cos(k * theta)), (asn, -np.sin(k * theta))):
        numeric = np.gradient(np.gradient(motion / (k * w) ** 2, dt), dt)
        np.testing.assert_allclose(col[3:-3], numeric[3:-3], rtol=0, atol=2e-5)
    # at a constant speed they are the tone's cosine and sine
    c, s = harmonic_acceleration(2, w * t)
    np.testing.assert_array_equal(c, np.cos(2 * w * t))
    np.testing.assert_array_equal(s, np.sin(2 * w * t))


def test_frame_acceleration_basis_columns():
    t = np.linspace(0.0, 0.2, 201)
    basis = frame_acceleration_basis(t, 50.0, 3)
    assert basis.shape == (201, 7)
    np.testing.assert_array_equal(basis[:, 0], 1.0)
    np.testing.assert_allclose(basis[:, 5], np.cos(3 * 50.0 * t), rtol=0, atol=1e-13)
    rippled = frame_acceleration_basis(t, 50.0, 2, (5.0, 0.01, 0.0))
    theta, speed, accel = crank_angle(t, 50.0, 5.0, 0.01, 0.0)
    np.testing.assert_allclose(rippled[:, 1:3], np.column_stack(harmonic_acceleration(1, theta, speed, accel)))
