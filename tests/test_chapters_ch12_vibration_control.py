"""Chapter 12's runs (rigtools.chapters.ch12_vibration_control): the quiet axis against the design model."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from rigtools.chapters.ch12_vibration_control import dwell, isolation, quiet_hardware
from rigtools.design.vibration import isolation_ratio, paper_design
from rigtools.rigs.platform import axis

TAU = 2 * math.pi


def test_quiet_hardware_keeps_the_viscous_friction_only():
    hw = quiet_hardware("y")
    f = hw.friction_law
    assert (f.Tc_pos_Nm, f.Ts_pos_Nm, f.Tc_neg_Nm, f.Ts_neg_Nm) == (0, 0, 0, 0)
    assert f.c_pos_Nms == f.c_neg_Nms == axis("y").c_Nms
    assert hw.torque_noise_Nm == 0 and hw.sensors.accel_noise_m_per_s2 == 0


def test_isolation_of_a_planted_ratio():
    t = np.arange(6000) * 1e-3
    run = SimpleNamespace(time=t, base=4 * np.sin(TAU * 5 * t), top=0.5 * np.cos(TAU * 5 * t) + 0.1)
    assert isolation(run, 5.0) == pytest.approx(8.0, rel=1e-9)


def test_a_quiet_axis_isolates_as_the_design_model_with_its_latency():
    d = paper_design("y")
    run = dwell(quiet_hardware("y"), d, None, 5.0, duration_s=5.0)
    assert isolation(run, 5.0) == pytest.approx(isolation_ratio(d, 5.0, delay_s=1.5e-3)[0], rel=0.05)
