"""The stroke set-point rules: each inverts its own model exactly; the extended rule fixes what
the approximate one gets wrong on a rig with the actuator off the rocker line."""
import numpy as np
import pytest

from rigtools.design.stroke import (OPERATING_OMEGA_RAD_S, OPERATING_X_MM, acceleration_error,
                                    effective_position_first_order, setpoint_approximate, setpoint_errors,
                                    setpoint_extended)
from rigtools.physics.accelerometer import sensor_gain
from rigtools.physics.linkage import displacement_amplitude, fundamental_amplitude
from rigtools.records import make_record
from rigtools.rigs.shaker import TABLE_6_1

AX, H, B = -0.1, 17.0, 47.0


def _extended_rig(x, w):
    """The extended model's reading: omega^2 A(x + b - 45) / (1 - ax) times the sensor response."""
    geo = TABLE_6_1.with_(h=H, b=B)
    return 1e-3 * np.asarray(w) ** 2 * fundamental_amplitude(np.asarray(x) + B - 45.0, geo) / (1 - AX) * sensor_gain(w)


def test_approximate_rule_inverts_5_49():
    x = np.array([10.0, 50.0, 90.0])
    w = np.array([40.0, 90.0, 140.0])
    a = (x - 2.0) * 9.0 / 207.0 * 1e-3 * w**2 / (1 - 0.03)
    np.testing.assert_allclose(setpoint_approximate(a, w, 0.03, 2.0), x, rtol=1e-13)


def test_extended_rule_inverts_the_mounted_linkage():
    x = np.array([[12.0, 40.0], [70.0, 100.0]])
    w = np.array([[50.0, 80.0], [110.0, 140.0]])
    got = setpoint_extended(_extended_rig(x, w), w, AX, H, B)
    np.testing.assert_allclose(got, x, rtol=0, atol=1e-7)
    with pytest.raises(ValueError, match="outside the stroke"):
        setpoint_extended(1e3, 100.0, AX, H, B)


def test_acceleration_error_is_zero_for_the_exact_rule_and_not_for_the_approximate():
    exact = acceleration_error(_extended_rig, lambda a, w: setpoint_extended(a, w, AX, H, B), [20.0, 80.0],
                               [60.0, 120.0])
    assert exact.shape == (2, 2) and np.max(np.abs(exact)) < 1e-6
    approx = acceleration_error(_extended_rig, lambda a, w: setpoint_approximate(a, w, AX, 0.0), [20.0, 80.0],
                                [60.0, 120.0])
    assert np.max(np.abs(approx)) > 1.0  # per cent: the offset h matters at small x


def test_first_order_effective_position_tracks_the_exact_fundamental():
    # for a small offset the exact fundamental is (r_d / r_A) x_eff to first order in h
    g = TABLE_6_1.with_(h=2.0)
    x = np.array([20.0, 50.0, 90.0])
    exact = fundamental_amplitude(x, g, n_samples=128) / displacement_amplitude(1.0, g)
    first = effective_position_first_order(x, g)
    in_line = fundamental_amplitude(x, g.in_line, n_samples=128) / displacement_amplitude(1.0, g)
    # the correction is right to within a tenth of its own size
    np.testing.assert_array_less(np.abs(exact - first), 0.1 * np.abs(first - x) + np.abs(in_line - x))


def test_setpoint_errors_compare_the_two_rules_on_a_record():
    xx, ww = np.meshgrid(np.linspace(8.0, 100.0, 12), np.array([50.0, 80.0, 110.0]), indexing="ij")
    xx, ww = xx.ravel(), ww.ravel()
    record = make_record("shaker-stroke", {"x [mm]": xx, "omega [rad/s]": ww, "a [m/s^2]": _extended_rig(xx, ww)})
    out = setpoint_errors(record, _extended_rig, {"ax": AX, "h_mm": H, "b_mm": B},
                          x_mm=[20.0, 60.0], omega_rad_s=[60.0, 100.0])
    assert np.max(np.abs(out["extended"])) < 1e-6
    assert np.max(np.abs(out["approximate"])) > np.max(np.abs(out["extended"]))
    assert set(out["approximate_parameters"]) == {"ax", "bx_mm"}
    with pytest.raises(ValueError, match="no mounting offset"):
        setpoint_errors(record, _extended_rig, {"ax": AX, "bx_mm": 1.0})
    assert OPERATING_X_MM[0] == 10.0 and OPERATING_OMEGA_RAD_S[-1] == 150.0
