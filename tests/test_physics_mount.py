"""The mount model (transmissibility, describing function, harmonic balance, second mode), the
virtual mount, and the refusals of the ``mount`` kind."""
import control as ct
import numpy as np
import pytest

from rigtools.diagnosis import NotIdentifiable
from rigtools.diagnosis.kinds.mount import Mount, level_groups, measured_peaks
from rigtools.physics.mount import BOOK_MOUNT, LinearMount, RollDamperMount, backbone_frequency, dynamic_mass_ratio, equivalent_damping_ratio, harmonic_balance, stick_level, transmissibility
from rigtools.identification.mount import fit_linear_mount
from rigtools.records import make_record
from rigtools.virtual_rig.mount import VirtualMount, book_frequencies

F = np.geomspace(2.0, 40.0, 57)


# -- the linear mount (M2) -------------------------------------------------------------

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


# -- harmonic balance (M3) ---------------------------------------------------------------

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


# -- the virtual mount --------------------------------------------------------------------

def test_virtual_linear_mount_matches_the_closed_form():
    rec = VirtualMount(fn_Hz=8.0, zeta=0.08, seed=3).stepped_sine(levels_m_per_s2=(1.0,))
    t_db = 20 * np.log10(rec["top"] / rec["base"])
    np.testing.assert_allclose(t_db, 20 * np.log10(transmissibility(rec["f"], 8.0, 0.08)), atol=0.08)
    np.testing.assert_allclose(rec["f"], book_frequencies(), atol=2e-3)
    assert rec.metadata["levels_m_per_s2"] == "1"
    np.testing.assert_allclose(rec["base"], 1.0, rtol=0.12)  # 3 % level scatter


def test_virtual_roll_damper_transmits_more_at_high_level_and_sticks_at_low():
    rig = VirtualMount(fn_Hz=8.0, zeta=0.03, mu_m_per_s2=0.5, seed=4)
    rows = rig.amplitudes([8.0, 8.0], [0.3, 3.0])
    t = rows[:, 2] / rows[:, 1]
    assert t[0] == pytest.approx(1.0, abs=0.03)  # below mu the payload rides with the base
    assert t[1] > 4.0


def test_virtual_mount_refuses_bad_set_points():
    with pytest.raises(ValueError, match="positive"):
        VirtualMount().runs([5.0], [-1.0])
    with pytest.raises(ValueError, match="below"):
        VirtualMount().runs([400.0], [1.0])
    with pytest.raises(ValueError, match="second_mode"):
        VirtualMount(second_mode=(15.0, 1.5, 0.03))


# -- the kind's refusals --------------------------------------------------------------------

def _record(f, base, top):
    return make_record("mount", {"f [Hz]": f, "base [m/s^2]": base, "top [m/s^2]": top})


def test_kind_refuses_a_single_frequency():
    f = np.full(10, 8.0)
    with pytest.raises(NotIdentifiable, match="single frequency cannot identify fn_Hz and zeta"):
        Mount().prepare(_record(f, np.ones(10), 3 * np.ones(10)))


def test_kind_refuses_a_narrow_band():
    f = np.linspace(7.5, 9.0, 12)
    with pytest.raises(NotIdentifiable, match="too narrow"):
        Mount().prepare(_record(f, np.ones(12), transmissibility(f, 8.0, 0.05)))


def test_kind_refuses_a_band_beside_the_resonance():
    f = np.linspace(20.0, 40.0, 12)
    with pytest.raises(NotIdentifiable, match="cannot identify fn_Hz and zeta"):
        Mount().prepare(_record(f, np.ones(12), transmissibility(f, 4.0, 0.05)))


def test_kind_refuses_a_mount_that_did_not_move():
    f = np.linspace(3.0, 25.0, 12)
    with pytest.raises(NotIdentifiable, match="did not move"):
        Mount().prepare(_record(f, np.ones(12), np.ones(12) * 1.001))


def test_kind_refuses_zero_amplitudes():
    f = np.linspace(3.0, 25.0, 12)
    top = transmissibility(f, 8.0, 0.05)
    top[4] = 0.0
    with pytest.raises(NotIdentifiable, match="row 5"):
        Mount().prepare(_record(f, np.ones(12), top))


def test_kind_refuses_clipped_readings():
    f = np.linspace(3.0, 25.0, 12)
    top = 10.0 * transmissibility(f, 8.0, 0.05)  # 40 m/s^2 near resonance: beyond +-4 g
    with pytest.raises(NotIdentifiable, match="range"):
        Mount().prepare(_record(f, 10.0 * np.ones(12), top))


