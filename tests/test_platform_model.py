"""The platform's axis model (paper eq. 1-10), its parameter set, the pneumatic balance of z
and the chapter's figures, against closed forms."""
import math

import matplotlib

matplotlib.use("Agg")

import control as ct  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import scipy.linalg  # noqa: E402

from rigtools.physics import axis as am
from rigtools.figures import platform as figures
from rigtools.physics import pneumatic as pn
from rigtools.rigs.platform import AXES, GRAVITY, LIMITS, axis, parameter_table

NAMES = ("x", "y", "z")
TAU = 2 * math.pi


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def response(system, output, input, f_Hz):
    return figures.frequency_response(system, output, input, f_Hz)


def characteristic(J_screw_side, Jm, c, cb, k):
    """det(M s^2 + C s + K) of eq. (8) as a polynomial (highest power first)."""
    a = np.array([J_screw_side, c + cb, k])
    b = np.array([Jm, cb, k])
    return np.polysub(np.polymul(a, b), np.polymul([cb, k], [cb, k]))


# -- the parameter set ----------------------------------------------------------------------

def test_reflected_inertias_and_effective_mass():
    p = axis("x")
    r = 0.020 / TAU
    assert p.r_m_per_rad == pytest.approx(3.183e-3, rel=1e-4)
    assert p.J_star_kgm2 == pytest.approx(p.J_screw_kgm2 + 7.5 * r * r, rel=1e-12)
    assert p.effective_mass_kg == pytest.approx(7.5 + (p.J_screw_kgm2 + p.J_motor_kgm2) / r**2, rel=1e-12)
    assert p.torque_max_Nm == pytest.approx(500.0 * r, rel=1e-12)
    # 500 N must give the paper's 45 m/s^2: an effective mass below 500 / 45 = 11.1 kg
    assert 500.0 / 45.0 == pytest.approx(11.11, abs=0.01)
    assert p.effective_mass_kg < 500.0 / 45.0


@pytest.mark.parametrize("name, a_min", [("x", 45.0), ("y", 45.0), ("z", 50.0)])
def test_every_axis_reaches_the_papers_acceleration(name, a_min):
    p = axis(name)
    assert p.acceleration_max_m_per_s2 == pytest.approx(p.force_max_N / p.effective_mass_kg)
    assert a_min <= p.acceleration_max_m_per_s2 < 1.2 * a_min


def test_limits_as_printed_and_as_read():
    assert LIMITS["maximum force, vertical"] == ("600 kN", "600 N")
    assert LIMITS["upper base"] == ("4 m x 4 m", "0.4 m x 0.4 m")
    assert axis("z").force_max_N == 600.0 and axis("x").force_max_N == 500.0
    rows = {row[0]: row[1:] for row in parameter_table()}
    assert rows["belt frequency [Hz]"] == ("48", "45", "52")
    assert rows["stroke [mm]"] == ("200", "200", "200")


def test_unknown_axis_is_refused():
    with pytest.raises(ValueError, match="unknown axis 'w'"):
        axis("w")


# -- eq. (5)-(8): the matrices and the belt modes ------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_belt_stiffness_matrix_of_a_one_to_one_belt(name):
    M, C, K = am.matrices(axis(name))
    k = axis(name).k_belt_Nm_per_rad
    assert K[0, 0] == K[1, 1] == -K[0, 1] == -K[1, 0] == pytest.approx(k)
    np.testing.assert_allclose(K @ [1.0, 1.0], 0.0, atol=1e-12)   # a rigid rotation stores nothing
    np.testing.assert_allclose(C @ [1.0, 1.0], [axis(name).c_Nms, 0.0], rtol=1e-12)  # only c to ground
    assert np.all(np.diag(M) == [axis(name).J_star_kgm2, axis(name).J_motor_star_kgm2])


