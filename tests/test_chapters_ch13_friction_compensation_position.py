"""Friction compensation and position control of the platform (paper Sections V.B, V.C, Fig. 10):
the closed forms of the chapter's module against python-control's closed loop, and the
compensation, its over-compensation and the circle on the virtual platform."""
from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

from rigtools.virtual_rig.campaign import CIRCLE_PERIOD_S, CIRCLE_RADIUS_M, tone_amplitude, tracking_error_m
from rigtools.figures.platform import frequency_response
from rigtools.figures.position import belt_mode, belt_mode_damping, describing_gain, error_stats, friction_disturbance_error, hold_reference, limit_cycle_prediction, placed_poles, plot_belt_damping, plot_block_diagram, plot_circle, plot_compensation_near_zero, plot_limit_cycle, plot_position_loop, plot_position_poles, plot_position_transmissibility, plot_setpoint_response, plot_slow_move, plot_speed_filter, position_loop_transmissibility, quasi_static_error, rigid_loop_polynomial, setpoint_response, simulate, slow_move_reference, speed_filter, virtual_mass_poles
from rigtools.physics.friction import symmetric_friction
from rigtools.rigs.platform import axis
from rigtools.design.vibration import closed_loop, paper_design, position_gains
from rigtools.virtual_rig.platform import circle_reference, sine_base

TAU = 2 * math.pi


def _real_sorted(poles):
    return np.sort_complex(np.asarray(poles, dtype=complex))


# --- the position loop ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["x", "y", "z"])
def test_placed_poles_are_the_roots_the_gains_give(name):
    d = paper_design(name)
    p = d.axis
    kp, kd = position_gains(d)
    m = p.J_total_kgm2 / p.r_m_per_rad
    roots = np.roots([m, kd, kp + p.balance_stiffness_N_per_m * p.r_m_per_rad])
    np.testing.assert_allclose(_real_sorted(roots), placed_poles(d), rtol=1e-12)
    w = TAU * (1.0 if name == "z" else 2.0)
    expected = -w * (1.1 + np.array([1, -1]) * math.sqrt(1.1 ** 2 - 1))   # zeta 1.1: two real poles
    np.testing.assert_allclose(np.sort(placed_poles(d).real), np.sort(expected), rtol=1e-12)


@pytest.mark.parametrize("name", ["x", "y", "z"])
@pytest.mark.parametrize("changes", [{}, {"viscous_compensation": 0.0}, {"viscous_compensation": 0.5},
                                     {"compensation_filter_Hz": 3.0, "derivative_filter_Hz": 40.0},
                                     {"position_Hz": 0.5, "position_damping": 1.0}])
def test_rigid_loop_poles_are_the_roots_of_the_derived_polynomial(name, changes):
    d = paper_design(name).with_(**changes)
    cl = closed_loop(d, rigid=True, acceleration_loop=False)
    np.testing.assert_allclose(_real_sorted(cl.poles()), _real_sorted(np.roots(rigid_loop_polynomial(d))),
                               rtol=1e-6)


def test_the_design_filters_move_the_placed_poles():
    # what the paper's design gives: 1.59 Hz and 2.02 Hz, not the placed 1.28 Hz and 3.12 Hz
    d = paper_design("x")
    got = np.sort(np.abs(np.roots(rigid_loop_polynomial(d)))[:0:-1])[:2] / TAU
    np.testing.assert_allclose(got, [1.5918, 2.0218], atol=5e-4)
    # mostly the compensation filter: below f_v the residual c s^2/(s + w_v) is an inertia c/w_v
    p = d.axis
    kp, kd = position_gains(d)
    r = p.r_m_per_rad
    J = p.J_total_kgm2 + p.c_Nms / (TAU * d.compensation_filter_Hz)
    approx = np.sort(np.abs(np.roots([J, r * kd, r * kp]))) / TAU
    np.testing.assert_allclose(got, approx, rtol=0.03)


@pytest.mark.parametrize("name", ["x", "z"])
def test_without_filters_the_rigid_loop_converges_to_the_placed_poles(name):
    d = paper_design(name)
    errors = []
    for f in (1e4, 1e5, 1e6):
        dd = d.with_(compensation_filter_Hz=f, derivative_filter_Hz=f)
        poles = _real_sorted(closed_loop(dd, rigid=True, acceleration_loop=False).poles())
        slow = np.sort(poles[np.abs(poles) < 1e3].real)
        errors.append(np.max(np.abs(slow - np.sort(placed_poles(d).real)) / np.abs(np.sort(placed_poles(d).real))))
    assert errors[-1] < 1e-5
    assert errors[0] / errors[1] > 8 and errors[1] / errors[2] > 8       # first order in 1/f


