"""The mount's physics (rigtools.physics.mount): transmissibility (M2) against closed forms and
python-control, the describing function and harmonic balance (M3) against closed forms and the
two-mass matrices, the stick rule, and the smooth law the virtual mount integrates."""
import control as ct
import numpy as np
import pytest

from rigtools.physics.mount import (LinearMount, RollDamperMount, backbone_frequency, dynamic_mass_ratio,
                                    equivalent_damping_ratio, harmonic_balance, restoring_acceleration,
                                    second_mode_acceleration, smooth_friction, stick_level, transmissibility,
                                    transmissibility_db)
from rigtools.rigs.mount import BOOK_MOUNT

F = np.geomspace(2.0, 40.0, 57)


@pytest.mark.parametrize("zeta", [0.02, 0.1, 0.5])
def test_transmissibility_closed_forms(zeta):
    fn = 8.0
    assert transmissibility(fn, fn, zeta) == pytest.approx(np.sqrt(1 + 4 * zeta**2) / (2 * zeta), rel=1e-12)
    assert transmissibility(np.sqrt(2) * fn, fn, zeta) == pytest.approx(1.0, rel=1e-12)  # every damping
    assert transmissibility(1e-3, fn, zeta) == pytest.approx(1.0, abs=1e-6)
    r = 50.0
    assert transmissibility(r * fn, fn, zeta) == pytest.approx(np.sqrt(1 + (2 * zeta * r) ** 2) / (r * r - 1),
                                                               rel=1e-3)


def test_transmissibility_is_the_frequency_response_of_the_transfer_function():
    mount = LinearMount(fn_Hz=7.3, zeta=0.12, mass_kg=20.0)
    resp = ct.frequency_response(mount.transfer_function(), 2 * np.pi * F)
    np.testing.assert_allclose(np.abs(resp.magnitude).ravel(), mount.transmissibility(F), rtol=1e-10)


def test_mount_properties():
    m = LinearMount(fn_Hz=8.0, zeta=0.05, mass_kg=20.0)
    assert m.stiffness_N_per_m == pytest.approx(20.0 * (2 * np.pi * 8.0) ** 2)
    assert m.damping_Ns_per_m == pytest.approx(2 * 0.05 * 2 * np.pi * 8.0 * 20.0)
    assert m.static_deflection_m == pytest.approx(3.88e-3, rel=1e-3)
    assert BOOK_MOUNT.friction_force_N == pytest.approx(8.0)
    with pytest.raises(ValueError, match="fn_Hz"):
        LinearMount(fn_Hz=-1.0)
    with pytest.raises(ValueError, match="mu_m_per_s2"):
        RollDamperMount(mu_m_per_s2=-0.1)


def test_harmonic_balance_without_nonlinearity_is_linear():
    for base in (0.1, 1.0, 10.0):
        hb = harmonic_balance(F, base, 8.0, 0.05)
        np.testing.assert_allclose(hb.transmissibility, transmissibility(F, 8.0, 0.05), rtol=1e-12)
        # the stiffening branch of the solver, with a vanishing k3, agrees too
        hb3 = harmonic_balance(F, base, 8.0, 0.05, k3_per_m2s2=1e-6)
        np.testing.assert_allclose(hb3.transmissibility, transmissibility(F, 8.0, 0.05), rtol=1e-9)


def test_friction_at_resonance_closed_form():
    # at w = w_n (M3) reads (2 zeta w_n^2 Z + 4 mu / pi)^2 = A^2
    fn, zeta, mu, a = 8.0, 0.05, 0.4, 2.0
    wn = 2 * np.pi * fn
    hb = harmonic_balance(fn, a, fn, zeta, mu_m_per_s2=mu)
    z = (a - 4 * mu / np.pi) / (2 * zeta * wn**2)
    assert float(hb.relative_m) == pytest.approx(z, rel=1e-12)
    assert float(hb.transmissibility) == pytest.approx(np.sqrt((wn**2 * z) ** 2 + a**2) / a, rel=1e-12)