@pytest.mark.parametrize("name", NAMES)
def test_belt_mode_from_the_two_by_two_eigenproblem(name):
    p = axis(name)
    M, C, K = am.matrices(p)
    w2, phi = scipy.linalg.eigh(K, M)
    assert w2[0] == pytest.approx(0.0, abs=1e-6 * w2[1])
    closed = p.k_belt_Nm_per_rad * (1 / p.J_star_kgm2 + 1 / p.J_motor_star_kgm2)
    assert w2[1] == pytest.approx(closed, rel=1e-12)
    assert math.sqrt(w2[1]) / TAU == pytest.approx(p.belt_frequency_Hz, rel=1e-12)
    assert am.belt_modes(p)["free_Hz"] == pytest.approx(p.belt_frequency_Hz, rel=1e-12)
    # the belt mode has no momentum: J* phi_s + J_m phi_m = 0
    assert phi[:, 1] @ np.diag(M) == pytest.approx(0.0, abs=1e-12 * np.abs(phi[:, 1]).max())
    f, shapes = figures.mode_shapes(p)
    np.testing.assert_allclose(f, [0.0, p.belt_frequency_Hz], atol=1e-6)
    np.testing.assert_allclose(shapes[:, 0], [1.0, 1.0], rtol=1e-9)
    np.testing.assert_allclose(shapes[:, 1], [-p.J_motor_star_kgm2 / p.J_star_kgm2, 1.0], rtol=1e-9)


@pytest.mark.parametrize("name", NAMES)
def test_anti_resonances_are_the_one_sided_belt_frequencies(name):
    p = axis(name)
    modes = am.belt_modes(p)
    k = p.k_belt_Nm_per_rad
    assert modes["locked_motor_Hz"] == pytest.approx(math.sqrt(k / p.J_star_kgm2) / TAU, rel=1e-12)
    assert modes["antiresonance_Hz"] == pytest.approx(math.sqrt(k / p.J_motor_star_kgm2) / TAU, rel=1e-12)
    # motor torque -> motor encoder (collocated): zeros at J* s^2 + (c + c_b) s + k + k_pn r^2 = 0,
    # the screw side alone on the belt (and on the balance spring, on z)
    z = ct.zeros(am.base_excited_plant(p)[3, 0])
    z = z[np.abs(z.imag) > 1.0]
    k_screw = k + p.balance_stiffness_N_per_m * p.r_m_per_rad**2
    np.testing.assert_allclose(np.abs(z), math.sqrt(k_screw / p.J_star_kgm2), rtol=1e-6)
    # disturbance torque -> screw: zeros at J_m s^2 + c_b s + k = 0, the motor as an absorber
    z = ct.zeros(am.axis_state_space(p)[0, 1])
    z = z[np.abs(z.imag) > 1.0]
    np.testing.assert_allclose(np.abs(z), TAU * modes["antiresonance_Hz"], rtol=1e-6)
    # motor torque -> upper base travel (non-collocated): no oscillatory zero
    z = ct.zeros(am.base_excited_plant(p)[1, 0])
    assert np.all(np.abs(z.imag) < 1e-6)


# -- eq. (10): the state space and its poles -------------------------------------------------

@pytest.mark.parametrize("name", ["x", "y"])
def test_poles_rigid_body_viscous_and_belt(name):
    p = axis(name)
    poles = am.axis_state_space(p).poles()
    w_belt = TAU * p.belt_frequency_Hz
    real = np.sort(poles[np.abs(poles.imag) < 1e-9].real)
    pair = poles[poles.imag > 1e-9]
    assert len(real) == 2 and len(pair) == 1
    assert real[1] == pytest.approx(0.0, abs=1e-9 * w_belt)                      # rigid-body mode
    assert real[0] == pytest.approx(-p.c_Nms / p.J_total_kgm2, rel=2e-3)         # viscous pole
    assert abs(pair[0]) == pytest.approx(w_belt, rel=1e-3)                        # belt mode
    # its damping: the belt's own plus the screw's viscous c, weighted by the mode shape
    phi = np.array([-p.J_motor_star_kgm2 / p.J_star_kgm2, 1.0])
    M, C, _ = am.matrices(p)
    zeta = (phi @ C @ phi) / (2 * w_belt * (phi @ M @ phi))
    assert -pair[0].real / abs(pair[0]) == pytest.approx(zeta, rel=0.02)
    assert zeta > p.belt_damping


