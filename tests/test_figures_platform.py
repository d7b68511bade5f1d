"""The figures of the chapter on the axis model (rigtools.figures.platform) draw what they document."""
import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rigtools.figures import platform as figures  # noqa: E402
from rigtools.physics import axis as am  # noqa: E402
from rigtools.rigs.platform import AXES, axis, balance  # noqa: E402

NAMES = ("x", "y", "z")


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def response(system, output, input, f_Hz):
    return figures.frequency_response(system, output, input, f_Hz)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.mark.parametrize("name", NAMES)
def test_transmissibility_limits(name):
    p = axis(name)
    lim = figures.transmissibility_limits(p)
    j_rot = p.J_screw_kgm2 + p.J_motor_star_kgm2
    assert lim["rigid"] == pytest.approx(j_rot / p.J_total_kgm2, rel=1e-12)
    assert lim["high"] == pytest.approx(p.J_screw_kgm2 / p.J_star_kgm2, rel=1e-12)
    two, rigid = am.base_excited_plant(p), am.rigid_plant(p)
    assert abs(response(two, "a_top", "a_b", np.array([1e-5]))[0]) == pytest.approx(1.0, rel=1e-6)
    assert abs(response(two, "a_top", "a_b", np.array([1e5]))[0]) == pytest.approx(lim["high"], rel=1e-4)
    assert abs(response(rigid, "a_top", "a_b", np.array([1e5]))[0]) == pytest.approx(lim["rigid"], rel=1e-4)
    # the rigid axis exactly: (J_rot s^2 + c s + k_pn r^2) / (J_tot s^2 + c s + k_pn r^2)
    f = np.geomspace(0.05, 100.0, 30)
    s = 2j * np.pi * f
    kr2 = p.balance_stiffness_N_per_m * p.r_m_per_rad**2
    closed = (j_rot * s * s + p.c_Nms * s + kr2) / (p.J_total_kgm2 * s * s + p.c_Nms * s + kr2)
    np.testing.assert_allclose(response(rigid, "a_top", "a_b", f), closed, rtol=1e-9)
    # well below the belt mode the two-inertia axis follows the rigid one
    mid = np.array([2.0, 5.0, 10.0])
    np.testing.assert_allclose(np.abs(response(two, "a_top", "a_b", mid)),
                               np.abs(response(rigid, "a_top", "a_b", mid)), rtol=0.03)


def test_bode_figure_draws_the_models_it_names():
    p = axis("x")
    h = figures.plot_axis_bode(p)
    assert len(h.axes) == 4 and len(h.lines) == 10
    f, db = h.lines[1].get_data()                      # rigid a_top / T_m, magnitude
    assert db[-1] == pytest.approx(20 * math.log10(1 / (p.effective_mass_kg * p.r_m_per_rad)), abs=0.01)
    f, db = h.lines[0].get_data()                      # the belt mode is the peak of a_top / T_m
    assert f[np.argmax(db)] == pytest.approx(p.belt_frequency_Hz, rel=0.01)
    f, db = h.lines[3].get_data()                      # the encoder's anti-resonance
    band = (f > 5) & (f < 40)
    assert f[band][np.argmin(db[band])] == pytest.approx(am.belt_modes(p)["locked_motor_Hz"], rel=0.01)


def test_transmissibility_figure_plateaus():
    p = axis("y")
    h = figures.plot_open_loop_transmissibility(p)
    lim = figures.transmissibility_limits(p)
    assert h.lines[2].get_ydata()[0] == pytest.approx(20 * math.log10(lim["rigid"]))
    assert h.lines[3].get_ydata()[0] == pytest.approx(20 * math.log10(lim["high"]))
    f, db = h.lines[0].get_data()
    rigid = am.rigid_plant(p)
    assert db[0] == pytest.approx(20 * math.log10(abs(response(rigid, "a_top", "a_b", f[:1])[0])), abs=1e-3)
    assert abs(db[0]) < 0.02


def test_pneumatic_figure_and_mode_figure():
    b = balance()
    h = figures.plot_pneumatic_balance(b)
    x_mm, force = h.lines[2].get_data()
    np.testing.assert_allclose(force, -400.0 * x_mm / 1e3, rtol=1e-12)
    h = figures.plot_mode_shapes("x")
    assert len(h.lines) == 3
    node = h.texts[0].xy[0]
    phi = -axis("x").J_motor_star_kgm2 / axis("x").J_star_kgm2
    assert node == pytest.approx(phi / (phi - 1.0), rel=1e-9)


def test_with_belt_stiffness_keeps_the_stiffness():
    p = axis("x")
    q = figures.with_belt_stiffness(p, 2.0, moving_mass_kg=15.0)
    assert q.k_belt_Nm_per_rad == pytest.approx(2.0, rel=1e-12)
    assert q.moving_mass_kg == 15.0
    same = figures.with_belt_stiffness(p, p.k_belt_Nm_per_rad)
    assert same.belt_frequency_Hz == pytest.approx(p.belt_frequency_Hz, rel=1e-12)
    heavier = figures.with_belt_stiffness(p, p.k_belt_Nm_per_rad, 2 * p.moving_mass_kg)
    assert heavier.belt_frequency_Hz < p.belt_frequency_Hz
    with pytest.raises(ValueError, match="must be positive"):
        figures.with_belt_stiffness(p, -1.0)


def test_held_out_force_of_an_axis_dynamics_diagnosis():
    from rigtools.diagnosis import diagnose
    from pathlib import Path
    result = diagnose(str(Path(__file__).resolve().parents[1] / "data/platform/axis_z_balance.csv"))
    h = figures.plot_held_out_force(result, window_s=None)
    assert len(h.lines) == 3 and h.ax.get_ylabel() == "force [N]"
    assert "spring" in h.lines[2].get_label()
    np.testing.assert_array_equal(h.lines[0].get_ydata(), result.nominal_validation.y)