def test_friction_is_a_dashpot_that_weakens_with_amplitude():
    fn, zeta, mu = 8.0, 0.03, 0.4
    for base in (1.0, 2.0, 4.0):
        hb = harmonic_balance(F, base, fn, zeta, mu_m_per_s2=mu)
        zeta_eq = equivalent_damping_ratio(F, hb.relative_m, fn, zeta, mu)
        # the describing function: the same response as a linear mount with zeta_eq(Z)
        lin = np.array([transmissibility(f, fn, z) for f, z in zip(F, zeta_eq)])
        np.testing.assert_allclose(hb.transmissibility, lin, rtol=1e-10)
    z_res = [float(equivalent_damping_ratio(fn, harmonic_balance(fn, a, fn, zeta, mu_m_per_s2=mu).relative_m,
                                            fn, zeta, mu)) for a in (1.0, 2.0, 4.0)]
    assert z_res[0] > z_res[1] > z_res[2] > zeta


def test_roll_damper_sticks_at_low_level():
    mu = 0.4
    exact, df = stick_level(mu)
    assert exact == mu and df == pytest.approx(4 * mu / np.pi)
    low = harmonic_balance(F, 0.99 * df, 8.0, 0.05, mu_m_per_s2=mu)
    assert np.all(low.stuck) and np.all(low.transmissibility == 1.0)
    high = harmonic_balance(F, 1.01 * df, 8.0, 0.05, mu_m_per_s2=mu)
    assert not np.any(high.stuck)
    # just above sticking the payload barely moves: T stays near 1 at every frequency
    np.testing.assert_allclose(high.transmissibility, 1.0, atol=0.05)
    assert BOOK_MOUNT.response(8.0, 2.0).transmissibility > BOOK_MOUNT.response(8.0, 1.0).transmissibility


def test_stiffening_solution_satisfies_harmonic_balance_and_backbone():
    fn, zeta, k3, a = 8.0, 0.05, 2e7, 2.0
    wn = 2 * np.pi * fn
    hb = harmonic_balance(F, a, fn, zeta, k3_per_m2s2=k3)
    w, z = 2 * np.pi * F, hb.relative_m
    kappa = wn**2 + 0.75 * k3 * z**2
    np.testing.assert_allclose(z**2 * ((kappa - w**2) ** 2 + (2 * zeta * wn * w) ** 2), a**2, rtol=1e-9)
    # the peak sits where the forcing meets the backbone at the peak amplitude
    fine = np.linspace(7.0, 11.0, 4001)
    hbf = harmonic_balance(fine, a, fn, zeta, k3_per_m2s2=k3)
    i = np.argmax(hbf.relative_m)
    assert fine[i] == pytest.approx(float(backbone_frequency(hbf.relative_m[i], fn, k3)), rel=0.01)
    assert fine[i] > 1.05 * fn


def test_stiffening_takes_the_upper_branch_of_the_jump():
    fn, zeta, k3, a = 8.0, 0.02, 5e7, 2.0
    wn = 2 * np.pi * fn
    f = 9.5
    w = 2 * np.pi * f
    beta = 0.75 * k3
    # (M3) as a cubic in u = Z^2
    u = np.roots([beta**2, 2 * beta * (wn**2 - w**2), (wn**2 - w**2) ** 2 + (2 * zeta * wn * w) ** 2, -a * a])
    real = np.sort(u[np.abs(u.imag) < 1e-9 * np.abs(u)].real)
    assert real.size == 3 and np.all(real > 0)  # three branches: the jump region
    hb = harmonic_balance(f, a, fn, zeta, k3_per_m2s2=k3)
    assert float(hb.relative_m) == pytest.approx(np.sqrt(real[-1]), rel=1e-9)


