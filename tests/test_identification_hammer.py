"""The hammer test (rigtools.identification.hammer) against planted modes and closed forms, with the virtual axis's hammer test."""
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import control as ct  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from scipy import signal  # noqa: E402

from rigtools.diagnosis import NotIdentifiable, diagnose  # noqa: E402
from rigtools.diagnosis.kinds.axis_dynamics import AxisDynamics  # noqa: E402
from rigtools.figures.platform import plot_held_out_force  # noqa: E402
from rigtools.figures import hammer as hf  # noqa: E402
from rigtools.physics.axis import screw_over_motor_filter as belt_filter  # noqa: E402
from rigtools.identification import hammer as hm
from rigtools.physics.axis import belt_modes
from rigtools.rigs.platform import axis
from rigtools.physics.conditioning import conditioning
from rigtools.records import make_record  # noqa: E402
from rigtools.virtual_rig.platform_axis import (CLEAN_AXIS, AxisHardware, Drive,  # noqa: E402
                                                PositionController, VirtualAxis, chirp_reference,
                                                friction_from_forces, multisine_reference, traverse_reference)

ROOT = Path(__file__).resolve().parents[1]
TAU = 2 * math.pi
FS = 5000.0


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")




def _planted(f0=40.0, zeta=0.02, R0=0.08, A=0.03, hits=4, n=16384, noise=0.0, seed=0):
    """Half-sine hits through H(s) = R0 + A s^2 / (s^2 + 2 zeta w0 s + w0^2), computed by lsim."""
    w0 = TAU * f0
    sys = ct.tf([R0 + A, 2 * zeta * w0 * R0, w0 ** 2 * R0], [1, 2 * zeta * w0, w0 ** 2])
    t = np.arange(n) / FS
    rng = np.random.default_rng(seed)
    forces, accels = [], []
    for _ in range(hits):
        width = 1e-3 * rng.uniform(0.9, 1.1)
        f = np.where((t >= 0.05) & (t <= 0.05 + width), 200 * np.sin(np.pi * (t - 0.05) / width), 0.0)
        a = ct.forced_response(sys, t, f).outputs
        forces.append(f + noise * rng.standard_normal(n))
        accels.append(a + noise * 1e-3 * rng.standard_normal(n))
    return t, np.array(forces), np.array(accels)





@pytest.mark.parametrize("name", ["x", "y", "z"])
def test_belt_stiffness_inverts_the_free_free_mode(name):
    p = axis(name)
    k, sd = hm.belt_stiffness(p.belt_frequency_Hz, p.J_star_kgm2, p.J_motor_star_kgm2, std_Hz=0.1)
    assert k == pytest.approx(p.k_belt_Nm_per_rad, rel=1e-12)
    assert sd == pytest.approx(2 * k * 0.1 / p.belt_frequency_Hz, rel=1e-12)
    modes = belt_modes(p)
    assert hm.inertia_ratio(modes["free_Hz"], modes["antiresonance_Hz"]) == pytest.approx(
        p.J_motor_star_kgm2 / p.J_star_kgm2, rel=1e-10)


def test_model_accelerance_limits_and_antiresonance():
    p = axis("x")
    r = p.r_m_per_rad
    low, high = hm.model_accelerance(p, [2.0, 400.0], c_Nms=0.0)
    assert abs(low) == pytest.approx(1 / p.effective_mass_kg, rel=0.01)
    assert abs(high) == pytest.approx(r ** 2 / p.J_star_kgm2, rel=0.01)
    f = np.linspace(40, 47, 7001)
    h = np.abs(hm.model_accelerance(p.with_(belt_damping=1e-4), f, c_Nms=0.0))
    assert f[np.argmin(h)] == pytest.approx(belt_modes(p)["antiresonance_Hz"], abs=0.002)


def test_linearised_mode_is_the_free_free_mode():
    p = axis("x").with_(belt_damping=0.02)
    m = hm.linearised_modes(p, c_Nms=0.0)
    assert m["frequency_Hz"] == pytest.approx(48.0, rel=1e-9)
    assert m["zeta"] == pytest.approx(0.02, rel=1e-6)
    # a viscous coefficient on the screw adds damping c / (2 w0 J*(1 + J*/J_m*))
    c = 1.5e-3
    extra = c / (2 * TAU * 48.0 * p.J_star_kgm2 * (1 + p.J_star_kgm2 / p.J_motor_star_kgm2))
    assert hm.linearised_modes(p, c_Nms=c)["zeta"] == pytest.approx(0.02 + extra, rel=0.02)


def test_h1_of_a_known_system():
    t, f, a = _planted()
    frf = hm.frf_h1(f, a, FS, pretrigger_s=0.05)
    s = 1j * TAU * frf.frequency_Hz
    w0 = TAU * 40.0
    exact = 0.08 + 0.03 * s ** 2 / (s ** 2 + 2 * 0.02 * w0 * s + w0 ** 2)
    band = (frf.frequency_Hz > 5) & (frf.frequency_Hz < 200)
    assert np.max(np.abs(frf.H[band] / exact[band] - 1)) < 0.02
    assert np.min(frf.coherence[band]) > 0.999
    assert frf.resolution_Hz == pytest.approx(FS / t.size)


