"""The ``shaker-stroke`` kind: its declared causes and numbers, the records it refuses, and planted
truths recovered from tables made with the physics layer (the hidden-effect tests,
tests/test_hidden_stroke.py, draw many more by independent routes)."""
import numpy as np
import pytest

from rigtools import config
from rigtools.diagnosis import NotIdentifiable, diagnose
from rigtools.diagnosis.catalogue import Cause
from rigtools.diagnosis.kinds.shaker_stroke import CAUSES, ShakerStroke
from rigtools.physics.accelerometer import lowpass_gain, sensor_gain
from rigtools.physics.linkage import displacement_amplitude, fundamental_amplitude
from rigtools.records import make_record
from rigtools.rigs.shaker import TABLE_6_1


def _grid():
    xx, ww = np.meshgrid(np.linspace(8.0, 100.0, 16), np.linspace(40.0, 140.0, 6), indexing="ij")
    xx, ww = xx.ravel(), ww.ravel()
    keep = displacement_amplitude(xx, TABLE_6_1) * 1e-3 * ww**2 < 33.0
    return xx[keep], ww[keep]


def _record(a, x, w, seed=0):
    rng = np.random.default_rng(seed)
    a = a * (1 + 5e-4 * rng.standard_normal(a.size))
    return make_record("shaker-stroke", {"x [mm]": x + 0.02 * rng.standard_normal(x.size), "omega [rad/s]": w,
                                         "a [m/s^2]": a})


def test_the_causes_are_declared():
    assert set(CAUSES) == {"mounting-offset", "accelerometer-lowpass"}
    assert all(isinstance(c, Cause) for c in CAUSES.values())
    assert CAUSES["mounting-offset"].names == ("h_mm", "b_mm")
    assert CAUSES["mounting-offset"].extra_parameters == 2
    assert CAUSES["accelerometer-lowpass"].is_negligible({"fc_Hz": np.inf})
    assert CAUSES["accelerometer-lowpass"].is_negligible({"fc_Hz": 2e4})
    assert not CAUSES["accelerometer-lowpass"].is_negligible({"fc_Hz": 40.0})
    assert config.defaults["kind.shaker-stroke.crank_samples"] == 32
    assert ShakerStroke().geometry is TABLE_6_1


def test_a_calibrated_approximate_linkage_gives_its_ax_and_bx():
    x, w = _grid()
    a = displacement_amplitude(x - 3.0, TABLE_6_1) * 1e-3 * w**2 / (1 - 0.04) * sensor_gain(w)
    result = diagnose(_record(a, x, w))
    assert result.findings == []
    assert result.nominal_parameters["ax"] == pytest.approx(0.04, abs=2e-3)
    assert result.nominal_parameters["bx_mm"] == pytest.approx(3.0, abs=0.1)


def test_a_planted_mounting_offset_is_named():
    x, w = _grid()
    geo = TABLE_6_1.with_(h=12.0, b=40.0)
    a = fundamental_amplitude(x + 40.0 - 45.0, geo, n_samples=128) * 1e-3 * w**2 * sensor_gain(w)
    result = diagnose(_record(a, x, w))
    assert result.causes == ["mounting-offset"]
    p = result.findings[0].parameters
    assert p["h_mm"] == pytest.approx(12.0, abs=1.5) and p["b_mm"] == pytest.approx(40.0, abs=2.0)
    assert "off the rocker line" in result.findings[0].evidence


def test_a_planted_lowpass_is_named():
    x, w = _grid()
    a = displacement_amplitude(x, TABLE_6_1.in_line) * 1e-3 * w**2 * sensor_gain(w) * lowpass_gain(w, 30.0, 1)
    result = diagnose(_record(a, x, w))
    assert result.causes == ["accelerometer-lowpass"]
    assert result.findings[0].parameters["fc_Hz"] == pytest.approx(30.0, rel=0.05)


@pytest.mark.parametrize("column,value,words", [("omega [rad/s]", -1.0, "omega must be positive"),
                                                ("a [m/s^2]", -1.0, "cannot be negative"),
                                                ("x [mm]", 400.0, "beyond the shaker's stroke")])
def test_bad_tables_are_refused(column, value, words):
    x, w = _grid()
    cols = {"x [mm]": x.copy(), "omega [rad/s]": w.copy(), "a [m/s^2]": np.ones_like(x)}
    cols[column][0] = value
    with pytest.raises(NotIdentifiable, match=words):
        diagnose(make_record("shaker-stroke", cols))


def test_a_narrow_table_cannot_test_the_offset():
    x = np.repeat([40.0, 44.0, 48.0, 52.0], 3)
    w = np.tile([50.0, 90.0, 130.0], 4)
    a = displacement_amplitude(x, TABLE_6_1) * 1e-3 * w**2
    result = diagnose(_record(a, x, w))
    assert any(n.startswith("mounting-offset not tested") and "at least 5" in n for n in result.notes)
