"""Friction of a platform axis: the laws, their identification, the compensation, the virtual
friction rig, the axis-friction kind and the figures of Chapter 10."""
import math

import numpy as np
import pytest

from rigtools.diagnosis import NotIdentifiable, diagnose
from rigtools.diagnosis.kinds import KINDS
from rigtools.identification import friction as F
from rigtools.rigs.platform import AXES, axis
from rigtools.physics.friction import Friction
from rigtools.records import load_record, make_record
from rigtools.virtual_rig.platform_friction import (FRICTION_CLEAN_RIG, FRICTION_OFFSET_RIG, FRICTION_X_RIG,
                                                    FrictionTestRig, Misalignment)

X = AXES["x"].friction
DATA = "data/platform"


# --- the laws ------------------------------------------------------------------------------

def test_coulomb_viscous_closed_form():
    v = np.array([-10.0, -1.0, 0.0, 2.0, 100.0])
    np.testing.assert_allclose(F.coulomb_viscous_torque(v, 0.05, 1e-3), [-0.06, -0.051, 0.0, 0.052, 0.15])


def test_stribeck_law_limits_and_the_value_at_vs():
    tc, ts, vs, c = 0.06, 0.1, 4.0, 1.5e-3
    assert F.stribeck_torque(1e-9, tc, ts, vs, c) == pytest.approx(ts, abs=1e-9)
    assert F.stribeck_torque(-1e-9, tc, ts, vs, c) == pytest.approx(-ts, abs=1e-9)
    assert F.stribeck_torque(vs, tc, ts, vs, c) == pytest.approx(tc + (ts - tc) / math.e + c * vs, rel=1e-12)
    assert F.stribeck_torque(vs, tc, ts, vs, c, delta=1.0) == pytest.approx(tc + (ts - tc) / math.e + c * vs)
    assert F.stribeck_torque(200.0, tc, ts, vs, c) == pytest.approx(tc + 200 * c, rel=1e-12)
    v = np.linspace(0.1, 50, 20)
    np.testing.assert_allclose(F.stribeck_torque(-v, tc, ts, vs, c), -F.stribeck_torque(v, tc, ts, vs, c))
    with pytest.raises(ValueError, match="vs_rad_per_s"):
        F.stribeck_torque(1.0, tc, ts, 0.0, c)
    with pytest.raises(ValueError, match="delta"):
        F.stribeck_torque(1.0, tc, ts, vs, c, delta=-1)


def test_direction_dependent_law_uses_each_direction_and_adds_the_offset():
    assert F.friction_torque(1e-9, X) == pytest.approx(X.Ts_pos_Nm)
    assert F.friction_torque(-1e-9, X) == pytest.approx(-X.Ts_neg_Nm)
    assert F.friction_torque(100.0, X) == pytest.approx(X.Tc_pos_Nm + 100 * X.c_pos_Nms, rel=1e-9)
    assert F.friction_torque(-100.0, X) == pytest.approx(-X.Tc_neg_Nm - 100 * X.c_neg_Nms, rel=1e-9)
    assert F.friction_torque(0.0, X, offset_Nm=0.01) == pytest.approx(0.01)
    along = F.FrictionAlongStroke(a1_per_m=1.0, a2_per_m2=10.0)
    assert F.friction_torque(50.0, X, x=0.05, along_stroke=along) == pytest.approx(
        1.075 * F.friction_torque(50.0, X))
    with pytest.raises(ValueError, match="position"):
        F.friction_torque(1.0, X, along_stroke=along)
    with pytest.raises(ValueError, match="finite"):
        F.friction_torque([1.0, np.nan], X)


def test_symmetric_friction_is_coulomb_viscous_without_hump():
    f = F.symmetric_friction(0.05, 1e-3)
    v = np.array([-30.0, -0.5, 0.5, 30.0])
    np.testing.assert_allclose(F.friction_torque(v, f), F.coulomb_viscous_torque(v, 0.05, 1e-3))


# --- the compensation ----------------------------------------------------------------------

