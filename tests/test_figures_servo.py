"""The servo chapter's figures draw what they say."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rigtools.figures.servo import plot_servo_fit, plot_servo_record, plot_setpoint_runs, plot_static_velocity  # noqa: E402
from rigtools.rigs.servo import SERVO_NOMINAL  # noqa: E402

DT = 0.01


def steps(n, seed, levels=(-2.0, -1.0, 0.0, 1.0, 2.0), hold=50):
    rng = np.random.default_rng(seed)
    return np.repeat(rng.choice(levels, n // hold + 1), hold)[:n].astype(float)


def test_figures_draw_what_they_say():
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