def test_virtual_mount_leaves_out_clipped_runs():
    rec = VirtualMount(fn_Hz=8.0, zeta=0.03, seed=2).stepped_sine([4.0, 6.0, 7.0, 7.5, 8.0, 8.5, 9.0, 10.0, 12.0],
                                                                 (0.5, 3.0))
    assert len(rec) == 17 and "1 run(s)" in rec.metadata["left_out"]  # the one at 8 Hz, 3 m/s^2
    assert rec["top"].max() < 4 * 9.80665


def test_kind_says_one_level_cannot_separate_friction():
    f = np.linspace(3.0, 25.0, 12)
    data = Mount().prepare(_record(f, np.ones(12), transmissibility(f, 8.0, 0.05)))
    reason = Mount().not_identifiable("friction-damping", data)
    assert reason and "base levels" in reason
    assert Mount().not_identifiable("second-mode", data) is None


def test_catalogue_ids_and_parameters():
    kind = Mount()
    assert kind.name == "mount" and kind.nominal_parameters == ("fn_Hz", "zeta")
    assert {c: info.parameters[0] for c, info in kind.causes.items()} == {
        "friction-damping": "mu_m_per_s2", "stiffening-spring": "k3_per_m2s2", "second-mode": "f2_Hz"}


def test_level_groups_and_peaks():
    base = np.array([0.49, 0.51, 1.02, 0.98, 2.1, 1.95])
    np.testing.assert_array_equal(level_groups(base), [0, 0, 1, 1, 2, 2])
    data = {"base": base, "f": np.array([7, 8, 7, 8, 8, 9.0]), "y": np.array([1, 2, 5, 3, 4, 9.0])}
    assert measured_peaks(data) == [(0.5, 8.0, 2.0), (1.0, 7.0, 5.0), (2.025, 9.0, 9.0)]


def test_nominal_fit_recovers_a_linear_mount():
    f = book_frequencies()
    rng = np.random.default_rng(5)
    top = transmissibility(f, 8.3, 0.07) * (1 + 0.002 * rng.standard_normal(f.size))
    kind = Mount()
    data = kind.prepare(_record(f, np.ones(f.size), top))
    model = kind.fit((), data)
    assert model.parameters["fn_Hz"] == pytest.approx(8.3, rel=1e-3)
    assert model.parameters["zeta"] == pytest.approx(0.07, rel=0.02)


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


# -- the chapter's figures -------------------------------------------------------------------

@pytest.fixture
def agg():
    import matplotlib
    import matplotlib.pyplot as plt

    backend = matplotlib.get_backend()
    plt.switch_backend("Agg")
    yield plt
    plt.close("all")
    plt.switch_backend(backend)


def _units(ax):
    return "[" in ax.get_xlabel() and "]" in ax.get_xlabel() and "[" in ax.get_ylabel()


def test_figures_draw_what_they_document(agg):
    from rigtools.figures.mount import plot_mount_diagnosis, plot_nls_paths, plot_record_levels, plot_roll_damper, plot_transmissibility_family
    from rigtools.diagnosis import diagnose

    h = plot_transmissibility_family(8.0, zetas=(0.05, 0.2))
    assert len(h.lines) == 3 and _units(h.ax)
    peak = h.lines[0].get_ydata().max()
    assert peak == pytest.approx(20 * np.log10(np.sqrt(1 + 4 * 0.05**2) / 0.1), abs=0.05)

    h = plot_roll_damper(8.0, 0.05, 0.4, levels=(0.25, 2.0))
    assert len(h.lines) == 3 and _units(h.ax)
    np.testing.assert_allclose(h.lines[0].get_ydata(), 0.0)  # stuck at 0.25 m/s^2

    rec = VirtualMount(fn_Hz=8.0, zeta=0.03, mu_m_per_s2=0.3, seed=1).stepped_sine(
        np.geomspace(4.0, 20.0, 12), (0.5, 2.0))
    h = plot_record_levels(rec, models=lambda f, a: 0 * f)
    assert len(h.lines) == 4 and _units(h.ax)

    result = diagnose(rec)
    h = plot_mount_diagnosis(result)
    assert len(h.axes) == 2 and len(h.lines) == 2 * (2 + bool(result.findings))

    h = plot_nls_paths(lambda a, b: (a - 8) ** 2 + (b - 0.05) ** 2, {"a": [[16, 0.01], [8, 0.05]]},
                       notes={"a": "here"})
    assert len(h.lines) == 1 and len(h.texts) == 1 and _units(h.ax)
