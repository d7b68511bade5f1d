"""The sampled servo loop with saturation and dead zone (thesis 6.5, 7.3): against the closed loop's forced
response, the band of rest, the compensation, the noise gain, the design step, refusals."""
import control as ct
import numpy as np
import pytest

from rigtools.design.discrete import DifferenceEquations, discretise_design, sample_plant
from rigtools.design.sensitivity import feedback_compensator, loop_margins, noise_to_control_gain, prefilter
from rigtools.design.servo_loop import (SampledController, dead_band_mm, design_step, setpoint_steps,
                                        simulate_servo_loop, step_metrics)
from rigtools.design.state_feedback import PolePlacementError, bisector_poles, design_observer_state_feedback
from rigtools.physics.servo import ServoModel
from rigtools.records import format_record, parse_record
from rigtools.rigs.servo import DAQ_RATE_HZ, SERVO_NOMINAL, U_MAX_V

T = 1.0 / DAQ_RATE_HZ
K_SERVO, TAU = SERVO_NOMINAL.k_mm_per_Vs, SERVO_NOMINAL.tau_s
U0 = 0.6  # the chapter's dead zone, V


def _design(w=15.0, factor=3.0):
    return design_observer_state_feedback(SERVO_NOMINAL.state_space(), bisector_poles(w),
                                          factor * bisector_poles(w))


@pytest.fixture(scope="module")
def controller():
    return DifferenceEquations(discretise_design(_design(), T))


def _sorted(p):
    p = np.asarray(p, dtype=complex)
    return p[np.lexsort((p.imag, p.real))]


def test_linear_loop_equals_forced_response_of_the_closed_loop(controller):
    t, r = setpoint_steps(2.0, [(0.0, 20.0), (0.1, 60.0), (1.0, 45.0)])
    sim = simulate_servo_loop(controller, r, SERVO_NOMINAL, u_max_V=None)
    closed = ct.forced_response(controller.design.closed_loop(), t, r, initial_state=[20.0, 0.0, 20.0, 0.0])
    np.testing.assert_allclose(sim.position_mm, closed.outputs[0], atol=1e-9)
    np.testing.assert_allclose(sim.command_V, closed.outputs[1], atol=1e-9)
    # The same through the two-degree-of-freedom form built by python-control: F_r G / (1 + G F_y).
    design = controller.design
    plant = sample_plant(SERVO_NOMINAL.state_space(), T)
    two_dof = ct.series(prefilter(design), ct.feedback(plant, feedback_compensator(design)))
    deviation = ct.forced_response(two_dof, t, r - 20.0)
    np.testing.assert_allclose(sim.position_mm - 20.0, deviation.outputs, atol=1e-9)


def test_small_steps_never_saturate_and_large_ones_are_limited(controller):
    t, r = setpoint_steps(1.0, [(0.0, 50.0), (0.1, 52.0)])  # l1 * 2 mm = 3.8 V
    linear = simulate_servo_loop(controller, r, SERVO_NOMINAL, u_max_V=None)
    limited = simulate_servo_loop(controller, r, SERVO_NOMINAL)
    np.testing.assert_array_equal(linear.position_mm, limited.position_mm)
    t, r = setpoint_steps(2.0, [(0.0, 20.0), (0.1, 60.0)])
    limited = simulate_servo_loop(controller, r, SERVO_NOMINAL)
    assert np.max(np.abs(limited.output_V)) == U_MAX_V
    assert np.max(limited.command_V) > 5 * U_MAX_V  # the linear law asks for ~76 V
    # The carriage then moves at k * 10 V = 80 mm/s at most, and the observer, fed the applied
    # voltage, brings it in without windup: the overshoot stays below the linear design's.
    assert np.max(limited.velocity_mm_per_s) <= K_SERVO * U_MAX_V + 1e-9
    linear = simulate_servo_loop(controller, r, SERVO_NOMINAL, u_max_V=None)
    assert (step_metrics(t, limited.position_mm, 20.0, 60.0, 0.1)["overshoot_percent"]
            < step_metrics(t, linear.position_mm, 20.0, 60.0, 0.1)["overshoot_percent"])