def test_compensation_is_the_law_beyond_the_band_nothing_in_the_dead_band_and_a_ramp_between():
    v = np.array([-50.0, -3.0, -0.6, 0.6, 3.0, 50.0])
    np.testing.assert_allclose(F.compensation_torque(v, X), F.friction_torque(v, X))
    d, band = F.DEAD_BAND_RAD_PER_S, F.V_BAND_RAD_PER_S
    for w in (0.0, 0.5 * d, d):
        assert F.compensation_torque(w, X) == 0.0 and F.compensation_torque(-w, X) == 0.0
    for frac in (0.25, 0.5, 0.9):
        w = d + frac * band
        assert F.compensation_torque(w, X) == pytest.approx(frac * F.friction_torque(w, X))
        assert F.compensation_torque(-w, X) == pytest.approx(frac * F.friction_torque(-w, X))
    # continuous at the edges
    for edge in (d, d + band):
        for sign in (1, -1):
            inner = F.compensation_torque(sign * edge * (1 - 1e-7), X)
            outer = F.compensation_torque(sign * edge * (1 + 1e-7), X)
            assert abs(inner - outer) < 1e-6
    # a ramp through zero when there is no dead band: (|v| / band) T_f(v)
    assert F.compensation_torque(-0.5, X, dead_band_rad_per_s=0.0, v_band_rad_per_s=1.0) == pytest.approx(
        0.5 * F.friction_torque(-0.5, X))


def test_compensation_scalar_path_matches_the_vector_path_and_is_a_float():
    along = F.FrictionAlongStroke(0.5, 4.0)
    v = np.linspace(-12.0, 12.0, 97)
    x = np.linspace(-0.08, 0.08, 97)
    vec = F.compensation_torque(v, X, x, along_stroke=along, share=0.9)
    sca = [F.compensation_torque(float(a), X, float(b), along_stroke=along, share=0.9) for a, b in zip(v, x)]
    assert all(type(s) is float for s in sca)
    np.testing.assert_allclose(vec, sca, rtol=1e-12, atol=1e-15)
    with pytest.raises(ValueError, match="band"):
        F.compensation_torque(1.0, X, v_band_rad_per_s=0.0)
    with pytest.raises(ValueError, match="dead_band"):
        F.compensation_torque(1.0, X, dead_band_rad_per_s=-1.0)
    with pytest.raises(ValueError, match="finite"):
        F.compensation_torque(float("nan"), X)
    with pytest.raises(ValueError, match="position"):
        F.compensation_torque(1.0, X, along_stroke=along)


# --- identification --------------------------------------------------------------------------

def _cv_table(f, rng=None, noise=0.0, speeds=(0.5, 1, 2, 3, 4, 6, 8, 12, 20, 30, 50, 80, 120, 150)):
    s = np.array(speeds, float)
    v = np.concatenate([-s[::-1], s])
    t = F.friction_torque(v, f)
    if rng is not None:
        t = t + noise * rng.standard_normal(v.size)
    return v, t


def test_fit_viscous_recovers_each_direction_exactly_on_its_line():
    v, t = _cv_table(X)
    fit = F.fit_viscous(v, t, v_min_rad_per_s=30.0)
    assert fit.positive.Tc_Nm == pytest.approx(X.Tc_pos_Nm, abs=1e-9)
    assert fit.positive.c_Nms == pytest.approx(X.c_pos_Nms, rel=1e-9)
    assert fit.negative.Tc_Nm == pytest.approx(X.Tc_neg_Nm, abs=1e-9)
    assert fit.negative.c_Nms == pytest.approx(X.c_neg_Nms, rel=1e-9)
    assert fit.c_mean_Nms == pytest.approx(0.5 * (X.c_pos_Nms + X.c_neg_Nms), rel=1e-9)


def test_fit_viscous_standard_errors_match_the_scatter_of_repeats():
    rng = np.random.default_rng(4)
    est = []
    for _ in range(400):
        v, t = _cv_table(X, rng, 2e-3)
        est.append(F.fit_viscous(v, t).positive.c_Nms)
    v, t = _cv_table(X, np.random.default_rng(5), 2e-3)
    se = F.fit_viscous(v, t).positive.se_c_Nms
    assert np.std(est) == pytest.approx(se, rel=0.25)
    assert np.mean(est) == pytest.approx(X.c_pos_Nms, abs=3 * se / np.sqrt(400) + 1e-7)


