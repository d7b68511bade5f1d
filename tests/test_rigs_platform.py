"""The platform's parameter set (rigtools.rigs.platform): the paper's limits as read, the axes."""
import math

import pytest

from rigtools.rigs.platform import AXES, LIMITS, axis, balance, parameter_table

TAU = 2 * math.pi


def test_reflected_inertias_and_effective_mass():
    p = axis("x")
    r = 0.020 / TAU
    assert p.r_m_per_rad == pytest.approx(3.183e-3, rel=1e-4)
    assert p.J_star_kgm2 == pytest.approx(p.J_screw_kgm2 + 7.5 * r * r, rel=1e-12)
    assert p.effective_mass_kg == pytest.approx(7.5 + (p.J_screw_kgm2 + p.J_motor_kgm2) / r**2, rel=1e-12)
    assert p.torque_max_Nm == pytest.approx(500.0 * r, rel=1e-12)
    # 500 N must give the paper's 45 m/s^2: an effective mass below 500 / 45 = 11.1 kg
    assert 500.0 / 45.0 == pytest.approx(11.11, abs=0.01)
    assert p.effective_mass_kg < 500.0 / 45.0


@pytest.mark.parametrize("name, a_min", [("x", 45.0), ("y", 45.0), ("z", 50.0)])
def test_every_axis_reaches_the_papers_acceleration(name, a_min):
    p = axis(name)
    assert p.acceleration_max_m_per_s2 == pytest.approx(p.force_max_N / p.effective_mass_kg)
    assert a_min <= p.acceleration_max_m_per_s2 < 1.2 * a_min


def test_limits_as_printed_and_as_read():
    assert LIMITS["maximum force, vertical"] == ("600 kN", "600 N")
    assert LIMITS["upper base"] == ("4 m x 4 m", "0.4 m x 0.4 m")
    assert axis("z").force_max_N == 600.0 and axis("x").force_max_N == 500.0
    rows = {row[0]: row[1:] for row in parameter_table()}
    assert rows["belt frequency [Hz]"] == ("48", "45", "52")
    assert rows["stroke [mm]"] == ("200", "200", "200")


def test_unknown_axis_is_refused():
    with pytest.raises(ValueError, match="unknown axis 'w'"):
        axis("w")


def test_the_balance_is_the_books_cylinders_on_z():
    b = balance()
    assert b.mass_kg == axis("z").moving_mass_kg
    assert b.area_m2 == pytest.approx(2 * math.pi * 0.032 ** 2 / 4, rel=1e-12)
    assert b.stiffness_N_per_m() == pytest.approx(axis("z").balance_stiffness_N_per_m, rel=1e-12)
    with pytest.raises(ValueError, match="no pneumatic balance"):
        balance("x")


def test_parameter_table_prints_every_axis():
    rows = dict((r[0], r[1:]) for r in parameter_table())
    assert rows["effective mass [kg]"] == tuple(f"{AXES[a].effective_mass_kg:.2f}" for a in "xyz")
    assert rows["stroke [mm]"] == ("200", "200", "200")