def test_the_balance_spring_of_z_moves_the_rigid_body_poles():
    p = axis("z")
    r, J = p.r_m_per_rad, p.J_total_kgm2
    rigid = am.rigid_plant(p).poles()
    assert np.prod(rigid).real == pytest.approx(p.balance_stiffness_N_per_m * r * r / J, rel=1e-9)
    assert -np.sum(rigid).real == pytest.approx(p.c_Nms / J, rel=1e-9)
    two = am.base_excited_plant(p).poles()
    slow = two[np.abs(two) < 50.0]
    np.testing.assert_allclose(np.sort_complex(slow), np.sort_complex(rigid), rtol=2e-3)


@pytest.mark.parametrize("name", NAMES)
def test_base_excitation_enters_as_the_disturbance_torque(name):
    p = axis(name)
    r, M = p.r_m_per_rad, p.moving_mass_kg
    sys, base = am.axis_state_space(p), am.base_excited_plant(p)
    f = np.array([0.7, 5.0, 30.0, 120.0])
    # T_d = -M r a_b, a_top = a_b + r theta'', x = r theta, x_m = r theta_m
    if not p.balance_stiffness_N_per_m:
        np.testing.assert_allclose(response(base, "a_top", "T_m", f), r * response(sys, "alpha", "T_m", f),
                                   rtol=1e-9)
        np.testing.assert_allclose(response(base, "a_top", "a_b", f),
                                   1 - M * r * r * response(sys, "alpha", "T_d", f), rtol=1e-9)
        np.testing.assert_allclose(response(base, "x_m", "T_m", f), r * response(sys, "theta_m", "T_m", f),
                                   rtol=1e-9)
        np.testing.assert_allclose(response(base, "x", "a_b", f), -M * r * r * response(sys, "theta", "T_d", f),
                                   rtol=1e-9)
    s = 2j * np.pi * f
    np.testing.assert_allclose(response(base, "v", "T_m", f), s * response(base, "x", "T_m", f), rtol=1e-9)
    np.testing.assert_allclose(response(base, "a_top", "T_m", f), s * s * response(base, "x", "T_m", f),
                               rtol=1e-9)


# -- limits: rigid body, DC, high frequency ---------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_a_stiff_belt_gives_the_rigid_axis(name):
    stiff = axis(name).with_(belt_frequency_Hz=5000.0)
    f = np.geomspace(0.1, 50.0, 40)
    two, rigid = am.base_excited_plant(stiff), am.rigid_plant(stiff)
    for out, inp in (("a_top", "T_m"), ("x", "T_m"), ("x_m", "T_m"), ("a_top", "a_b"), ("x", "a_b")):
        np.testing.assert_allclose(response(two, out, inp, f), response(rigid, out, inp, f), rtol=2e-3,
                                   err_msg=f"{out} / {inp}")


@pytest.mark.parametrize("name", ["x", "y"])
def test_dc_and_high_frequency_gains_of_a_free_axis(name):
    p = axis(name)
    r = p.r_m_per_rad
    tiny = np.array([1e-7])
    for plant in (am.base_excited_plant(p), am.rigid_plant(p)):
        assert response(plant, "v", "T_m", tiny)[0].real == pytest.approx(r / p.c_Nms, rel=1e-5)
        assert response(plant, "a_top", "a_b", tiny)[0].real == pytest.approx(1.0, rel=1e-6)
    # above the viscous corner the rigid axis is a mass: a / T = r / J_tot = 1 / (m_eff r)
    high = response(am.rigid_plant(p), "a_top", "T_m", np.array([1e4]))[0]
    assert abs(high) == pytest.approx(1 / (p.effective_mass_kg * r), rel=1e-6)
    # the two-inertia axis agrees between the viscous corner and the anti-resonance...
    mid = response(am.base_excited_plant(p), "a_top", "T_m", np.array([8.0]))[0]
    assert abs(mid) == pytest.approx(1 / (p.effective_mass_kg * r), rel=0.05)
    # ...and far above the belt mode the acceleration falls as r |k_t + j c_b w| / (J* J_m w^2)
    w = TAU * 2000.0
    far = response(am.base_excited_plant(p), "a_top", "T_m", np.array([2000.0]))[0]
    belt = abs(p.k_belt_Nm_per_rad + 1j * p.c_belt_Nms_per_rad * w)
    expect = belt * r / (p.J_star_kgm2 * p.J_motor_star_kgm2 * w * w)
    assert abs(far) == pytest.approx(expect, rel=0.02)