def test_position_loop_transmissibility_closed_form():
    p = axis("x")
    rho = (p.J_screw_kgm2 + p.J_motor_star_kgm2) / p.J_total_kgm2
    w = TAU * 2.0
    s = 1j * TAU * 5.0
    by_hand = abs((rho * s * s + 2.2 * w * s + w * w) / (s * s + 2.2 * w * s + w * w))
    assert position_loop_transmissibility(p, [5.0])[0] == pytest.approx(by_hand, rel=1e-12)
    assert position_loop_transmissibility(p, [5.0])[0] == pytest.approx(0.7345, abs=5e-4)
    assert position_loop_transmissibility(p, [1e4])[0] == pytest.approx(rho, rel=1e-3)
    assert position_loop_transmissibility(p, [1e-4])[0] == pytest.approx(1.0, rel=1e-3)
    np.testing.assert_allclose(position_loop_transmissibility(p, [3.0, 5.0], position_Hz=0.0), rho, rtol=1e-12)
    # python-control's rigid closed loop with the filters pushed out of the way
    d = paper_design("x").with_(compensation_filter_Hz=1e5, derivative_filter_Hz=1e5)
    f = np.array([0.5, 2.0, 5.0, 10.0])
    cl = closed_loop(d, rigid=True, acceleration_loop=False)
    np.testing.assert_allclose(np.abs(frequency_response(cl, "a_top", "a_b", f)),
                               position_loop_transmissibility(p, f), rtol=1e-3)


def test_a_slower_position_loop_passes_less_vibration():
    p = axis("x")
    f = np.array([3.0, 5.0, 10.0])
    fast = position_loop_transmissibility(p, f, 2.0, 1.1)
    slow = position_loop_transmissibility(p, f, 0.5, 1.0)
    assert np.all(slow < fast)
    assert np.all(fast > 0.45)          # the paper's loop lets half of the base's acceleration through


@pytest.mark.parametrize("name", ["x", "z"])
def test_virtual_mass_slows_the_position_poles(name):
    d = paper_design(name)
    p = d.axis
    m = p.J_total_kgm2 / p.r_m_per_rad
    est = virtual_mass_poles(d)
    wn = TAU * d.position_Hz
    k = math.sqrt(m / (m + d.mu_Nm_per_m_s2))
    np.testing.assert_allclose(np.abs(est), wn * k, rtol=1e-10)
    np.testing.assert_allclose(-est.real / np.abs(est), d.position_damping * k, rtol=1e-10)
    # the design model with both loops: its slow complex pair is the estimate within 10 %
    poles = np.asarray(closed_loop(d, rigid=True).poles())
    pair = poles[(poles.imag > 0) & (np.abs(poles) < 2 * wn)]
    assert pair.size == 1
    assert abs(pair[0]) == pytest.approx(abs(est[0]), rel=0.10)
    zeta, zeta_est = -pair[0].real / abs(pair[0]), -est[0].real / abs(est[0])
    # the accelerometer's 0.2 Hz AC coupling takes damping away, the closer the pair is to it the more
    assert zeta < zeta_est
    if name == "x":
        assert zeta == pytest.approx(zeta_est, rel=0.10)
    assert abs(pair[0]) < 0.4 * wn       # the acceleration loop makes the position loop three times slower


def test_setpoint_feedforward_makes_the_rigid_axis_follow_exactly():
    d = paper_design("x").with_(compensation_filter_Hz=1e5, derivative_filter_Hz=1e5)
    f = np.array([0.1, 0.5, 2.0, 5.0, 10.0])
    np.testing.assert_allclose(setpoint_response(d, f, "full", rigid=True), 1.0, atol=1e-4)
    # the inertia alone: the acceleration loop fights the motion, |x/x_ref| -> m / (m + mu |C_a|)
    assert abs(setpoint_response(d, [5.0], "inertia", rigid=True)[0]) < 0.35
    # the position loop alone lags far behind at 2 Hz
    assert abs(setpoint_response(d, [2.0], "none", rigid=True)[0]) < 0.4
    with pytest.raises(ValueError, match="feedforward"):
        setpoint_response(d, f, "half")


# --- the viscous compensation and the belt mode ---------------------------------------------------

def test_speed_filter_lag_at_5_and_10_Hz():
    h = speed_filter([5.0, 10.0], 10.0)
    np.testing.assert_allclose(np.degrees(-np.angle(h)), [math.degrees(math.atan(0.5)), 45.0], rtol=1e-12)
    np.testing.assert_allclose(np.abs(1 - h), [1 / math.sqrt(5), 1 / math.sqrt(2)], rtol=1e-12)


