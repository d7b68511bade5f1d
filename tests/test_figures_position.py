"""The figures of Chapter 13 (rigtools.figures.position): each draws what it names, from the design model
or from runs handed to it (here synthetic runs: the figures only draw)."""
from __future__ import annotations

import math
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

from rigtools.design.vibration import limit_cycle_prediction, paper_design
from rigtools.figures.position import (plot_belt_damping, plot_block_diagram, plot_circle, plot_compensation_near_zero,
                                       plot_limit_cycle, plot_position_loop, plot_position_poles,
                                       plot_position_transmissibility, plot_setpoint_response, plot_slow_move,
                                       plot_speed_filter)
from rigtools.physics.friction import symmetric_friction
from rigtools.rigs.platform import axis

TAU = 2 * math.pi


def _run(phase=0.0, n=4000):
    t = np.arange(n) * 1e-3
    ref = 0.02 * np.cos(TAU * 0.125 * t + phase)
    return SimpleNamespace(time=t, x_ref=ref, x_encoder=ref + 1e-4 * np.sin(TAU * 3 * t), x=ref,
                           friction=0.05 * np.sign(np.sin(TAU * 0.125 * t)), top=np.zeros(n))


def test_figures_draw_what_they_name():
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
    runs = {f"share {k:g}": _run(k) for k in (0.0, 0.5, 1.0, 1.5)}
    h = plot_slow_move(runs, predicted={"share 0": np.zeros(4000)})
    assert len(h.lines) == 9
    h = plot_limit_cycle({"1.5": _run()}, {"1.5": limit_cycle_prediction(d, 1.5)})
    assert len(h.lines) == 3
    h = plot_block_diagram()
    assert len(h.texts) > 15
    h = plot_circle({"still": (_run(), _run(-math.pi / 2)), "5 Hz": (_run(), _run(-math.pi / 2))})
    assert len(h.lines) == 5
    # the path drawn is the encoders' travel in mm
    np.testing.assert_allclose(h.lines[1].get_xdata(), 1e3 * _run().x_encoder[_run().time >= 3.0])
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
    with pytest.raises(ValueError, match="no runs"):
        plot_slow_move({})
    with pytest.raises(TypeError):
        plot_position_poles("x")
    plt.close("all")