def test_dc_gains_of_the_balanced_z_axis():
    p = axis("z")
    r, k = p.r_m_per_rad, p.balance_stiffness_N_per_m
    tiny = np.array([1e-7])
    for plant in (am.base_excited_plant(p), am.rigid_plant(p)):
        assert response(plant, "x", "T_m", tiny)[0].real == pytest.approx(1 / (k * r), rel=1e-6)
        assert response(plant, "x", "a_b", tiny)[0].real == pytest.approx(-p.moving_mass_kg / k, rel=1e-6)
        assert response(plant, "a_top", "a_b", tiny)[0].real == pytest.approx(1.0, rel=1e-6)


# -- the open-loop transmissibility -----------------------------------------------------------

@pytest.mark.parametrize("name", ["x", "y"])
def test_transmissibility_is_the_ratio_of_characteristic_polynomials(name):
    """a_top / a_b = det with J* replaced by J_screw over det with J*: the zeros are the axis's
    poles without its moving mass."""
    p = axis(name)
    k, cb, c = p.k_belt_Nm_per_rad, p.c_belt_Nms_per_rad, p.c_Nms
    num = characteristic(p.J_screw_kgm2, p.J_motor_star_kgm2, c, cb, k)
    den = characteristic(p.J_star_kgm2, p.J_motor_star_kgm2, c, cb, k)
    f = np.geomspace(0.05, 1000.0, 80)
    s = 2j * np.pi * f
    np.testing.assert_allclose(response(am.base_excited_plant(p), "a_top", "a_b", f),
                               np.polyval(num, s) / np.polyval(den, s), rtol=1e-8)
    np.testing.assert_allclose(ct.tf(am.open_loop_transmissibility(p))(s),
                               np.polyval(num, s) / np.polyval(den, s), rtol=1e-6)
    # its anti-resonance: the belt mode of the screw and motor alone (exact without damping)
    w_anti = math.sqrt(k * (1 / p.J_screw_kgm2 + 1 / p.J_motor_star_kgm2))
    undamped = np.roots(characteristic(p.J_screw_kgm2, p.J_motor_star_kgm2, 0.0, 0.0, k))
    assert np.max(np.abs(undamped)) == pytest.approx(w_anti, rel=1e-9)
    z = np.roots(num)
    z = z[z.imag > 1.0]
    assert abs(z[0]) == pytest.approx(w_anti, rel=0.01)


@pytest.mark.parametrize("name", NAMES)
def test_transmissibility_limits(name):
    p = axis(name)
    lim = figures.transmissibility_limits(p)
    j_rot = p.J_screw_kgm2 + p.J_motor_star_kgm2
    assert lim["rigid"] == pytest.approx(j_rot / p.J_total_kgm2, rel=1e-12)
    assert lim["high"] == pytest.approx(p.J_screw_kgm2 / p.J_star_kgm2, rel=1e-12)
    two, rigid = am.base_excited_plant(p), am.rigid_plant(p)
    assert abs(response(two, "a_top", "a_b", np.array([1e-5]))[0]) == pytest.approx(1.0, rel=1e-6)
    assert abs(response(two, "a_top", "a_b", np.array([1e5]))[0]) == pytest.approx(lim["high"], rel=1e-4)
    assert abs(response(rigid, "a_top", "a_b", np.array([1e5]))[0]) == pytest.approx(lim["rigid"], rel=1e-4)
    # the rigid axis exactly: (J_rot s^2 + c s + k_pn r^2) / (J_tot s^2 + c s + k_pn r^2)
    f = np.geomspace(0.05, 100.0, 30)
    s = 2j * np.pi * f
    kr2 = p.balance_stiffness_N_per_m * p.r_m_per_rad**2
    closed = (j_rot * s * s + p.c_Nms * s + kr2) / (p.J_total_kgm2 * s * s + p.c_Nms * s + kr2)
    np.testing.assert_allclose(response(rigid, "a_top", "a_b", f), closed, rtol=1e-9)
    # well below the belt mode the two-inertia axis follows the rigid one
    mid = np.array([2.0, 5.0, 10.0])
    np.testing.assert_allclose(np.abs(response(two, "a_top", "a_b", mid)),
                               np.abs(response(rigid, "a_top", "a_b", mid)), rtol=0.03)