def test_unfiltered_compensation_is_negative_damping_on_the_motor():
    d = paper_design("x")
    p = d.axis
    b = belt_mode_damping(d, math.inf)
    assert b["compensation"] == pytest.approx(-p.c_Nms, rel=1e-12)
    assert -b["compensation"] > 5 * p.c_belt_Nms_per_rad        # far more than the belt's own damping
    assert b["belt"] + b["screw"] + b["compensation"] < 0       # without the position loop: unstable


@pytest.mark.parametrize("f_v, stable", [(1e5, False), (10.0, True)])
def test_a_slow_position_loop_needs_the_filtered_speed(f_v, stable):
    d = paper_design("x").with_(position_Hz=0.5, position_damping=1.0, compensation_filter_Hz=f_v)
    s = belt_mode(closed_loop(d, acceleration_loop=False), d.axis)
    assert (s.real < 0) == stable
    zeta = -s.real / abs(s)
    assert belt_mode_damping(d)["zeta"] == pytest.approx(zeta, abs=0.01)


def test_paper_position_loop_damps_the_belt_even_unfiltered():
    d = paper_design("x").with_(compensation_filter_Hz=1e5)
    s = belt_mode(closed_loop(d, acceleration_loop=False), d.axis)
    assert -s.real / abs(s) == pytest.approx(belt_mode_damping(d)["zeta"], abs=0.01)
    assert s.real < 0


# --- over-compensation: describing function -------------------------------------------------------

def test_describing_gain_of_coulomb_and_viscous():
    f = symmetric_friction(0.06, 1.5e-3)
    V = np.array([0.5, 5.0, 50.0])
    np.testing.assert_allclose(describing_gain(f, V), 4 * 0.06 / (math.pi * V) + 1.5e-3, rtol=1e-5)
    with pytest.raises(ValueError):
        describing_gain(f, [0.0])


def test_limit_cycle_prediction_balances_the_derivative_term():
    d = paper_design("x")
    lc = limit_cycle_prediction(d, 1.5)
    kp, kd = position_gains(d)
    r = d.axis.r_m_per_rad
    assert 0.5 * describing_gain(d.axis.friction, [lc.speed_rad_per_s])[0] == pytest.approx(kd * r, rel=2e-3)
    assert lc.f_Hz == pytest.approx(math.sqrt(kp / (kp / (TAU * 2.0) ** 2 + d.mu_Nm_per_m_s2)) / TAU, rel=1e-9)
    assert lc.amplitude_m == pytest.approx(lc.speed_rad_per_s * r / (TAU * lc.f_Hz), rel=1e-12)
    # more over-compensation, a larger cycle
    assert limit_cycle_prediction(d, 2.0).amplitude_m > lc.amplitude_m > limit_cycle_prediction(d, 1.25).amplitude_m
    with pytest.raises(ValueError, match="share > 1"):
        limit_cycle_prediction(d, 1.0)


# --- the virtual platform -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def slow_moves():
    ref = slow_move_reference(0.020, 0.25)
    return {share: simulate("x", 8.0, x_ref=ref, share=share, seed=1) for share in (0.0, 0.5, 1.0, 1.5)}


def test_compensation_cuts_the_slow_move_error_tenfold(slow_moves):
    rms = {k: error_stats(run, 0.5)["rms_mm"] for k, run in slow_moves.items()}
    assert rms[0.0] > 10 * rms[1.0], rms
    assert rms[1.0] < 1.0
    # half the compensation, about half the error
    assert rms[0.5] == pytest.approx(0.5 * rms[0.0], rel=0.2)


def test_uncompensated_error_is_the_friction_over_the_loop_stiffness(slow_moves):
    d = paper_design("x")
    run = slow_moves[0.0]
    qs = quasi_static_error(d, slow_move_reference(0.020, 0.25), run.time, 0.0)
    m = run.time >= 0.5
    assert error_stats(run, 0.5)["rms_mm"] == pytest.approx(1e3 * np.sqrt(np.mean(qs[m] ** 2)), rel=0.15)
    # the axis sticks at a reversal until the loop's torque reaches the static level: at most Ts / K_p
    kp, _ = position_gains(d)
    assert error_stats(run, 0.5)["max_mm"] < 1e3 * d.axis.friction.Ts_pos_Nm / kp * 1.1


