"""The servo-controller chapter's figures: what they draw, against the designs' own numbers."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rigtools.design.discrete import DifferenceEquations, discretise_design  # noqa: E402
from rigtools.design.sensitivity import loop_margins  # noqa: E402
from rigtools.design.servo_loop import setpoint_steps, simulate_servo_loop  # noqa: E402
from rigtools.design.state_feedback import bisector_poles, design_observer_state_feedback  # noqa: E402
from rigtools.figures.control import (plot_loop_bode, plot_model_residual, plot_pole_map,  # noqa: E402
                                      plot_sensitivities, plot_servo_design, plot_step_responses)
from rigtools.rigs.servo import DAQ_RATE_HZ, SERVO_NOMINAL, U_MAX_V  # noqa: E402


@pytest.fixture(scope="module")
def design():
    return design_observer_state_feedback(SERVO_NOMINAL.state_space(), bisector_poles(15.0),
                                          3 * bisector_poles(15.0))


def test_pole_map_draws_the_three_sets(design):
    h = plot_pole_map(design)
    plant, ctrl, obs = (np.asarray(line.get_xdata()) + 1j * np.asarray(line.get_ydata()) for line in h.lines[:3])
    np.testing.assert_allclose(np.sort(plant.real), [-1 / 0.07, 0.0], atol=1e-12)
    np.testing.assert_allclose(np.abs(ctrl), 15.0, rtol=1e-12)
    np.testing.assert_allclose(np.abs(obs), 45.0, rtol=1e-12)
    with pytest.raises(ValueError, match="continuous design"):
        plot_pole_map(discretise_design(design, 1 / DAQ_RATE_HZ))
    plt.close("all")


def test_bode_and_sensitivities_show_the_margins(design):
    h = plot_loop_bode({"continuous": design})
    m = loop_margins(design)
    assert h.texts[0].get_text() == f"PM {m.phase_margin_deg:.0f}°" == "PM 61°"
    h = plot_sensitivities({"continuous": design})
    s_db, t_db = h.lines[0].get_ydata(), h.lines[1].get_ydata()
    # S + T = 1: where |T| = 1 (0 dB) at low frequency |S| is small, and |S| peaks at Ms
    assert np.max(s_db) == pytest.approx(20 * np.log10(m.Ms), abs=0.05)
    assert t_db[0] == pytest.approx(0.0, abs=1e-3)
    plt.close("all")


def test_step_responses_and_the_design_figure(design):
    controller = DifferenceEquations(discretise_design(design, 1 / DAQ_RATE_HZ))
    t, r = setpoint_steps(1.5, [(0.0, 20.0), (0.1, 60.0)])
    run = simulate_servo_loop(controller, r, SERVO_NOMINAL)
    h = plot_step_responses({"sampled": run, "by hand": (t, run.position_mm, run.output_V)})
    np.testing.assert_array_equal(h.lines[0].get_ydata(), run.position_mm)
    assert len(h.lines) == 4
    h = plot_servo_design(15.0, 45.0, 3.0)
    assert len(h.axes) == 3 and max(np.abs(h.lines[3].get_ydata())) == U_MAX_V  # the limited voltage
    assert h.axes[2].get_title().startswith("PM ")
    plt.close("all")


def test_model_residual_draws_the_difference():
    t = np.arange(100) * 0.01
    y, yhat = np.sin(t), np.sin(t) - 0.1
    h = plot_model_residual(t, y, yhat, np.ones(100), dead_zone_V=0.6)
    np.testing.assert_allclose(h.lines[2].get_ydata(), 0.1)
    with pytest.raises(ValueError, match="1-D of one length"):
        plot_model_residual(t, y, yhat[:-1], np.ones(100))
    plt.close("all")
