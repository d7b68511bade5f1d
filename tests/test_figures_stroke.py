"""Figures of the stroke chapters (Agg backend, no display): they draw the diagnosis's numbers."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rigtools.diagnosis import diagnose  # noqa: E402
from rigtools.figures.stroke import (plot_acceleration_error, plot_error_map, plot_stroke_fit,  # noqa: E402
                                     plot_stroke_residuals)
from rigtools.records import make_record  # noqa: E402


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def diagnosis():
    x = np.repeat(np.linspace(10.0, 100.0, 10), 3)
    w = np.tile([50.0, 80.0, 110.0], 10)
    a = x * 9.0 / 207.0 * 1e-3 * w**2 * (1 + 1e-3 * np.random.default_rng(0).standard_normal(x.size))
    return diagnose(make_record("shaker-stroke", {"x [mm]": x, "omega [rad/s]": w, "a [m/s^2]": a}))


def test_stroke_fit_draws_the_record(diagnosis):
    h = plot_stroke_fit(diagnosis)
    np.testing.assert_array_equal(h.lines[0].get_ydata(), diagnosis.record_y)
    assert len(h.lines) == 1 + 1 + bool(diagnosis.findings)


def test_stroke_residuals_in_micrometres(diagnosis):
    h = plot_stroke_residuals(diagnosis)
    np.testing.assert_allclose(h.lines[0].get_ydata(), diagnosis.nominal_validation.error * 1e3)


def test_acceleration_error_plots_the_worst_over_speed():
    err = np.array([[1.0, -3.0], [0.5, 0.2]])
    h = plot_acceleration_error([10.0, 20.0], {"rule": err}, goal_pct=2.0)
    np.testing.assert_array_equal(h.lines[0].get_ydata(), [3.0, 0.5])
    assert len(h.lines) == 2


def test_error_map_draws_a_mesh():
    h = plot_error_map([10.0, 20.0, 30.0], [50.0, 100.0], np.ones((3, 2)), title="map")
    assert h.ax.get_title() == "map" and len(h.lines) == 1
