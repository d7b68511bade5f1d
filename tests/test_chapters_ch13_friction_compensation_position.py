"""Chapter 13's runs of the virtual platform (rigtools.chapters.ch13_friction_compensation_position): the
compensation, its over-compensation against the describing function, the compensation's speed and the circle."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rigtools.chapters.ch13_friction_compensation_position import (error_stats, hold_reference, simulate,
                                                                   slow_move_reference)
from rigtools.design.vibration import (belt_mode_damping, friction_disturbance_error, limit_cycle_prediction,
                                       paper_design, placed_poles, position_gains, position_loop_transmissibility,
                                       quasi_static_error, speed_filter)
from rigtools.figures.position import plot_slow_move
from rigtools.physics.friction import symmetric_friction
from rigtools.rigs.platform import axis
from rigtools.virtual_rig.campaign import CIRCLE_PERIOD_S, CIRCLE_RADIUS_M, tone_amplitude, tracking_error_m
from rigtools.virtual_rig.platform import circle_reference, sine_base

TAU = 2 * math.pi


# --- the position loop ---------------------------------------------------------------------------


# --- the viscous compensation and the belt mode ---------------------------------------------------


# --- over-compensation: describing function -------------------------------------------------------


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


def test_simulate_without_friction_follows_the_linear_design():
    # a viscous friction only, compensated by the design's linear term: a circle is followed within 0.2 mm
    p = axis("x")
    viscous = symmetric_friction(0.0, p.c_Nms)
    run = simulate("x", 6.0, x_ref=circle_reference(CIRCLE_RADIUS_M, CIRCLE_PERIOD_S, "x"), share=None, friction=viscous, seed=0)
    assert error_stats(run, 3.0)["rms_mm"] < 0.2
    assert np.ptp(run.x) > 0.1                                  # it did travel the circle's 150 mm