def test_modal_fit_and_half_power_recover_a_planted_mode():
    t, f, a = _planted(f0=40.0, zeta=0.02, R0=0.08, A=0.03, noise=0.2)
    frf = hm.frf_h1(f, a, FS, pretrigger_s=0.05, pad_factor=4)
    peak = hm.prevalent_frequency(frf, (10, 100))
    fit = hm.modal_fit(frf, peak)
    assert fit.frequency_Hz == pytest.approx(40.0, rel=1e-3)
    assert fit.zeta == pytest.approx(0.02, rel=0.02)
    assert fit.mass_below_kg == pytest.approx(1 / 0.08, rel=0.01)
    assert fit.mass_above_kg == pytest.approx(1 / 0.11, rel=0.01)
    # an isolated mode (no residual): the half-power bandwidth is right
    t, f, a = _planted(f0=40.0, zeta=0.02, R0=0.0, A=0.1)
    frf = hm.frf_h1(f, a, FS, pretrigger_s=0.05, pad_factor=4)
    peak = hm.prevalent_frequency(frf, (10, 100))
    assert peak.frequency_Hz == pytest.approx(40.0 / math.sqrt(1 - 2 * 0.02 ** 2), abs=0.05)
    assert hm.half_power_damping(frf, peak).zeta == pytest.approx(0.02, rel=0.05)


def test_sensor_correction_divides_by_its_response():
    t, f, a = _planted()
    frf = hm.frf_h1(f, a, FS, pretrigger_s=0.05)
    half = hm.correct_sensor(frf, ct.tf([0.5], [1.0]))
    assert np.allclose(half.H[1:], 2 * frf.H[1:])
    assert np.allclose(half.variance[1:], 4 * frf.variance[1:])


def test_spectrum_of_a_tone():
    t = np.arange(5000) / FS
    f, amp = hm.acceleration_spectrum(np.array([0.3 * np.cos(TAU * 50 * t)] * 2), FS)
    assert amp[np.argmin(np.abs(f - 50))] == pytest.approx(0.3, rel=1e-9)


def test_refusals_of_hammer_records():
    t, f, a = _planted(n=4096)
    with pytest.raises(hm.HammerError, match="differ in shape"):
        hm.frf_h1(f, a[:, :-1], FS)
    bad = a.copy()
    bad[0, 10] = np.nan
    with pytest.raises(hm.HammerError, match="non-finite"):
        hm.frf_h1(f, bad, FS)
    with pytest.raises(hm.HammerError, match="too few"):
        hm.frf_h1(f[:, :32], a[:, :32], FS)
    with pytest.raises(hm.HammerError, match="constant force"):
        hm.frf_h1(np.zeros_like(f), a, FS)
    frf = hm.frf_h1(f, a, FS, pretrigger_s=0.05)
    with pytest.raises(hm.HammerError, match="edge of the band"):
        hm.prevalent_frequency(frf, (45.0, 150.0))
    # 0.1 s records: 10 Hz bins, the 1.6 Hz wide peak is not resolved
    t, f, a = _planted(n=500)
    with pytest.raises(hm.HammerError, match="not resolved"):
        hm.prevalent_frequency(hm.frf_h1(f, a, FS, pretrigger_s=0.05, pad_factor=8), (10, 150))
    with pytest.raises(hm.HammerError, match="positive"):
        hm.belt_stiffness(48.0, 0.0, 1e-5)


def test_controller_places_the_rigid_poles():
    c = PositionController.design(11.0, bandwidth_Hz=4.0, damping=0.7)
    w = TAU * 4.0
    poles = np.roots([11.0, c.kd_Ns_per_m, c.kp_N_per_m, c.ki_N_per_m_s])
    assert np.sort_complex(poles) == pytest.approx(np.sort_complex(np.roots(np.polymul([1, w], [1, 1.4 * w, w * w]))),
                                                   rel=1e-9)


def test_friction_from_forces_and_smooth_references():
    p = axis("x")
    fr = friction_from_forces(p, 10.0, 20.0, 100.0, vs_m_per_s=0.01)
    assert fr.Tc_pos_Nm == pytest.approx(10 * p.r_m_per_rad) and fr.Ts_neg_Nm == pytest.approx(20 * p.r_m_per_rad)
    assert fr.c_pos_Nms == pytest.approx(100 * p.r_m_per_rad ** 2) and fr.vs_rad_per_s == pytest.approx(0.01 / p.r_m_per_rad)
    t = np.arange(6000) / 1000.0
    for ref in (chirp_reference(0.3, 8.0, 6.0, 3.0), traverse_reference(0.05, 0.04, 6.0)):
        v = np.diff(ref(t)) * 1000.0
        assert np.max(np.abs(np.diff(v))) * 1000.0 < 20.0     # no jump of speed: acceleration stays bounded


