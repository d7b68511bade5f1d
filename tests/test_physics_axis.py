"""The two-inertia axis of eq. (1-10) (rigtools.physics.axis) against closed forms."""
import math

import control as ct
import numpy as np
import pytest
import scipy.linalg

from rigtools.physics import axis as am
from rigtools.rigs.platform import axis

NAMES = ("x", "y", "z")
TAU = 2 * math.pi


def response(system, output, input, f_Hz):
    i, o = system.input_labels.index(input), system.output_labels.index(output)
    return np.ravel(system[o, i](2j * np.pi * np.asarray(f_Hz, dtype=float)))


def characteristic(J_screw_side, Jm, c, cb, k):
    """det(M s^2 + C s + K) of eq. (8) as a polynomial (highest power first)."""
    a = np.array([J_screw_side, c + cb, k])
    b = np.array([Jm, cb, k])
    return np.polysub(np.polymul(a, b), np.polymul([cb, k], [cb, k]))


def mode_shapes(p):
    M, _, K = am.matrices(p)
    w2, phi = scipy.linalg.eigh(K, M)
    return np.sqrt(np.clip(w2, 0, None)) / TAU, phi / phi[np.argmax(np.abs(phi), axis=0), np.arange(2)]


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
    f, shapes = mode_shapes(p)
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
def test_screw_over_motor_is_eq_8_seen_from_the_motor(name):
    # G = x / x_m with the motor's motion imposed: the screw side's equation of eq. (8)
    p = axis(name)
    M = p.J_total_kgm2
    rho = p.J_star_kgm2 / M
    c_per_M = p.c_Nms / M
    num, den = am.screw_over_motor(p.belt_frequency_Hz, rho, p.belt_damping, c_per_M)
    np.testing.assert_allclose(num * M, [p.c_belt_Nms_per_rad, p.k_belt_Nm_per_rad], rtol=1e-12)
    np.testing.assert_allclose(den * M, [p.J_star_kgm2, p.c_Nms + p.c_belt_Nms_per_rad, p.k_belt_Nm_per_rad],
                               rtol=1e-12)
    assert math.sqrt(num[1] / den[0]) / TAU == pytest.approx(am.belt_modes(p)["locked_motor_Hz"], rel=1e-12)
    with pytest.raises(ValueError, match="screw_ratio"):
        am.screw_over_motor(48.0, 1.0, 0.02)


def test_screw_over_motor_filter_keeps_the_gain_and_the_pole():
    from scipy import signal
    b, a = am.screw_over_motor_filter(48.0, 0.865, 0.02, 0.0, 1000.0)
    pole = 48.0 * math.sqrt(1 - 0.865)
    _, h = signal.freqz(b, a, worN=[0.01, pole], fs=1000.0)
    assert abs(h[0]) == pytest.approx(1.0, abs=1e-6)
    num, den = am.screw_over_motor(48.0, 0.865, 0.02)
    s = 2j * math.pi * pole
    assert abs(h[1]) == pytest.approx(abs(np.polyval(num, s) / np.polyval(den, s)), rel=1e-9)  # prewarped there