def test_second_mode_against_the_two_mass_matrices():
    fn, zeta, f2, rho, zeta2 = 8.0, 0.05, 15.0, 0.2, 0.03
    wn, w2 = 2 * np.pi * fn, 2 * np.pi * f2
    hb = harmonic_balance(F, 1.0, fn, zeta, second_mode=(f2, rho, zeta2))
    # per unit total mass: M x'' + C x' + K x = (c y' + k y) e_1
    M = np.diag([1 - rho, rho])
    K = np.array([[wn**2 + rho * w2**2, -rho * w2**2], [-rho * w2**2, rho * w2**2]])
    C = np.array([[2 * zeta * wn + 2 * rho * zeta2 * w2, -2 * rho * zeta2 * w2],
                  [-2 * rho * zeta2 * w2, 2 * rho * zeta2 * w2]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    B = np.concatenate([np.zeros(2), np.linalg.solve(M, [1.0, 0.0])])[:, None]
    force_to_x1 = ct.ss2tf(ct.ss(A, B, [[1.0, 0, 0, 0]], [[0.0]]))
    top_over_base = force_to_x1 * ct.tf([2 * zeta * wn, wn**2], [1.0])  # = X1 / Y = A1 / A_base
    resp = np.abs(top_over_base(2j * np.pi * F))
    np.testing.assert_allclose(hb.transmissibility, resp, rtol=1e-8)
    # the top stands still at f2 when the second mode is undamped (an anti-resonance)
    notch = harmonic_balance(f2, 1.0, fn, zeta, second_mode=(f2, rho, 1e-9))
    assert float(notch.transmissibility) < 1e-6
    # a stiff second mode is no second mode
    np.testing.assert_allclose(dynamic_mass_ratio(F, 1e6, rho, zeta2), 1.0, atol=1e-6)


def test_harmonic_balance_refuses_bad_input():
    with pytest.raises(ValueError, match="base_m_per_s2"):
        harmonic_balance(F, -1.0, 8.0, 0.05)
    with pytest.raises(ValueError, match="f_Hz"):
        harmonic_balance([0.0, 5.0], 1.0, 8.0, 0.05)
    with pytest.raises(ValueError, match="non-negative"):
        harmonic_balance(F, 1.0, 8.0, 0.05, mu_m_per_s2=-0.1)
    with pytest.raises(ValueError, match="mass_ratio"):
        dynamic_mass_ratio(F, 15.0, 1.5, 0.03)


def test_the_stick_rule_of_the_describing_function():
    # the mount sticks exactly where the base's demand at the fundamental, |D| A, is within 4 mu / pi
    mu = 0.5
    a = np.array([0.5, 0.63, 0.64, 1.0])  # 4 mu / pi = 0.6366
    hb = harmonic_balance(8.0, a, 8.0, 0.05, mu_m_per_s2=mu)
    np.testing.assert_array_equal(hb.stuck, [True, True, False, False])
    np.testing.assert_array_equal(hb.relative_m[:2], 0.0)
    # the same with a stiffening spring: the branch of the companion matrix agrees
    hb3 = harmonic_balance(8.0, a, 8.0, 0.05, mu_m_per_s2=mu, k3_per_m2s2=1e7)
    np.testing.assert_array_equal(hb3.stuck, hb.stuck)


def test_the_smooth_law_the_virtual_mount_integrates():
    # mu tanh(v / v_s): Coulomb's mu sign(v) away from rest, a steep viscous slope mu / v_s through it
    assert smooth_friction(1.0, 0.4, 5e-4) == pytest.approx(0.4, rel=1e-12)
    assert smooth_friction(-1.0, 0.4, 5e-4) == pytest.approx(-0.4, rel=1e-12)
    assert smooth_friction(1e-8, 0.4, 5e-4) == pytest.approx(0.4 * 1e-8 / 5e-4, rel=1e-6)
    wn = 2 * np.pi * 8.0
    z, v = 1e-3, 0.02
    assert restoring_acceleration(z, v, 8.0, 0.05, k3_per_m2s2=2e7, mu_m_per_s2=0.4) == pytest.approx(
        wn**2 * z + 2 * 0.05 * wn * v + 2e7 * z**3 + 0.4 * np.tanh(v / 5e-4), rel=1e-14)
    assert restoring_acceleration(z, v, 8.0, 0.05) == pytest.approx(wn**2 * z + 2 * 0.05 * wn * v, rel=1e-14)
    w2 = 2 * np.pi * 17.0
    assert second_mode_acceleration(z, v, 17.0, 0.04) == pytest.approx(w2**2 * z + 2 * 0.04 * w2 * v, rel=1e-14)


def test_transmissibility_db_and_the_damping_of_friction_closed_forms():
    assert transmissibility_db(8.0, 8.0, 0.05) == pytest.approx(20 * np.log10(np.sqrt(1.01) / 0.1), rel=1e-12)
    # zeta_eq = zeta + 4 mu / (pi w Z) / (2 w_n); at resonance with Z = 1 mm, mu = 0.4: 0.05 + 0.0322
    wn = 2 * np.pi * 8.0
    assert equivalent_damping_ratio(8.0, 1e-3, 8.0, 0.05, 0.4) == pytest.approx(
        0.05 + 1.6 / (np.pi * wn * 1e-3) / (2 * wn), rel=1e-12)
    assert backbone_frequency(0.0, 8.0, 2e7) == 8.0
