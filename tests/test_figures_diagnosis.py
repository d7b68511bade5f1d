"""Diagnosis.plot(): the held-out output, both models and their residuals, from the result's own arrays."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rigtools.diagnosis import diagnose  # noqa: E402
from rigtools.figures.diagnosis import plot_diagnosis  # noqa: E402
from pathlib import Path  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="module")
def friction():
    return diagnose(DATA / "platform" / "friction_offset.csv")


def test_plot_draws_the_held_out_arrays(friction):
    h = friction.plot()
    measured, nominal, extended, r_nom, r_ext = h.lines
    order = np.argsort(friction.data["x"], kind="stable") if "x" in friction.data else slice(None)
    np.testing.assert_array_equal(measured.get_ydata(), friction.nominal_validation.y[order])
    np.testing.assert_array_equal(extended.get_ydata(), friction.extended_validation.y_hat[order])
    np.testing.assert_allclose(r_ext.get_ydata(), friction.extended_validation.error[order])
    assert "torque-offset" in extended.get_label()
    assert len(h.axes) == 2
    plt.close(h.figure)


def test_plot_into_given_axes_and_refusals(friction):
    fig, axes = plt.subplots(2, 1)
    h = plot_diagnosis(friction, axes, show_nominal=False)
    assert h.figure is fig and len(h.lines) == 3
    with pytest.raises(ValueError, match="two Axes"):
        plot_diagnosis(friction, [axes[0]])
    plt.close(fig)