def test_fit_viscous_refuses_too_few_speeds():
    with pytest.raises(ValueError, match="3 at least"):
        F.fit_viscous([30.0, 40.0, -30.0, -40.0, -50.0], [0.1, 0.11, -0.1, -0.11, -0.12])
    with pytest.raises(ValueError, match="beyond the Stribeck region"):
        F.fit_viscous([1.0, 2.0, 3.0], [0.1, 0.1, 0.1])
    with pytest.raises(ValueError, match="speeds but"):
        F.fit_viscous([30.0, 40.0], [0.1])


def test_fit_stribeck_recovers_the_planted_law_with_breakaways():
    v, t = _cv_table(X)
    b = np.array([X.Ts_pos_Nm] * 3 + [-X.Ts_neg_Nm] * 3)
    fit = F.fit_stribeck(v, t, b, weights="equal")
    for name in ("Tc_pos_Nm", "Ts_pos_Nm", "c_pos_Nms", "Tc_neg_Nm", "Ts_neg_Nm", "c_neg_Nms", "vs_rad_per_s"):
        assert getattr(fit.friction, name) == pytest.approx(getattr(X, name), rel=1e-5), name


def test_fit_stribeck_errors_cover_the_truth_on_noisy_data():
    rng = np.random.default_rng(11)
    v, t = _cv_table(X, rng, 1.5e-3)
    b = np.concatenate([X.Ts_pos_Nm + 3e-3 * rng.standard_normal(4), -X.Ts_neg_Nm + 3e-3 * rng.standard_normal(4)])
    fit = F.fit_stribeck(v, t, b)
    for name, se in fit.std_errors.items():
        assert se > 0
        assert abs(getattr(fit.friction, name) - getattr(X, name)) < 4 * se, name
    curve, lo, hi = fit.band(np.array([-20.0, -2.0, 2.0, 20.0]))
    assert np.all(lo < curve) and np.all(curve < hi)


def test_fit_stribeck_refusals():
    v, t = _cv_table(X)
    with pytest.raises(ValueError, match="zero speed"):
        F.fit_stribeck(np.append(v, 0.0), np.append(t, 0.0))
    with pytest.raises(ValueError, match="negative direction"):
        F.fit_stribeck(v[v > 0], t[v > 0])
    with pytest.raises(ValueError, match="too few"):
        F.fit_stribeck(v[::4], t[::4])
    fast = np.abs(v) >= 30
    with pytest.raises(ValueError, match="vs_rad_per_s cannot be identified"):
        F.fit_stribeck(np.concatenate([v[fast], v[fast] * 1.1]), np.concatenate([t[fast], F.friction_torque(v[fast] * 1.1, X)]),
                       [X.Ts_pos_Nm, X.Ts_pos_Nm, -X.Ts_neg_Nm, -X.Ts_neg_Nm])


def test_fit_along_stroke_recovers_the_factor():
    x = np.repeat(np.linspace(-0.08, 0.08, 7), 2)
    sign = np.tile([1.0, -1.0], 7)
    truth = F.FrictionAlongStroke(0.4, 6.0)
    t = sign * np.where(sign > 0, X.Ts_pos_Nm, X.Ts_neg_Nm) * truth.factor(x)
    fit = F.fit_along_stroke(x, t * (1 + 1e-4 * np.random.default_rng(2).standard_normal(x.size)))
    assert fit.a1_per_m == pytest.approx(0.4, abs=0.02)
    assert fit.a2_per_m2 == pytest.approx(6.0, abs=0.5)
    assert fit.se_a1_per_m > 0
    with pytest.raises(ValueError, match="4 positions"):
        F.fit_along_stroke([0.0, 0.0, 0.01], [0.1, -0.1, 0.1])


def _synthetic_ramp(t_break=0.5, ramp=0.2, creep=0.17, n=900, h=1e-3):
    t = np.arange(n) * h
    torque = ramp * t
    angle = creep * t + np.where(t > t_break, 400.0 * (t - t_break) ** 2, 0.0)
    return t, torque, angle