@pytest.mark.parametrize("share, tol", [(1.5, 0.3), (0.5, 0.5)])
def test_linear_model_with_friction_as_a_disturbance_predicts_the_error(slow_moves, share, tol):
    # the friction at the set-point's speed through the design model: close where the axis does
    # not stick (over-compensated it never does), worse where it sticks at the reversals
    run = slow_moves[share]
    e = run.x_encoder - run.x_ref
    pred = friction_disturbance_error(paper_design("x"), slow_move_reference(0.020, 0.25), run.time, share)
    m = run.time >= 0.5
    assert np.sqrt(np.mean((pred - e)[m] ** 2)) < tol * np.sqrt(np.mean(e[m] ** 2))
    assert np.sqrt(np.mean(pred[m] ** 2)) == pytest.approx(np.sqrt(np.mean(e[m] ** 2)), rel=0.15)


def test_over_compensation_raises_the_error(slow_moves):
    rms = {k: error_stats(run, 0.5)["rms_mm"] for k, run in slow_moves.items()}
    assert rms[1.5] > 5 * rms[1.0], rms
    # it leads instead of lagging: the error has the sign of the speed
    run = slow_moves[1.5]
    v = np.gradient(run.x_ref, run.time)
    moving = np.abs(v) > 0.5 * np.max(np.abs(v))
    assert np.mean(np.sign(v[moving]) * (run.x_encoder - run.x_ref)[moving]) > 0


@pytest.fixture(scope="module")
def holds():
    ref = hold_reference(0.020, 2.0)
    out = {(1.0, 1): simulate("x", 6.0, x_ref=ref, share=1.0, seed=1)}
    out.update({(1.5, seed): simulate("x", 6.0, x_ref=ref, share=1.5, seed=seed) for seed in (1, 2, 3, 4)})
    return out


def test_over_compensation_never_comes_to_rest(holds):
    # which of its two limit cycles an over-compensated axis falls into depends on the noise; it
    # falls into one: the slow hunt of the position loop or a chatter that shakes the upper base
    calm = holds[(1.0, 1)]
    calm_ptp = error_stats(calm, 3.0)["ptp_mm"]
    calm_top = float(np.std(calm.top[calm.time >= 3.0]))
    for (share, seed), run in holds.items():
        if share != 1.5:
            continue
        ptp = error_stats(run, 3.0)["ptp_mm"]
        top = float(np.std(run.top[run.time >= 3.0]))
        assert ptp > 10 * calm_ptp or top > 10 * calm_top, (seed, ptp, top)


def test_over_compensation_hunts_at_the_describing_function_cycle(holds):
    lc = limit_cycle_prediction(paper_design("x"), 1.5)
    slow = []
    for (share, seed), run in holds.items():
        m = run.time >= 3.0
        e = (run.x_encoder - run.x_ref)[m]
        if share == 1.5 and np.ptp(e) > lc.amplitude_m:
            slow.append(e)
    assert slow, "no seed fell into the slow cycle"
    for e in slow:
        assert 0.5 * np.ptp(e) == pytest.approx(lc.amplitude_m, rel=0.25)
        crossings = np.nonzero(np.diff(np.sign(e - np.mean(e))) != 0)[0]
        f = 0.5 * (len(crossings) - 1) / ((crossings[-1] - crossings[0]) * 1e-3)
        assert f == pytest.approx(lc.f_Hz, rel=0.15)


def test_compensation_speed_trades_rest_chatter_against_isolation():
    ref = hold_reference(0.020, 2.0)
    top_rest, iso = {}, {}
    for speed in ("blended", "set-point"):
        run = simulate("x", 6.0, x_ref=ref, share=1.0, speed=speed, seed=1)
        top_rest[speed] = float(np.std(run.top[run.time >= 3.0]))
        b = simulate("x", 5.0, base=sine_base(5.0, 4.0), share=1.0, speed=speed, seed=1)
        m = b.time >= 2.5
        iso[speed] = tone_amplitude(b.time[m], b.base[m], 5.0) / tone_amplitude(b.time[m], b.top[m], 5.0)
    assert top_rest["set-point"] < 0.05 < 0.1 < top_rest["blended"]       # the encoder's speed chatters at rest
    assert iso["blended"] > iso["set-point"] + 0.8                       # but it is what isolates
    assert iso["blended"] == pytest.approx(4.0, abs=0.4)