# -- the pneumatic balance of z -----------------------------------------------------------------

def test_balance_pressure_carries_the_weight():
    b = pn.design_balance(axis("z"))
    assert b.pressure_gauge_Pa * b.area_m2 == pytest.approx(8.0 * GRAVITY, rel=1e-12)
    assert b.area_m2 == pytest.approx(2 * math.pi * 0.032**2 / 4, rel=1e-12)
    assert b.pressure_gauge_Pa == pytest.approx(48_791.0, rel=1e-4)
    assert pn.balance_pressure_Pa(8.0, b.area_m2) == pytest.approx(b.pressure_abs_Pa, rel=1e-12)
    assert b.residual_force_N(0.0) == pytest.approx(0.0, abs=1e-9)


def test_balance_is_sized_for_the_parameter_sets_stiffness():
    p = axis("z")
    b = pn.design_balance(p)
    assert b.stiffness_N_per_m() == pytest.approx(p.balance_stiffness_N_per_m, rel=1e-12)
    assert b.gas_volume_m3 == pytest.approx(1.4 * b.pressure_abs_Pa * b.area_m2**2 / 400.0, rel=1e-12)
    assert b.tank_volume_m3 == pytest.approx(b.gas_volume_m3 - b.area_m2 * (0.100 + 0.010), rel=1e-12)
    assert 0.5e-3 < b.tank_volume_m3 < 5e-3  # a tank of a few litres
    assert b.stiffness_N_per_m(pn.ISOTHERMAL_EXPONENT) == pytest.approx(400.0 / 1.4, rel=1e-12)


@pytest.mark.parametrize("n", [1.0, 1.4])
def test_stiffness_is_the_slope_of_the_polytropic_force(n):
    b = pn.design_balance(axis("z"))
    h = 1e-6
    slope = (b.force_N(h, n) - b.force_N(-h, n)) / (2 * h)
    assert -slope == pytest.approx(b.stiffness_N_per_m(n), rel=1e-7)
    # second order: F - M g = -k x + (n + 1) k A x^2 / (2 V)
    x = 2e-3
    k, A, V = b.stiffness_N_per_m(n), b.area_m2, b.gas_volume_m3
    quadratic = b.residual_force_N(x, n) + k * x
    assert quadratic == pytest.approx((n + 1) * k * A * x * x / (2 * V), rel=0.02)
    # exact ends of the stroke: p (V / (V + A x))^n
    s = b.stroke_m
    for xe in (-s, s):
        expect = (b.pressure_abs_Pa * (V / (V + A * xe)) ** n - b.p_atm_Pa) * A - b.weight_N
        assert b.residual_force_N(xe, n) == pytest.approx(expect, rel=1e-12)
    assert b.residual_force_N(-s, n) > k * s > -b.residual_force_N(s, n)  # stiffer at the bottom


def test_polytropic_stiffness_closed_form():
    assert pn.polytropic_stiffness_N_per_m(2e5, 1e-3, 1e-3, 1.4) == pytest.approx(1.4 * 2e5 * 1e-6 / 1e-3)


