"""The virtual friction rig (rigtools.virtual_rig.platform_friction): it holds its speeds and measures its law."""
import math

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

from rigtools.identification.friction import breakaway_torque
from rigtools.virtual_rig.platform_friction import (FRICTION_CLEAN_RIG, FRICTION_OFFSET_RIG, FRICTION_X_RIG,
                                                    FrictionTestRig, Misalignment)


def _quiet(**changes):
    return FrictionTestRig(misalignment=Misalignment(gain=0.0), run_to_run=0.0, torque_noise_Nm=0.0,
                           cogging_Nm=0.0, ripple_fraction=0.0, **changes)


def test_rig_holds_the_speed_and_measures_the_law_away_from_stick_slip():
    rig = _quiet(seed=3)
    speeds = np.array([-120.0, -40.0, -10.0, -0.7, 0.7, 10.0, 40.0, 120.0])
    runs = rig.constant_velocity_runs(speeds)
    np.testing.assert_allclose(runs.v, speeds, rtol=2e-3)
    np.testing.assert_allclose(runs.T, friction_torque(runs.v, rig.friction_law), atol=1e-3)
    assert not runs.stick_slip.any()
    # the windows are centred on the middle of the stroke and inside it
    np.testing.assert_allclose(runs.window_m.sum(axis=1), 0.0, atol=1e-12)
    assert np.all(np.abs(runs.window_m) <= axis("x").stroke_m)


def test_rig_screw_oscillates_where_the_hump_falls_fastest():
    # the falling Stribeck slope, up to 2 (Ts - Tc) / (vs sqrt(2 e)) = 8.6e-3 N m s near
    # vs / sqrt(2), outweighs the viscous and belt damping (1.7e-3 N m s): the screw swings on the
    # belt while the motor holds its speed
    runs = _quiet(seed=3).constant_velocity_runs([0.7, 2.2, 2.8, 12.0])
    assert np.all(runs.screw_speed_spread[1:3] > 0.3)
    assert np.all(runs.screw_speed_spread[[0, 3]] < 0.02)


def test_rig_misalignment_raises_the_friction_with_the_window():
    rig = _quiet(seed=3).with_(misalignment=Misalignment(aligned_at_m=0.0, gain=0.1))
    runs = rig.constant_velocity_runs([0.7, 60.0])
    ratio = runs.T / friction_torque(runs.v, rig.friction_law)
    half = runs.window_m[:, 1]
    # factor 1 + gain |x| / stroke averaged over a window centred on x = 0: 1 + gain half / (2 stroke)
    np.testing.assert_allclose(ratio, 1 + 0.1 * half / (2 * 0.1), atol=2e-3)
    assert ratio[1] > ratio[0] + 0.01


def test_rig_offset_and_refusals():
    runs = _quiet(seed=1, torque_offset_Nm=0.01, friction=symmetric_friction(0.05, 1e-3)).constant_velocity_runs(
        [-50.0, 50.0])
    assert runs.T.sum() == pytest.approx(0.02, abs=1e-3)
    with pytest.raises(ValueError, match="too fast for the stroke"):
        _quiet().constant_velocity_runs([400.0])
    with pytest.raises(ValueError, match="non-zero"):
        _quiet().constant_velocity_runs([0.0, 1.0])
    with pytest.raises(ValueError, match="within"):
        _quiet().breakaway_runs([0.2])


def test_rig_breakaway_runs_find_the_static_level_after_the_belt_winds_up():
    rig = _quiet(seed=5)
    runs = rig.breakaway_runs([-0.05, 0.05], ramp_Nm_per_s=0.2)
    assert [r.direction for r in runs] == [1, -1, 1, -1]
    for run in runs:
        b = breakaway_torque(run.time_s, run.torque_Nm, run.motor_angle_rad)
        assert b.direction == run.direction
        # a Gaussian hump is flat at rest, so motion is seen a little late: within 5 %
        assert abs(b.torque_Nm) == pytest.approx(run.static_Nm, rel=0.05)
        assert abs(b.torque_Nm) >= run.static_Nm
        # before it moves the screw holds and the motor turns by the belt's twist, T / k_belt
        twist = abs(run.motor_angle_rad[b.index] - run.motor_angle_rad[0])
        assert twist == pytest.approx(abs(b.torque_Nm) / axis("x").k_belt_Nm_per_rad, rel=0.2)


def test_rig_records_are_axis_friction_records_and_deterministic():
    a = FRICTION_X_RIG.constant_velocity_test([-20.0, -5.0, -1.0, 1.0, 5.0, 20.0, 60.0, 100.0])
    b = FRICTION_X_RIG.constant_velocity_test([-20.0, -5.0, -1.0, 1.0, 5.0, 20.0, 60.0, 100.0])
    assert a.experiment == "axis-friction" and a == b
    assert np.all(np.diff(a["v"]) > 0)
