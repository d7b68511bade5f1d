"""The virtual platform (rigtools.virtual_rig.platform): against the linear design model and the open loop,
its base motions and references, its friction against the package's law."""
import math

import numpy as np
import pytest

from rigtools.design.vibration import isolation_ratio, paper_design
from rigtools.physics.axis import open_loop_transmissibility
from rigtools.physics.friction import Friction, friction_torque
from rigtools.rigs.platform import axis
from rigtools.virtual_rig.campaign import tone_amplitude
from rigtools.virtual_rig.platform import (PlatformHardware, Sensors, VirtualPlatformAxis, _sliding_friction,
                                           circle_reference, sine_base, sweep_base)

TAU = 2 * math.pi
NO_FRICTION = Friction(0.0, 0.0, 1.35e-3, 0.0, 0.0, 1.35e-3, 4.0)


def _quiet_hw(name, **kw):
    return PlatformHardware(axis(name), friction=NO_FRICTION, torque_noise_Nm=0.0,
                            sensors=Sensors(accel_noise_m_per_s2=0.0), **kw)


def _ratio(run, f, t0=3.0):
    m = run.time >= t0
    return tone_amplitude(run.time[m], run.base_true[m], f) / tone_amplitude(run.time[m], run.top_true[m], f)


def test_sliding_friction_is_the_packages_law_less_the_linear_part():
    f = axis("x").friction
    assert abs(_sliding_friction(1e-9, f, 0.0) - f.Ts_pos_Nm) < 1e-6
    assert abs(_sliding_friction(-1e-9, f, 0.0) + f.Ts_neg_Nm) < 1e-6
    w = 100.0
    assert abs(_sliding_friction(w, f, 0.0) - (f.Tc_pos_Nm + f.c_pos_Nms * w)) < 1e-9
    for w in (-30.0, -2.0, 0.5, 4.0, 60.0):
        assert _sliding_friction(w, f, 1.35e-3) == pytest.approx(float(friction_torque(w, f)) - 1.35e-3 * w,
                                                                 rel=1e-12)



def test_virtual_axis_drive_off_matches_the_linear_transmissibility():
    run = VirtualPlatformAxis(_quiet_hw("y"), None, seed=1).run(4.0, base=sine_base(5.0, 4.0))
    T = open_loop_transmissibility(axis("y"))
    assert abs(_ratio(run, 5.0, 2.0) * abs(T(1j * TAU * 5.0)) - 1) < 0.01



@pytest.mark.parametrize("f", [5.0, 10.0])
def test_virtual_axis_without_friction_matches_the_design_model(f):
    d = paper_design("y")
    run = VirtualPlatformAxis(_quiet_hw("y"), d, seed=1).run(5.0, base=sine_base(f, 4.0))
    lin = isolation_ratio(d, f, delay_s=1.5e-3)[0]
    assert abs(_ratio(run, f) / lin - 1) < 0.03



def test_sine_base_has_the_asked_amplitude_and_keeps_the_table_in_place():
    a = sine_base(5.0, 4.0, ramp_s=1.0)
    t = np.arange(0, 4, 1e-4)
    acc = a(t)
    assert abs(np.max(np.abs(acc[t > 2])) - 4.0) < 0.01
    # the table's speed, integrated from rest, has no mean drift
    v = np.cumsum(acc) * 1e-4
    assert abs(np.mean(v[t > 2])) < 1e-3



def test_sweep_base_amplitude():
    a = sweep_base(3.0, 10.0, 10.0, 6.0)
    t = np.arange(1.0, 10.0, 1e-4)
    assert abs(np.max(np.abs(a(t))) - 6.0) < 0.1



def test_circle_reference_is_a_circle_after_the_ramp():
    x, z = circle_reference(0.075, 8.0, "x"), circle_reference(0.075, 8.0, "z")
    t = np.linspace(2.5, 12, 500)
    assert np.allclose(np.hypot(x(t), z(t)), 0.075, atol=1e-12)
    assert abs(x(0.0)) < 1e-12 and abs(z(0.0)) < 1e-12

