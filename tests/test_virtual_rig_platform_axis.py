"""The virtual platform axis (rigtools.virtual_rig.platform_axis): its friction is the package's law, its stick
rule holds a screw the drive cannot break away, and a position-controlled rigid axis follows its set-point."""
import math

import numpy as np
import pytest

from rigtools.physics.friction import friction_torque
from rigtools.rigs.platform import axis
from rigtools.virtual_rig.platform_axis import (CLEAN_AXIS, X_AXIS, AxisHardware, PositionController, VirtualAxis,
                                                _Mechanics, friction_from_forces, multisine_reference)


def test_the_mechanics_friction_is_the_packages_law():
    mech = _Mechanics(X_AXIS)
    f = X_AXIS.friction_law
    for w in (-40.0, -3.0, -0.2, 0.1, 2.5, 90.0):
        assert mech.friction(w) == pytest.approx(float(friction_torque(w, f)), rel=1e-12)


def test_a_screw_at_rest_stays_below_the_static_level_and_breaks_away_above():
    hw = AxisHardware(axis("x"), rigid=True)
    f = hw.friction_law
    mech = _Mechanics(hw)
    assert not mech.advance(0.9 * f.Ts_pos_Nm, 200, 1e-5, 1.0)      # the torque never reaches the static level
    assert mech.ws == 0.0
    assert mech.advance(1.2 * f.Ts_pos_Nm, 200, 1e-5, 1.0)
    assert mech.ws > 0


def test_friction_from_forces_is_the_force_over_the_lead():
    p = axis("x")
    f = friction_from_forces(p, 15.0, 30.0, 133.0, 0.0127)
    r = p.r_m_per_rad
    assert f.Tc_pos_Nm == pytest.approx(15.0 * r) and f.Ts_neg_Nm == pytest.approx(30.0 * r)
    assert f.c_pos_Nms == pytest.approx(133.0 * r * r) and f.vs_rad_per_s == pytest.approx(0.0127 / r)


def test_a_clean_axis_follows_a_slow_multisine():
    run = VirtualAxis(CLEAN_AXIS, seed=1).run(multisine_reference([0.3, 0.7], 0.02, seed=1), 4.0,
                                              PositionController.design(CLEAN_AXIS.parameters.effective_mass_kg))
    m = run.time >= 1.0
    err = np.sqrt(np.mean((run.position - run.reference)[m] ** 2))
    assert err < 0.01 * np.std(run.reference[m])
