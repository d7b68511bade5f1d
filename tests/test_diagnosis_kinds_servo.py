"""The carriage servo: the model (5.37) sampled and simulated, the static velocity (6.5.1), the
gray-box wrapper, the virtual DC-motor servo, the ``servo`` kind's models, refusals and records."""
import math
from pathlib import Path

import control as ct
import numpy as np
import pytest

from rigtools.diagnosis import KINDS, NotIdentifiable, diagnose
from rigtools.diagnosis.kinds.servo import Servo, _play, simulate_servo
from rigtools.identification import IdentificationError
from rigtools.records import load_record, make_record
from rigtools.physics.servo import SERVO_NOMINAL, ServoModel, command_holds, compensate_dead_zone, dead_zone, fit_dead_zone, identify_servo, measurement_noise_variance, plot_servo_fit, plot_servo_record, plot_setpoint_runs, plot_static_velocity, static_velocities
from rigtools.virtual_rig.servo import OpenLoop, PController, Potentiometer, ServoHardware, VirtualServo

DT = 0.01
DATA = Path(__file__).resolve().parents[1] / "data" / "servo"


def record(u, x, **meta):
    t = np.arange(len(u)) * DT
    return make_record("servo", {"time [s]": t, "u [V]": np.asarray(u, float), "x [mm]": np.asarray(x, float)},
                       sample_rate_hz="100", **meta)