def test_balance_refusals():
    with pytest.raises(ValueError, match="no pneumatic balance"):
        pn.design_balance(axis("x"))
    with pytest.raises(ValueError, match="bore_m must be one finite positive number"):
        pn.design_balance(axis("z"), bore_m=float("nan"))
    with pytest.raises(ValueError, match="needs a larger bore"):
        pn.design_balance(axis("z").with_(balance_stiffness_N_per_m=1e5))
    with pytest.raises(ValueError, match="cylinders must be a positive integer"):
        pn.design_balance(axis("z"), cylinders=0)
    with pytest.raises(ValueError, match="outside"):
        pn.polytropic_stiffness_N_per_m(2e5, 1e-3, 1e-3, n=0.5)
    b = pn.design_balance(axis("z"))
    with pytest.raises(ValueError, match="no gas under the pistons"):
        b.force_N(-b.gas_volume_m3 / b.area_m2 - 0.01)
    with pytest.raises(ValueError, match="finite"):
        b.residual_force_N(np.array([0.0, np.nan]))


# -- the chapter's figures ----------------------------------------------------------------------

def test_bode_figure_draws_the_models_it_names():
    p = axis("x")
    h = figures.plot_axis_bode(p)
    assert len(h.axes) == 4 and len(h.lines) == 10
    f, db = h.lines[1].get_data()                      # rigid a_top / T_m, magnitude
    assert db[-1] == pytest.approx(20 * math.log10(1 / (p.effective_mass_kg * p.r_m_per_rad)), abs=0.01)
    f, db = h.lines[0].get_data()                      # the belt mode is the peak of a_top / T_m
    assert f[np.argmax(db)] == pytest.approx(p.belt_frequency_Hz, rel=0.01)
    f, db = h.lines[3].get_data()                      # the encoder's anti-resonance
    band = (f > 5) & (f < 40)
    assert f[band][np.argmin(db[band])] == pytest.approx(am.belt_modes(p)["locked_motor_Hz"], rel=0.01)


def test_transmissibility_figure_plateaus():
    p = axis("y")
    h = figures.plot_open_loop_transmissibility(p)
    lim = figures.transmissibility_limits(p)
    assert h.lines[2].get_ydata()[0] == pytest.approx(20 * math.log10(lim["rigid"]))
    assert h.lines[3].get_ydata()[0] == pytest.approx(20 * math.log10(lim["high"]))
    f, db = h.lines[0].get_data()
    rigid = am.rigid_plant(p)
    assert db[0] == pytest.approx(20 * math.log10(abs(response(rigid, "a_top", "a_b", f[:1])[0])), abs=1e-3)
    assert abs(db[0]) < 0.02


def test_pneumatic_figure_and_mode_figure():
    b = pn.design_balance(axis("z"))
    h = figures.plot_pneumatic_balance(b)
    x_mm, force = h.lines[2].get_data()
    np.testing.assert_allclose(force, -400.0 * x_mm / 1e3, rtol=1e-12)
    h = figures.plot_mode_shapes("x")
    assert len(h.lines) == 3
    node = h.texts[0].xy[0]
    phi = -axis("x").J_motor_star_kgm2 / axis("x").J_star_kgm2
    assert node == pytest.approx(phi / (phi - 1.0), rel=1e-9)


def test_with_belt_stiffness_keeps_the_stiffness():
    p = axis("x")
    q = figures.with_belt_stiffness(p, 2.0, moving_mass_kg=15.0)
    assert q.k_belt_Nm_per_rad == pytest.approx(2.0, rel=1e-12)
    assert q.moving_mass_kg == 15.0
    same = figures.with_belt_stiffness(p, p.k_belt_Nm_per_rad)
    assert same.belt_frequency_Hz == pytest.approx(p.belt_frequency_Hz, rel=1e-12)
    heavier = figures.with_belt_stiffness(p, p.k_belt_Nm_per_rad, 2 * p.moving_mass_kg)
    assert heavier.belt_frequency_Hz < p.belt_frequency_Hz
    with pytest.raises(ValueError, match="must be positive"):
        figures.with_belt_stiffness(p, -1.0)


def test_explorer_builds():
    pytest.importorskip("ipywidgets")
    w = figures.axis_bode_explorer("y")
    names = [c.description for c in w.children[:2]]
    assert names == ["moving mass M [kg]", "belt stiffness k_t [N m/rad]"]
    assert w.children[0].value == AXES["y"].moving_mass_kg