@pytest.fixture(scope="module")
def circles():
    z = simulate("z", 12.0, x_ref=circle_reference(CIRCLE_RADIUS_M, CIRCLE_PERIOD_S, "z"), seed=17)
    x0 = simulate("x", 12.0, x_ref=circle_reference(CIRCLE_RADIUS_M, CIRCLE_PERIOD_S, "x"), seed=0)
    x5 = simulate("x", 12.0, x_ref=circle_reference(CIRCLE_RADIUS_M, CIRCLE_PERIOD_S, "x"), base=sine_base(5.0, 4.0), seed=0)
    return {"still": (x0, z), "5 Hz": (x5, z)}


def _radial_rms_mm(pair, t0=3.0):
    ex, ez = tracking_error_m(pair[0]), tracking_error_m(pair[1])
    m = pair[0].time >= t0
    return 1e3 * float(np.sqrt(np.mean((ex ** 2 + ez ** 2)[m])))


def test_circle_is_followed_within_a_millimetre_without_base_excitation(circles):
    assert _radial_rms_mm(circles["still"]) < 1.0


def test_circle_with_5Hz_on_x_stays_within_3_mm(circles):
    assert _radial_rms_mm(circles["5 Hz"]) < 3.0
    for run in circles["5 Hz"]:
        assert not run.stroke_exceeded and run.saturated_fraction == 0.0


# --- refusals and figures -------------------------------------------------------------------------

def test_refusals():
    with pytest.raises(TypeError):
        placed_poles("x")
    with pytest.raises(ValueError):
        position_loop_transmissibility(axis("x"), [-1.0])
    with pytest.raises(ValueError):
        position_loop_transmissibility(axis("x"), [np.nan])
    with pytest.raises(ValueError):
        speed_filter([5.0], 0.0)
    with pytest.raises(ValueError, match="speed"):
        simulate("x", 0.1, speed="encoder")
    with pytest.raises(ValueError):
        slow_move_reference(-0.02)
    with pytest.raises(ValueError):
        hold_reference(0.02, 0.0)
    with pytest.raises(ValueError):
        belt_mode_damping(paper_design("x"), 0.0)
    with pytest.raises(ValueError, match="no runs"):
        plot_slow_move({})


def test_figures_draw_what_they_name(slow_moves, holds, circles):
    d = paper_design("x")
    h = plot_speed_filter((5.0, 10.0))
    assert len(h.lines) == 4
    h = plot_belt_damping({"paper": d}, f_v_Hz=[5.0, 50.0, 500.0])
    assert len(h.lines) == 2 and h.lines[0].get_xdata().size == 3
    h = plot_position_transmissibility(axis("x"))
    assert len(h.lines) == 5
    h = plot_position_poles(d)
    assert len(h.lines) == 4 and h.lines[0].get_xdata().size == 2
    h = plot_setpoint_response(d)
    assert len(h.lines) == 3
    runs = {f"share {k:g}": r for k, r in slow_moves.items()}
    h = plot_slow_move(runs, predicted={"share 0": np.zeros_like(slow_moves[0.0].time)})
    assert len(h.lines) == 9
    h = plot_limit_cycle({"1.5": holds[(1.5, 1)]}, {"1.5": limit_cycle_prediction(d, 1.5)})
    assert len(h.lines) == 3
    h = plot_block_diagram()
    assert len(h.texts) > 15
    h = plot_circle(circles)
    assert len(h.lines) == 5
    h = plot_position_loop(1.0, 1.0, 0.2)
    assert len(h.axes) == 2
    h = plot_compensation_near_zero(axis("x").friction, 0.5, 0.25)
    assert len(h.lines) == 4
    ramp, dead = h.lines[2], h.lines[3]
    v = ramp.get_xdata()
    inside = np.abs(v) < 0.25
    np.testing.assert_allclose(np.asarray(dead.get_ydata())[inside], 0.0)       # nothing in the dead band
    assert np.all(np.sign(np.asarray(ramp.get_ydata())[inside]) == np.sign(v[inside]))   # the ramp is odd
    with pytest.raises(ValueError, match="axis's own friction"):
        plot_compensation_near_zero(symmetric_friction(0.05, 1e-3))
    plt.close("all")


def test_simulate_without_friction_follows_the_linear_design():
    # a viscous friction only, compensated by the design's linear term: a circle is followed within 0.2 mm
    p = axis("x")
    viscous = symmetric_friction(0.0, p.c_Nms)
    run = simulate("x", 6.0, x_ref=circle_reference(CIRCLE_RADIUS_M, CIRCLE_PERIOD_S, "x"), share=None, friction=viscous, seed=0)
    assert error_stats(run, 3.0)["rms_mm"] < 0.2
    assert np.ptp(run.x) > 0.1                                  # it did travel the circle's 150 mm