def test_breakaway_reads_the_torque_where_motion_begins():
    t, q, a = _synthetic_ramp()
    b = F.breakaway_torque(t, q, a)
    assert b.direction == 1
    assert b.torque_Nm == pytest.approx(0.2 * 0.5, abs=0.004)
    b = F.breakaway_torque(t, -q, -a)
    assert b.direction == -1 and b.torque_Nm == pytest.approx(-0.1, abs=0.004)


def test_breakaway_refusals():
    t, q, a = _synthetic_ramp(t_break=2.0)
    with pytest.raises(ValueError, match="did not move"):
        F.breakaway_torque(t, q, a)
    with pytest.raises(ValueError, match="not at rest"):
        F.breakaway_torque(t, q, 5.0 * t)
    with pytest.raises(ValueError, match="differ in length"):
        F.breakaway_torque(t, q[:-1], a)
    with pytest.raises(ValueError, match="non-finite"):
        F.breakaway_torque(t, np.where(t > 0.3, np.nan, q), a)
    with pytest.raises(ValueError, match="increase"):
        F.breakaway_torque(t[::-1], q, a)


# --- the virtual friction rig ----------------------------------------------------------------

def _quiet(**changes):
    return FrictionTestRig(misalignment=Misalignment(gain=0.0), run_to_run=0.0, torque_noise_Nm=0.0,
                           cogging_Nm=0.0, ripple_fraction=0.0, **changes)


def test_rig_holds_the_speed_and_measures_the_law_away_from_stick_slip():
    rig = _quiet(seed=3)
    speeds = np.array([-120.0, -40.0, -10.0, -0.7, 0.7, 10.0, 40.0, 120.0])
    runs = rig.constant_velocity_runs(speeds)
    np.testing.assert_allclose(runs.v, speeds, rtol=2e-3)
    np.testing.assert_allclose(runs.T, F.friction_torque(runs.v, rig.friction_law), atol=1e-3)
    assert not runs.stick_slip.any()
    # the windows are centred on the middle of the stroke and inside it
    np.testing.assert_allclose(runs.window_m.sum(axis=1), 0.0, atol=1e-12)
    assert np.all(np.abs(runs.window_m) <= axis("x").stroke_m)


def test_rig_screw_oscillates_where_the_hump_falls_fastest():
    # the falling Stribeck slope, up to 2 (Ts - Tc) / (vs sqrt(2 e)) = 8.6e-3 N m s near
    # vs / sqrt(2), outweighs the viscous and belt damping (1.7e-3 N m s): the screw swings on the
    # belt while the motor holds its speed
    runs = _quiet(seed=3).constant_velocity_runs([0.7, 2.2, 2.8, 12.0])
    assert np.all(runs.screw_speed_spread[1:3] > 0.3)
    assert np.all(runs.screw_speed_spread[[0, 3]] < 0.02)


def test_rig_misalignment_raises_the_friction_with_the_window():
    rig = _quiet(seed=3).with_(misalignment=Misalignment(aligned_at_m=0.0, gain=0.1))
    runs = rig.constant_velocity_runs([0.7, 60.0])
    ratio = runs.T / F.friction_torque(runs.v, rig.friction_law)
    half = runs.window_m[:, 1]
    # factor 1 + gain |x| / stroke averaged over a window centred on x = 0: 1 + gain half / (2 stroke)
    np.testing.assert_allclose(ratio, 1 + 0.1 * half / (2 * 0.1), atol=2e-3)
    assert ratio[1] > ratio[0] + 0.01


def test_rig_offset_and_refusals():
    runs = _quiet(seed=1, torque_offset_Nm=0.01, friction=F.symmetric_friction(0.05, 1e-3)).constant_velocity_runs(
        [-50.0, 50.0])
    assert runs.T.sum() == pytest.approx(0.02, abs=1e-3)
    with pytest.raises(ValueError, match="too fast for the stroke"):
        _quiet().constant_velocity_runs([400.0])
    with pytest.raises(ValueError, match="non-zero"):
        _quiet().constant_velocity_runs([0.0, 1.0])
    with pytest.raises(ValueError, match="within"):
        _quiet().breakaway_runs([0.2])


