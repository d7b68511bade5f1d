"""The figures of Chapter 10 (rigtools.figures.friction) draw what they document."""
import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from rigtools.physics.friction import (Friction, FrictionAlongStroke, coulomb_viscous_torque, friction_torque,
                                       stribeck_torque, symmetric_friction)
from rigtools.rigs.platform import AXES, axis

X = AXES["x"].friction
DATA = "data/platform"


def _cv_table(f, rng=None, noise=0.0, speeds=(0.5, 1, 2, 3, 4, 6, 8, 12, 20, 30, 50, 80, 120, 150)):
    s = np.array(speeds, float)
    v = np.concatenate([-s[::-1], s])
    t = friction_torque(v, f)
    if rng is not None:
        t = t + noise * rng.standard_normal(v.size)
    return v, t

from rigtools.design.compensation import compensation_torque  # noqa: E402
from rigtools.figures.friction import (plot_breakaway, plot_compensation, plot_constant_velocity,  # noqa: E402
                                       plot_stribeck_curve, plot_stribeck_explorer)
from rigtools.identification.friction import breakaway_torque, fit_stribeck, fit_viscous  # noqa: E402
from rigtools.virtual_rig.platform_friction import FrictionTestRig, Misalignment  # noqa: E402


def _quiet(**changes):
    return FrictionTestRig(misalignment=Misalignment(gain=0.0), run_to_run=0.0, torque_noise_Nm=0.0,
                           cogging_Nm=0.0, ripple_fraction=0.0, **changes)


def test_figures_draw_what_they_document():
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    v, t = _cv_table(X)
    h = plot_constant_velocity(v, t, fit_viscous(v, t))
    assert len(h.lines) == 3 and "[N m]" in h.ax.get_ylabel() and "[rad/s]" in h.ax.get_xlabel()
    fit = fit_stribeck(v, t, [X.Ts_pos_Nm] * 2 + [-X.Ts_neg_Nm] * 2, weights="equal")
    h = plot_stribeck_curve(fit=fit, measured=(v, t), breakaway_Nm=[0.1, -0.075], truth=X)
    assert len(h.lines) == 6
    np.testing.assert_allclose(h.lines[0].get_ydata(), friction_torque(h.lines[0].get_xdata(), fit.friction))
    h = plot_compensation(X)
    np.testing.assert_allclose(h.lines[2].get_ydata(), compensation_torque(h.lines[2].get_xdata(), X))
    runs = _quiet(seed=5).breakaway_runs([0.0], ramp_Nm_per_s=0.3)
    h = plot_breakaway(runs, [breakaway_torque(r.time_s, r.torque_Nm, r.motor_angle_rad) for r in runs])
    assert len(h.axes) == 2 and len(h.lines) == 4
    h = plot_stribeck_explorer()
    assert len(h.axes) == 2
    with pytest.raises(ValueError, match="friction law or a fit"):
        plot_stribeck_curve()
    plt.close("all")