def test_step_metrics_of_the_bisector_design():
    # An all-pole closed loop with damping 1/sqrt(2): overshoot exp(-pi) = 4.32 %.
    t = np.linspace(0.0, 1.5, 15001)
    y = ct.step_response(_design().reference_response(), t).outputs
    m = step_metrics(t, 20.0 + 40.0 * y, 20.0, 60.0)
    assert m["overshoot_percent"] == pytest.approx(100 * np.exp(-np.pi), abs=1e-3)


def test_dead_band_stops_the_carriage_where_the_closed_form_says(controller):
    band = dead_band_mm(controller, U0)
    fy1 = float(np.real(feedback_compensator(controller.design)(1.0)))
    assert band == pytest.approx(U0 / fy1, rel=1e-12)
    l1 = float(controller.design.L[0, 0])
    assert band > U0 / l1  # the observer widens the band of rest beyond u0 / l1
    # From rest the first voltage of a step is L_r dr = l1 dr: below u0 nothing moves at all.
    for fraction, moves in ((0.99, False), (1.01, True)):
        t, r = setpoint_steps(1.0, [(0.0, 30.0), (0.1, 30.0 + fraction * U0 / l1)])
        sim = simulate_servo_loop(controller, r, SERVO_NOMINAL, dead_zone_V=U0)
        assert bool(np.ptp(sim.position_mm) > 0) is moves
        # Once it stops, it stops within the band of rest.
        assert abs(sim.final_error_mm(0.1)) <= band


def test_dead_zone_error_and_its_compensation(controller):
    band = dead_band_mm(controller, U0)
    rng = np.random.default_rng(11)
    for target in 30.0 + rng.uniform(-25.0, 25.0, 6):
        t, r = setpoint_steps(3.0, [(0.0, 30.0), (0.1, target)])
        plain = simulate_servo_loop(controller, r, SERVO_NOMINAL, dead_zone_V=U0)
        assert abs(plain.final_error_mm()) <= band + 1e-9
        exact = simulate_servo_loop(controller, r, SERVO_NOMINAL, dead_zone_V=U0, compensation_V=U0)
        assert abs(exact.final_error_mm()) < 1e-4  # the stated number: below 0.1 um
        under = simulate_servo_loop(controller, r, SERVO_NOMINAL, dead_zone_V=U0, compensation_V=0.8 * U0)
        assert abs(under.final_error_mm()) <= 0.2 * band + 1e-9
    # Without compensation the error is a sizeable part of the band, not zero.
    t, r = setpoint_steps(3.0, [(0.0, 20.0), (0.1, 60.0)])
    plain = simulate_servo_loop(controller, r, SERVO_NOMINAL, dead_zone_V=U0)
    assert 0.5 * band < abs(plain.final_error_mm()) <= band
    # Over-compensation turns the dead zone into a relay: a limit cycle that never settles.
    over = simulate_servo_loop(controller, r, SERVO_NOMINAL, dead_zone_V=U0, compensation_V=1.2 * U0)
    assert np.ptp(over.position_mm[t > 2.0]) > 0.01


def test_measurement_noise_reaches_the_voltage_as_the_h2_norm_says():
    sigma = 0.02
    for factor in (2.0, 5.0):
        c = DifferenceEquations(discretise_design(_design(factor=factor), T))
        sim = simulate_servo_loop(c, np.full(20000, 50.0), SERVO_NOMINAL, u_max_V=None,
                                  noise_std_mm=sigma, seed=5)
        gain = noise_to_control_gain(c.design)
        assert np.std(sim.command_V[500:]) == pytest.approx(sigma * gain, rel=0.03)
    # A faster observer amplifies the noise more (Glad and Ljung's warning, thesis 4.5.3).
    gains = [noise_to_control_gain(discretise_design(_design(factor=f), T)) for f in (2.0, 3.0, 5.0)]
    assert gains[0] < gains[1] < gains[2]