def test_rig_breakaway_runs_find_the_static_level_after_the_belt_winds_up():
    rig = _quiet(seed=5)
    runs = rig.breakaway_runs([-0.05, 0.05], ramp_Nm_per_s=0.2)
    assert [r.direction for r in runs] == [1, -1, 1, -1]
    for run in runs:
        b = F.breakaway_torque(run.time_s, run.torque_Nm, run.motor_angle_rad)
        assert b.direction == run.direction
        # a Gaussian hump is flat at rest, so motion is seen a little late: within 5 %
        assert abs(b.torque_Nm) == pytest.approx(run.static_Nm, rel=0.05)
        assert abs(b.torque_Nm) >= run.static_Nm
        # before it moves the screw holds and the motor turns by the belt's twist, T / k_belt
        twist = abs(run.motor_angle_rad[b.index] - run.motor_angle_rad[0])
        assert twist == pytest.approx(abs(b.torque_Nm) / axis("x").k_belt_Nm_per_rad, rel=0.2)


def test_rig_records_are_axis_friction_records_and_deterministic():
    a = FRICTION_X_RIG.constant_velocity_test([-20.0, -5.0, -1.0, 1.0, 5.0, 20.0, 60.0, 100.0])
    b = FRICTION_X_RIG.constant_velocity_test([-20.0, -5.0, -1.0, 1.0, 5.0, 20.0, 60.0, 100.0])
    assert a.experiment == "axis-friction" and a == b
    assert np.all(np.diff(a["v"]) > 0)


# --- the kind --------------------------------------------------------------------------------

def _record(v, t, **meta):
    return make_record("axis-friction", {"v [rad/s]": v, "T [N m]": t}, **meta)


def test_kind_recovers_an_exact_offset_and_calls_it_an_offset():
    rng = np.random.default_rng(0)
    v, t = _cv_table(F.symmetric_friction(0.05, 1.2e-3))
    v = np.tile(v, 2)
    t = np.tile(t, 2) + 0.008 + 3e-4 * rng.standard_normal(v.size)
    r = diagnose(_record(v, t))
    assert r.causes == ["torque-offset"]
    assert r.findings[0].parameters["T0_Nm"] == pytest.approx(0.008, abs=3e-4)
    assert r.extended_parameters["Tc_Nm"] == pytest.approx(0.05, abs=5e-4)


def test_kind_calls_a_difference_of_slopes_an_asymmetry():
    rng = np.random.default_rng(1)
    f = Friction(0.05, 0.05, 1.2e-3, 0.05, 0.05, 1.5e-3, 4.0)
    v, t = _cv_table(f)
    v = np.tile(v, 2)
    t = np.tile(t, 2) + 3e-4 * rng.standard_normal(v.size)
    r = diagnose(_record(v, t))
    assert r.causes == ["asymmetric-friction"]
    p = r.findings[0].parameters
    assert p["c_neg_Nms"] == pytest.approx(1.5e-3, rel=0.03)
    assert p["Ts_neg_Nm"] == p["Tc_neg_Nm"]          # no hump without stribeck


def test_kind_refusals_and_notes():
    v, t = _cv_table(X)
    with pytest.raises(NotIdentifiable, match="zero speed"):
        diagnose(_record(np.append(v, 0.0), np.append(t, 0.0)))
    with pytest.raises(NotIdentifiable, match="opposes the speed"):
        diagnose(_record(v, -t))
    with pytest.raises(NotIdentifiable, match="at least 3"):
        diagnose(_record(np.array([5.0, 5.0, 10.0, 10.0, -5.0, -5.0, -10.0, -10.0]),
                         F.friction_torque(np.array([5.0, 5.0, 10.0, 10.0, -5.0, -5.0, -10.0, -10.0]), X)))
    with pytest.raises(NotIdentifiable, match="ratio under 2"):
        vv = np.array([10.0, 11.0, 12.0, 13.0, -10.0, -11.0, -12.0, -13.0])
        diagnose(_record(vv, F.friction_torque(vv, X)))
    with pytest.raises(NotIdentifiable, match="relative_error"):
        diagnose(_record(v, t, relative_error="-1"))
    one = diagnose(_record(v[v > 0], t[v > 0]))
    assert any("torque-offset not tested" in n and "0 negative" in n for n in one.notes)
    assert any("asymmetric-friction not tested" in n for n in one.notes)
    fast = np.abs(v) >= 20
    narrow = diagnose(_record(v[fast], t[fast]))
    assert any("stribeck not tested" in n and "decade" in n for n in narrow.notes)