def test_hammer_test_at_rest_and_sliding():
    lab = VirtualAxis(AxisHardware(axis("x")), seed=3)
    rest = lab.hammer_test(n_hits=2, sliding_speed_rad_s=0.0, record_s=0.6)
    slide = lab.hammer_test(n_hits=5)
    assert np.all(rest.sliding_time_s < 0.010)
    assert np.all(np.isinf(slide.sliding_time_s))
    ring = slice(int(0.15 * FS), int(0.5 * FS))
    assert rest.acceleration[:, ring].std() < 0.15 * slide.acceleration[:, ring].std()
    frf = hm.correct_sensor(hm.frf_h1(slide.force, slide.acceleration, FS, slide.pretrigger_s),
                            conditioning(slide.conditioning))
    peak = hm.prevalent_frequency(frf, (20, 100))
    fit = hm.modal_fit(frf, peak)
    f = axis("x").friction
    w = slide.sliding_speed_rad_s
    slope = f.c_pos_Nms - 2 * w / f.vs_rad_per_s ** 2 * (f.Ts_pos_Nm - f.Tc_pos_Nm) * math.exp(-(w / f.vs_rad_per_s) ** 2)
    truth = hm.linearised_modes(axis("x"), slope)
    assert fit.frequency_Hz == pytest.approx(truth["frequency_Hz"], rel=5e-4)
    assert fit.zeta == pytest.approx(truth["zeta"], rel=0.03)
    k, _ = hm.belt_stiffness(fit.frequency_Hz, axis("x").J_star_kgm2, axis("x").J_motor_star_kgm2)
    assert k == pytest.approx(axis("x").k_belt_Nm_per_rad, rel=1e-3)


def test_closed_loop_run_and_its_record():
    lab = VirtualAxis(CLEAN_AXIS, seed=4)
    ref = multisine_reference([0.5, 1.3, 2.1], 0.02, seed=1)
    run = lab.run(ref, 3.0)
    q = CLEAN_AXIS.encoder_step_m
    assert q == pytest.approx(2e-6)
    assert np.allclose(run.position / q, np.round(run.position / q), atol=1e-6)
    assert np.sqrt(np.mean((run.position - run.reference) ** 2)) < 2e-3
    # a viscous rigid axis: the applied force is M a + c v of the true motion
    p = CLEAN_AXIS.parameters
    a = np.gradient(np.gradient(run.x_screw, 1e-3), 1e-3)
    model = p.effective_mass_kg * a + 133.0 * run.v_screw
    assert np.corrcoef(model[100:-100], run.force_true[100:-100])[0, 1] > 0.99
    rec = lab.record(ref, 3.0, title="test")
    assert rec.experiment == "axis-dynamics" and rec.sample_rate_hz == pytest.approx(1000.0)
    assert rec.columns == ["time [s]", "force [N]", "position [m]"]


# -- encoder records: the inverse dynamics' tools -------------------------------------------------

def test_five_point_derivative_of_a_polynomial_is_exact():
    t = np.arange(50) * 1e-3
    d = hm.five_point_derivative(3 * t ** 3 - t, 1e-3)
    np.testing.assert_allclose(d[2:-2], 9 * t[2:-2] ** 2 - 1, rtol=1e-9, atol=1e-9)


def test_fractional_delay_is_a_linear_phase():
    n = 1000
    t = np.arange(n)
    x = np.sin(2 * np.pi * 5 * t / n)[:, None]
    np.testing.assert_allclose(hm.fractional_delay(x, 0.5)[:, 0], np.sin(2 * np.pi * 5 * (t - 0.5) / n), atol=1e-9)
    assert hm.fractional_delay(x, 0) is x


def test_reversals_and_the_samples_near_them():
    t = np.arange(2000) / 1000.0
    x = 0.01 * np.sin(TAU * t)
    v = 0.01 * TAU * np.cos(TAU * t)
    turns = hm.reversals(v, 1e-3)
    assert len(turns) == 4                                 # cos changes sign at 0.25, 0.75, 1.25, 1.75 s
    near = hm.near_reversals(x, v, 1e-3, 5e-4)
    assert near[250] and near[750] and not near[0] and not near[500]
    assert np.all(np.abs(np.abs(x[near]) - 0.01) < 5e-4)


def test_encoder_band_ends_where_the_counts_noise_takes_over():
    fs, q = 1000.0, 2e-6
    t = np.arange(6000) / fs
    x = np.round(0.01 * np.sin(TAU * 2.0 * t) / q) * q
    f = hm.encoder_band_Hz(x, 1 / fs, q, 100.0)
    assert 10.0 <= f < 100.0
    assert hm.encoder_band_Hz(0.01 * np.sin(TAU * 2.0 * t), 1 / fs, 1e-12, 100.0) == pytest.approx(100.0, abs=2.0)