def steps(n, seed, levels=(-2.0, -1.0, 0.0, 1.0, 2.0), hold=50):
    rng = np.random.default_rng(seed)
    return np.repeat(rng.choice(levels, n // hold + 1), hold)[:n].astype(float)


# --- the model (5.37) ------------------------------------------------------------------------

def test_zoh_in_closed_form_equals_python_control():
    for k, tau, dt in ((8.0, 0.07, 0.01), (3.0, 0.2, 0.05), (12.0, 0.01, 0.001)):
        phi, gamma = ServoModel(k, tau).discrete(dt)
        d = ct.c2d(ServoModel(k, tau).state_space(), dt)
        np.testing.assert_allclose(phi, d.A, rtol=0, atol=1e-12)
        np.testing.assert_allclose(gamma, d.B, rtol=1e-12, atol=1e-15)


def test_simulation_equals_forced_response_with_initial_velocity():
    u = steps(700, 0)
    m = ServoModel(7.0, 0.09)
    ref = ct.forced_response(ct.c2d(m.state_space(), DT), U=u, X0=[20.0, 3.0]).outputs
    np.testing.assert_allclose(m.simulate(u, DT, 20.0, 3.0), np.asarray(ref).ravel(), rtol=0, atol=1e-9)


def test_ramp_asymptote_lags_by_tau():
    # x(t) -> k u (t - tau) for a step from rest: the time constant is the ramp's lag
    u = np.ones(300)
    x = SERVO_NOMINAL.simulate(u, DT)
    t = np.arange(300) * DT
    assert x[-1] == pytest.approx(SERVO_NOMINAL.k_mm_per_Vs * (t[-1] - SERVO_NOMINAL.tau_s), rel=1e-9)


def test_dead_zone_and_its_compensation_are_inverse():
    u = np.linspace(-9.0, 9.0, 181)
    np.testing.assert_allclose(dead_zone(compensate_dead_zone(u, 0.6), 0.6), u, atol=1e-12)
    assert dead_zone(0.5, 0.6) == 0.0 and dead_zone(-1.0, 0.6) == pytest.approx(-0.4)


# --- the static velocity (6.5.1) ---------------------------------------------------------------

def test_command_holds_finds_the_runs():
    assert command_holds([0, 0, 1, 1, 1, 2, 0, 0], min_samples=2) == [(0, 2), (2, 5), (6, 8)]


def test_static_velocities_and_dead_zone_from_exact_ramps():
    k, u0 = 7.5, 0.45
    levels = np.array([0.2, 0.8, 1.5, 2.5, 3.5, -0.3, -0.9, -1.6, -2.4, -3.0])
    u = np.repeat(levels, 120)
    v = k * dead_zone(u, u0)
    x = 50.0 + np.concatenate([[0.0], np.cumsum(v[:-1] * DT)])
    sv = static_velocities(np.arange(u.size) * DT, u, x)
    np.testing.assert_allclose(sv.u_V, levels)
    np.testing.assert_allclose(sv.v_mm_per_s, k * dead_zone(levels, u0), atol=1e-9)
    dz = fit_dead_zone(sv.u_V, sv.v_mm_per_s)
    assert dz.k_mm_per_Vs == pytest.approx(k, rel=1e-9) and dz.u0_V == pytest.approx(u0, rel=1e-9)
    assert dz.sides["positive"] == pytest.approx((k, u0)) and dz.sides["negative"] == pytest.approx((k, u0))
    assert not dz.moving[0] and not dz.moving[5]  # inside the dead zone
    np.testing.assert_allclose(dz.velocity(levels), sv.v_mm_per_s, atol=1e-9)


def test_dead_zone_standard_errors_are_calibrated():
    rng = np.random.default_rng(1)
    u = np.array([1.0, 1.5, 2.0, 2.5, 3.0, -1.0, -1.5, -2.0, -2.5, -3.0])
    est, se = [], []
    for _ in range(300):
        dz = fit_dead_zone(u, 8.0 * dead_zone(u, 0.6) + rng.normal(0, 0.05, u.size))
        est.append(dz.u0_V)
        se.append(dz.u0_std)
    assert np.std(est) == pytest.approx(np.mean(se), rel=0.15)
    assert abs(np.mean(est) - 0.6) < 4 * np.std(est) / np.sqrt(300)


def test_static_velocity_refusals():
    with pytest.raises(ValueError, match="at least two"):
        static_velocities(np.arange(100) * DT, np.ones(100), np.arange(100.0))
    with pytest.raises(ValueError, match="at least three"):
        fit_dead_zone([1.0, 2.0, 0.1], [8.0, 16.0, 0.0])
    with pytest.raises(ValueError, match="NaN"):
        fit_dead_zone([1.0, 2.0, np.nan], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="increase"):
        static_velocities([0.0, 0.02, 0.01, 0.03], np.ones(4), np.ones(4))


# --- identify_servo --------------------------------------------------------------------------

def test_identify_servo_returns_k_and_tau_with_their_errors():
    u = steps(4000, 2)
    x = ServoModel(6.5, 0.11).simulate(u, DT, 40.0) + np.random.default_rng(3).normal(0, 0.01, 4000)
    r = identify_servo(u, x, DT)
    assert r.k_mm_per_Vs == pytest.approx(6.5, abs=4 * r.k_std + 1e-4)
    assert r.tau_s == pytest.approx(0.11, abs=4 * r.tau_std + 1e-5)
    ci = r.confidence_intervals(0.999)
    assert ci["k_mm_per_Vs"][0] < 6.5 < ci["k_mm_per_Vs"][1]
    # delta method: tau = -1/theta1 has the standard error se(theta1) / theta1^2
    assert r.tau_std == pytest.approx(r.fit.std_errors["theta1"] / r.fit.parameters["theta1"] ** 2, rel=1e-9)
    assert r.model == ServoModel(r.k_mm_per_Vs, r.tau_s)


def test_identify_servo_through_a_known_dead_zone():
    u = steps(3000, 4, levels=(-3.0, -1.5, -0.4, 0.4, 1.5, 3.0))
    x = ServoModel(8.0, 0.07).simulate(dead_zone(u, 0.6), DT, 50.0)
    r = identify_servo(u, x, DT, input_dead_zone_V=0.6)
    assert r.k_mm_per_Vs == pytest.approx(8.0, rel=1e-6) and r.tau_s == pytest.approx(0.07, rel=1e-6)
    biased = identify_servo(u, x, DT)
    assert biased.fit.fit_percent < 99.0


def test_identify_servo_refuses_unexciting_records():
    with pytest.raises(IdentificationError, match="constant"):
        identify_servo(np.full(200, 2.0), np.linspace(0, 40, 200), DT)
    with pytest.raises(IdentificationError, match="does not move"):
        identify_servo(steps(200, 5), 50.0 + np.random.default_rng(0).normal(0, 0.01, 200), DT)
    with pytest.raises(IdentificationError, match="inside the dead zone"):
        identify_servo(steps(200, 5, levels=(-0.3, 0.3)), np.linspace(0, 1, 200), DT, input_dead_zone_V=0.5)
    with pytest.raises(ValueError, match="form"):
        identify_servo(steps(200, 5), np.linspace(0, 40, 200), DT, form="bj")


def test_measurement_noise_variance_ignores_the_motion():
    u = steps(5000, 6)
    x = ServoModel(8.0, 0.07).simulate(u, DT, 50.0) + np.random.default_rng(6).normal(0, 0.03, 5000)
    assert measurement_noise_variance(x) == pytest.approx(0.03**2, rel=0.1)


# --- the virtual servo -----------------------------------------------------------------------

HW = ServoHardware.design()


def quiet(hw=HW, **kw):
    return VirtualServo(hardware=hw.with_(load_torque_rms_Nm=0.0), potentiometer=Potentiometer(noise_V=0.0),
                        **kw)


def test_design_gives_the_behaviour_asked_for():
    hw = ServoHardware.design(6.0, 0.09, dead_zone_V=0.4, velocity_limit_mm_per_s=30.0)
    assert hw.static_gain_mm_per_Vs == pytest.approx(6.0, rel=1e-12)
    assert hw.equivalent_tau_s == pytest.approx(0.09, rel=1e-9)
    assert hw.dead_zone_V == pytest.approx(0.4, rel=1e-12)
    assert hw.velocity_limit_mm_per_s == pytest.approx(30.0, rel=1e-12)
    with pytest.raises(ValueError, match="tau_s"):
        ServoHardware.design(tau_s=1e-5)
    with pytest.raises(ValueError, match="dead_zone_V"):
        ServoHardware.design(dead_zone_V=-0.1)


def _velocity(rig, u, seconds=2.5, start_mm=20.0):
    n = int(seconds / DT)
    rec = rig.with_(start_mm=start_mm).run(OpenLoop(np.full(n, u)), seconds)
    t, x = rec["time"], rec["x"]
    return np.polyfit(t[n // 2:], x[n // 2:], 1)[0]


def test_the_rig_has_the_static_velocity_its_physics_says():
    rig = quiet()
    for u in (1.0, 2.0, 3.5):
        assert _velocity(rig, u) == pytest.approx(8.0 * (u - 0.6), rel=2e-3)
    assert _velocity(rig, -2.0, start_mm=95.0) == pytest.approx(-8.0 * 1.4, rel=2e-3)
    assert abs(_velocity(rig, 0.4)) < 0.05          # inside the dead zone: a creep at most
    assert _velocity(rig, 9.0, seconds=2.0, start_mm=10.0) == pytest.approx(40.0, rel=2e-3)  # the rails


def test_the_rigs_step_response_is_first_order_with_the_designed_lag():
    hw = ServoHardware.design(dead_zone_V=0.0)
    rig = quiet(hw, start_mm=10.0)
    u = np.r_[np.zeros(20), np.full(150, 2.0)]
    x = rig.run(OpenLoop(u), len(u) * DT)["x"]
    r = identify_servo(u, x, DT)
    assert r.k_mm_per_Vs == pytest.approx(8.0, rel=5e-3) and r.tau_s == pytest.approx(0.07, rel=0.02)


def test_backlash_delay_and_polarity_in_the_rig():
    hw = ServoHardware.design(dead_zone_V=0.0)
    u = np.r_[np.full(100, 2.0), np.full(100, -2.0)]
    base = quiet(hw).run(OpenLoop(u), 2.0)["x"]
    gap = quiet(hw.with_(backlash_mm=1.5)).run(OpenLoop(u), 2.0)["x"]
    # the carriage starts in the middle of the gap: it trails the screw by half the gap going
    # out, and leads it by half the gap coming back, after the screw has crossed the gap
    assert gap[99] - base[99] == pytest.approx(-0.75, abs=0.02)
    assert gap[-1] - base[-1] == pytest.approx(0.75, abs=0.02)
    late = quiet(hw.with_(delay_s=0.1)).run(OpenLoop(u), 2.0)["x"]
    np.testing.assert_allclose(late[10:90], base[:80], atol=0.01)
    slow = quiet(hw.with_(negative_gain_ratio=0.5)).run(OpenLoop(-u), 2.0)["x"]
    d_base = quiet(hw).run(OpenLoop(-u), 2.0)["x"]
    assert (slow[99] - slow[0]) == pytest.approx(0.5 * (d_base[99] - d_base[0]), rel=0.01)


def test_internal_step_does_not_change_the_record():
    u = steps(400, 7, levels=(-3.0, -1.0, 0.0, 0.5, 1.0, 3.0))
    coarse = quiet(steps_per_sample=10).run(OpenLoop(u), 4.0)["x"]
    fine = quiet(steps_per_sample=40).run(OpenLoop(u), 4.0)["x"]
    assert np.max(np.abs(coarse - fine)) < 0.02


def test_records_are_written_as_the_rig_computer_would():
    rec = VirtualServo(seed=3).run(OpenLoop(np.r_[np.zeros(50), np.full(50, 12.0)]), 1.0, title="t")
    assert rec.experiment == "servo" and rec.columns == ["time [s]", "u [V]", "x [mm]"]
    assert rec.metadata["sample_rate_hz"] == "100" and rec.sample_rate_hz == 100.0
    assert rec["u"].max() == pytest.approx(10.0, abs=1e-4)  # the DAQ's range
    assert rec["x"][0] == pytest.approx(55.0, abs=0.1)       # x = 5 mm + x_s (5.30)
    steps_ = np.diff(np.unique(np.round((rec["x"] - 5.0 - 0.64) / 12.1 / (20 / 65536), 6)))
    assert np.allclose(steps_, np.round(steps_), atol=0.01)   # 16-bit steps of the potentiometer


def test_random_steps_keep_the_carriage_in_the_stroke():
    rec = VirtualServo(seed=4).random_steps_experiment(30.0, high_V=4.0)
    assert 5.0 < rec["x"].min() and rec["x"].max() < 105.0
    moving = VirtualServo(seed=4).random_steps_experiment(30.0, low_V=1.2, keep_direction=True,
                                                          zero_fraction=0.0)
    assert np.count_nonzero(np.diff(np.sign(moving["u"]))) <= 8


def test_compensation_removes_the_steady_error_of_p_control():
    r = lambda t: 60.0  # noqa: E731
    rig = VirtualServo(seed=5, start_mm=50.0)
    plain = rig.run(PController(r, 0.3), 5.0)["x"]
    comp = rig.run(PController(r, 0.3, compensation_V=0.6), 5.0)["x"]
    assert np.mean(60.0 - plain[-100:]) == pytest.approx(0.6 / 0.3, rel=0.05)  # u0 / K_c
    assert abs(np.mean(60.0 - comp[-100:])) < 0.1


def test_rig_refusals():
    with pytest.raises(ValueError, match="duration_s"):
        VirtualServo().run(OpenLoop([0.0]), -1.0)
    with pytest.raises(ValueError, match="outside the stroke"):
        VirtualServo(start_mm=200.0).run(OpenLoop(np.zeros(10)), 0.1)
    with pytest.raises(ValueError, match="returned"):
        VirtualServo().run(lambda n, t, x: float("nan"), 0.1)
    with pytest.raises(ValueError, match="gain_V_per_mm"):
        PController(lambda t: 0.0, 0.0)


# --- the kind's models -----------------------------------------------------------------------

def test_neutral_catalogue_model_is_the_sampled_5_37():
    u = steps(600, 8)
    np.testing.assert_allclose(simulate_servo(u, DT, 8.0, 0.07, 30.0, 2.0),
                               ServoModel(8.0, 0.07).simulate(u, DT, 30.0, 2.0), atol=1e-9)


def test_coulomb_lag_against_a_fine_euler_integration():
    u = steps(800, 9, levels=(-2.5, -1.0, -0.4, 0.0, 0.5, 0.9, 2.0, 3.0))
    x = simulate_servo(u, DT, 8.0, 0.07, 0.0, 0.0, u0_V=0.6)
    f, h, v, pos, out = 8.0 * 0.6, DT / 500, 0.0, 0.0, []
    for un in u:
        out.append(pos)
        w = 8.0 * un
        for _ in range(500):
            if v == 0.0 and abs(w) <= f:
                continue
            s = math.copysign(1.0, v) if v != 0.0 else math.copysign(1.0, w)
            vn = v + h * ((w - f * s) - v) / 0.07
            if v != 0.0 and vn * v < 0.0 and abs(w) <= f:
                vn = 0.0
            pos += 0.5 * h * (v + vn)
            v = vn
    assert np.max(np.abs(x - np.array(out))) < 2e-3
    # steady motion: k (u - u0)
    assert np.diff(simulate_servo(np.full(400, 2.0), DT, 8.0, 0.07, u0_V=0.6))[-1] / DT == pytest.approx(8.0 * 1.4)


def test_speed_limit_and_play_operator():
    u = np.full(300, 5.0)
    x = simulate_servo(u, DT, 8.0, 0.07, vmax_mm_per_s=25.0)
    assert np.diff(x)[-1] / DT == pytest.approx(25.0, rel=1e-9)
    rng = np.random.default_rng(10)
    xm = np.cumsum(rng.normal(0, 0.3, 3000))
    for width in (0.2, 1.0):
        c, ref = xm[0], []
        for xi in xm:
            c = min(max(c, xi - width / 2), xi + width / 2)
            ref.append(c)
        np.testing.assert_allclose(_play(xm, width, xm[0]), ref, atol=1e-12)


def test_fractional_delay_against_a_fine_zero_order_hold():
    u = steps(300, 11)
    d = 0.037
    x = simulate_servo(u, DT, 8.0, 0.07, delay_s=d)
    fine = 100
    uf = np.repeat(u, fine)
    shift = int(round(d / DT * fine))
    uf = np.r_[np.full(shift, u[0]), uf[:-shift]]
    ref = ServoModel(8.0, 0.07).simulate(uf, DT / fine)[::fine]
    assert np.max(np.abs(x - ref)) < 1e-3
    u0 = np.r_[np.zeros(10), u]  # before the record the command is taken as its first value
    np.testing.assert_allclose(simulate_servo(u0, DT, 8.0, 0.07, delay_s=0.03)[3:],
                               simulate_servo(u0, DT, 8.0, 0.07)[:-3], atol=1e-9)


def test_asymmetric_gain_scales_negative_commands():
    u = np.r_[np.full(200, -1.0)]
    x = simulate_servo(u, DT, 8.0, 0.07, k_neg_ratio=0.75)
    assert np.diff(x)[-1] / DT == pytest.approx(-6.0, rel=1e-9)


def test_kind_is_registered_with_the_contract_names():
    kind = KINDS["servo"]
    assert isinstance(kind, Servo) and kind.nominal_parameters == ("k_mm_per_Vs", "tau_s")
    assert {c: i.parameters for c, i in kind.causes.items()} == {
        "dead-zone": ("u0_V",), "velocity-saturation": ("vmax_mm_per_s",), "backlash": ("width_mm",),
        "time-delay": ("delay_s",), "asymmetric-gain": ("k_neg_ratio",)}


# --- the kind's refusals and the records in data/ ---------------------------------------------

def test_unexciting_records_are_refused_naming_what_cannot_be_identified():
    n = 400
    with pytest.raises(NotIdentifiable, match="constant.*tau_s"):
        diagnose(record(np.full(n, 2.0), 50.0 + 16.0 * np.arange(n) * DT))
    still = 50.0 + np.random.default_rng(0).normal(0, 0.01, n)
    with pytest.raises(NotIdentifiable, match="does not move.*k_mm_per_Vs"):
        diagnose(record(steps(n, 1, levels=(-0.3, 0.3)), still))
    with pytest.raises(NotIdentifiable, match="too short"):
        diagnose(record(steps(100, 2), np.linspace(50, 60, 100)))


def test_causes_the_record_cannot_identify_are_not_tested():
    u = np.r_[np.zeros(50), np.full(350, 1.5), np.full(300, 2.5)]  # one direction, no reversal
    x = SERVO_NOMINAL.simulate(u, DT, 10.0) + np.random.default_rng(3).normal(0, 0.02, u.size)
    result = diagnose(record(u, x))
    notes = " ".join(result.notes)
    assert "backlash not tested" in notes and "reverses 0 time(s)" in notes
    assert "asymmetric-gain not tested" in notes
    assert not result.findings


def test_data_records_are_diagnosed():
    steps_ = diagnose(load_record(DATA / "steps.csv"))
    assert steps_.causes == ["dead-zone"]
    assert steps_.findings[0].parameters["u0_V"] == pytest.approx(0.6, rel=0.02)
    assert steps_.extended_parameters["k_mm_per_Vs"] == pytest.approx(8.0, rel=0.01)
    assert steps_.extended_parameters["tau_s"] == pytest.approx(0.07, rel=0.03)
    clean = diagnose(load_record(DATA / "clean.csv"))
    assert not clean.findings and not clean.unexplained
    assert clean.nominal_parameters["k_mm_per_Vs"] == pytest.approx(8.0, rel=0.005)
    for name, cause, key, value in (("velocity_saturation", "velocity-saturation", "vmax_mm_per_s", 25.0),
                                    ("backlash", "backlash", "width_mm", 1.0),
                                    ("time_delay", "time-delay", "delay_s", 0.06),
                                    ("asymmetric_gain", "asymmetric-gain", "k_neg_ratio", 0.8),
                                    ("closed_loop", "dead-zone", "u0_V", 0.6)):
        r = diagnose(load_record(DATA / f"{name}.csv"))
        assert r.causes == [cause], (name, r.causes)
        assert r.findings[0].parameters[key] == pytest.approx(value, rel=0.1), name
        assert r.findings[0].gain_points > 0


def test_static_record_gives_the_dead_zone():
    rec = load_record(DATA / "static_velocity.csv")
    sv = static_velocities(rec["time"], rec["u"], rec["x"])
    dz = fit_dead_zone(sv.u_V, sv.v_mm_per_s)
    assert dz.u0_V == pytest.approx(0.6, abs=4 * dz.u0_std + 0.002)
    assert dz.k_mm_per_Vs == pytest.approx(8.0, rel=0.005)


# --- figures ---------------------------------------------------------------------------------

def test_figures_draw_what_they_say():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(200) * DT
    u = steps(200, 12)
    x = SERVO_NOMINAL.simulate(u, DT, 50.0)
    h = plot_servo_record(t, u, x)
    assert len(h.axes) == 2 and h.axes[1].get_ylabel() == "carriage x [mm]"
    h = plot_static_velocity(0.5, 8.0, [1.0, -2.0, 0.2], [4.0, -12.0, 0.0], moving=[True, True, False])
    assert len(h.lines) == 3
    np.testing.assert_allclose(h.lines[0].get_ydata()[[0, 400, -1]], [-8.0 * 3.5, 0.0, 8.0 * 3.5])
    h = plot_servo_fit(t, x, {"nominal": x + 0.1, "extended: x": x}, legend="above")
    np.testing.assert_allclose(h.lines[3].get_ydata(), -0.1)
    h = plot_setpoint_runs(t, np.full(200, 60.0), {"a": (x, u)}, colors={"a": "extended"})
    assert h.lines[1].get_color() == "#D55E00"
    with pytest.raises(ValueError, match="u0_V"):
        plot_static_velocity(-1.0)
    plt.close("all")