def test_kind_catalogue_is_the_contract():
    kind = KINDS["axis-friction"]
    assert kind.nominal_parameters == ("Tc_Nm", "c_Nms")
    assert {c: i.parameters for c, i in kind.causes.items()} == {
        "stribeck": ("Ts_Nm", "vs_rad_per_s"),
        "asymmetric-friction": ("Tc_neg_Nm", "c_neg_Nms", "Ts_neg_Nm"),
        "torque-offset": ("T0_Nm",)}


@pytest.fixture(scope="module")
def data_results():
    return {name: diagnose(load_record(f"{DATA}/friction_{name}.csv")) for name in ("x", "clean", "offset")}


def test_x_axis_record_shows_stribeck_and_asymmetry(data_results):
    r = data_results["x"]
    assert sorted(r.causes) == ["asymmetric-friction", "stribeck"]
    assert not r.unexplained and all(f.gain_points > 1 for f in r.findings)
    p, f = r.extended_parameters, FRICTION_X_RIG.friction_law
    # the rig's friction is 2-3 % above its law (misalignment along the stroke)
    assert p["Ts_Nm"] == pytest.approx(f.Ts_pos_Nm, rel=0.05)
    assert p["Ts_neg_Nm"] == pytest.approx(f.Ts_neg_Nm, rel=0.05)
    assert p["vs_rad_per_s"] == pytest.approx(f.vs_rad_per_s, rel=0.1)
    assert p["c_neg_Nms"] == pytest.approx(f.c_neg_Nms, rel=0.05)
    assert p["c_Nms"] == pytest.approx(f.c_pos_Nms, rel=0.05)


def test_clean_record_gives_nothing_and_offset_record_an_offset(data_results):
    clean, off = data_results["clean"], data_results["offset"]
    assert clean.findings == [] and not clean.unexplained
    assert off.causes == ["torque-offset"]
    assert off.findings[0].parameters["T0_Nm"] == pytest.approx(FRICTION_OFFSET_RIG.torque_offset_Nm, rel=0.05)
    assert clean.nominal_parameters["Tc_Nm"] == pytest.approx(FRICTION_CLEAN_RIG.friction_law.Tc_pos_Nm, rel=0.03)


# --- figures ---------------------------------------------------------------------------------

def test_figures_draw_what_they_document():
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    v, t = _cv_table(X)
    h = F.plot_constant_velocity(v, t, F.fit_viscous(v, t))
    assert len(h.lines) == 3 and "[N m]" in h.ax.get_ylabel() and "[rad/s]" in h.ax.get_xlabel()
    fit = F.fit_stribeck(v, t, [X.Ts_pos_Nm] * 2 + [-X.Ts_neg_Nm] * 2, weights="equal")
    h = F.plot_stribeck_curve(fit=fit, measured=(v, t), breakaway_Nm=[0.1, -0.075], truth=X)
    assert len(h.lines) == 6
    np.testing.assert_allclose(h.lines[0].get_ydata(), F.friction_torque(h.lines[0].get_xdata(), fit.friction))
    h = F.plot_compensation(X)
    np.testing.assert_allclose(h.lines[2].get_ydata(), F.compensation_torque(h.lines[2].get_xdata(), X))
    runs = _quiet(seed=5).breakaway_runs([0.0], ramp_Nm_per_s=0.3)
    h = F.plot_breakaway(runs, [F.breakaway_torque(r.time_s, r.torque_Nm, r.motor_angle_rad) for r in runs])
    assert len(h.axes) == 2 and len(h.lines) == 4
    h = F.plot_stribeck_explorer()
    assert len(h.axes) == 2
    with pytest.raises(ValueError, match="friction law or a fit"):
        F.plot_stribeck_curve()
    plt.close("all")