def test_record_of_the_loop_round_trips(controller):
    t, r = setpoint_steps(1.0, [(0.0, 20.0), (0.2, 30.0)])
    sim = simulate_servo_loop(controller, r, SERVO_NOMINAL, dead_zone_V=U0, noise_std_mm=0.02, seed=2)
    record = sim.to_record(title="closed-loop step", source="test")
    again = parse_record(format_record(record), "<test>")
    np.testing.assert_array_equal(again["x"], sim.measured_mm)
    np.testing.assert_array_equal(again["u"], sim.output_V)
    assert again.metadata["sample_rate_hz"] == "100"


def test_bad_requests_are_refused(controller):
    design = _design()
    with pytest.raises(PolePlacementError, match="beyond the Nyquist"):
        discretise_design(design_observer_state_feedback(SERVO_NOMINAL.state_space(), bisector_poles(40.0),
                                                         10 * bisector_poles(40.0)), T)
    with pytest.raises(ValueError, match="the design is continuous"):
        DifferenceEquations(design)
    with pytest.raises(ValueError, match="already sampled"):
        sample_plant(controller.design.plant, T)
    with pytest.raises(ValueError, match="T_s must be one positive number"):
        sample_plant(SERVO_NOMINAL.state_space(), 0.0)
    with pytest.raises(ValueError, match="non-finite"):
        simulate_servo_loop(controller, [20.0, np.nan, 20.0], SERVO_NOMINAL)
    with pytest.raises(ValueError, match="at least two samples"):
        simulate_servo_loop(controller, [20.0], SERVO_NOMINAL)
    with pytest.raises(ValueError, match="dead_zone_V must be a non-negative"):
        simulate_servo_loop(controller, [20.0, 21.0], SERVO_NOMINAL, dead_zone_V=-0.1)
    with pytest.raises(TypeError, match="ServoModel"):
        simulate_servo_loop(controller, [20.0, 21.0], SERVO_NOMINAL.state_space())
    with pytest.raises(ValueError, match="first level starts at time 0"):
        setpoint_steps(1.0, [(0.1, 20.0)])
    with pytest.raises(ValueError, match="has no size"):
        step_metrics([0.0, 1.0], [1.0, 1.0], 20.0, 20.0)


def test_a_model_error_in_the_servo_gain_keeps_the_loop_stable_and_accurate(controller):
    # The rig's servo 25 % weaker than the design model: still no static error (the servo integrates).
    t, r = setpoint_steps(3.0, [(0.0, 20.0), (0.1, 40.0)])
    weak = simulate_servo_loop(controller, r, ServoModel(0.75 * K_SERVO, TAU), u_max_V=None)
    assert abs(weak.final_error_mm()) < 1e-6


def test_design_step_is_the_chapters_widget_run():
    run = design_step(15.0, 45.0, 3.0)
    # the sampled controller poles are e^(pT) of the pair of radius 15 rad/s
    f, g = np.asarray(run.sampled.plant.A), np.asarray(run.sampled.plant.B)
    np.testing.assert_allclose(np.abs(np.log(np.linalg.eigvals(f - g @ run.sampled.L))) * DAQ_RATE_HZ,
                               [15.0, 15.0], rtol=1e-9)
    assert run.linear.reference_mm[0] == 20.0 and run.linear.reference_mm[-1] == 60.0
    assert np.max(np.abs(run.limited.output_V)) == U_MAX_V < np.max(np.abs(run.linear.output_V))
    assert run.linear.position_mm[-1] == pytest.approx(60.0, abs=1e-3)


def test_sampled_controller_clips_and_compensates(controller):
    far = SampledController(controller, lambda t: 60.0)
    assert far(0, 0.0, 20.0) == U_MAX_V
    near = SampledController(controller, lambda t: 20.1, compensation_V=U0)
    command = controller.control_signal(controller.initial_estimate(20.0), 20.1)
    assert near(0, 0.0, 20.0) == pytest.approx(command + U0, rel=1e-12)
    assert near.last_command == command
