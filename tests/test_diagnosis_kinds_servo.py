"""The ``servo`` kind: its declarations, refusals, planted causes and the records in data/."""
from pathlib import Path

import numpy as np
import pytest

from rigtools.diagnosis import KINDS, NotIdentifiable, diagnose
from rigtools.diagnosis.kinds.servo import Servo
from rigtools.physics.servo import ServoModel, simulate_servo
from rigtools.records import load_record, make_record
from rigtools.rigs.servo import SERVO_NOMINAL

DT = 0.01
DATA = Path(__file__).resolve().parents[1] / "data" / "servo"


def record(u, x, **meta):
    t = np.arange(len(u)) * DT
    return make_record("servo", {"time [s]": t, "u [V]": np.asarray(u, float), "x [mm]": np.asarray(x, float)},
                       sample_rate_hz="100", **meta)


def steps(n, seed, levels=(-2.0, -1.0, 0.0, 1.0, 2.0), hold=50):
    rng = np.random.default_rng(seed)
    return np.repeat(rng.choice(levels, n // hold + 1), hold)[:n].astype(float)


def test_kind_is_registered_with_the_contract_names():
    kind = KINDS["servo"]
    assert isinstance(kind, Servo) and kind.nominal_parameters == ("k_mm_per_Vs", "tau_s")
    assert {c: i.names for c, i in kind.causes.items()} == {
        "dead-zone": ("u0_V",), "velocity-saturation": ("vmax_mm_per_s",), "backlash": ("width_mm",),
        "time-delay": ("delay_s",), "asymmetric-gain": ("k_neg_ratio",)}

    # the significance test counts what the kind counted before: the play's start is a nuisance
    assert [i.extra_parameters for i in kind.causes.values()] == [1, 1, 1, 1, 1]
    assert kind.causes["backlash"].nuisance[0].name == "play_position"


def test_no_effect_comes_from_the_declared_ranges():
    kind = KINDS["servo"]
    assert kind.causes["dead-zone"].is_negligible({"u0_V": 0.004})
    assert not kind.causes["dead-zone"].is_negligible({"u0_V": 0.05})
    assert kind.causes["asymmetric-gain"].is_negligible({"k_neg_ratio": 1.004})
    assert not kind.causes["time-delay"].is_negligible({"delay_s": 0.002})


def test_the_nominal_model_is_the_chapters_simulation():
    # the kind's nominal fit of a noise-free record of (5.37) returns the servo that made it
    u = steps(600, 8)
    x = ServoModel(7.0, 0.09).simulate(u, DT, 30.0, 2.0)
    result = diagnose(record(u, x))
    assert result.nominal_parameters["k_mm_per_Vs"] == pytest.approx(7.0, rel=1e-6)
    assert result.nominal_parameters["tau_s"] == pytest.approx(0.09, rel=1e-6)
    np.testing.assert_allclose(result.nominal_model.predict(result.data), x, atol=1e-6)


def test_a_planted_dead_zone_is_found_with_its_evidence():
    u = steps(3000, 4, levels=(-3.0, -1.5, -0.4, 0.0, 0.4, 1.5, 3.0))
    x = simulate_servo(u, DT, 8.0, 0.07, 50.0, u0_V=0.5) + np.random.default_rng(5).normal(0, 0.02, u.size)
    result = diagnose(record(u, x))
    assert result.causes == ["dead-zone"]
    assert result.findings[0].parameters["u0_V"] == pytest.approx(0.5, rel=0.02)
    assert "the carriage is at rest" in result.findings[0].evidence
    assert "+-0.5 V" in result.findings[0].evidence


# --- the kind's refusals and the records in data/ ---------------------------------------------

def test_unexciting_records_are_refused_naming_what_cannot_be_identified():
    n = 400
    with pytest.raises(NotIdentifiable, match="constant.*tau_s"):
        diagnose(record(np.full(n, 2.0), 50.0 + 16.0 * np.arange(n) * DT))
    still = 50.0 + np.random.default_rng(0).normal(0, 0.01, n)
    with pytest.raises(NotIdentifiable, match="does not move.*k_mm_per_Vs"):
        diagnose(record(steps(n, 1, levels=(-0.3, 0.3)), still))
    with pytest.raises(NotIdentifiable, match="too short"):
        diagnose(record(steps(100, 2), np.linspace(50, 60, 100)))


def test_causes_the_record_cannot_identify_are_not_tested():
    u = np.r_[np.zeros(50), np.full(350, 1.5), np.full(300, 2.5)]  # one direction, no reversal
    x = SERVO_NOMINAL.simulate(u, DT, 10.0) + np.random.default_rng(3).normal(0, 0.02, u.size)
    result = diagnose(record(u, x))
    notes = " ".join(result.notes)
    assert "backlash not tested" in notes and "reverses 0 time(s)" in notes
    assert "asymmetric-gain not tested" in notes
    assert not result.findings


def test_data_records_are_diagnosed():
    steps_ = diagnose(load_record(DATA / "steps.csv"))
    assert steps_.causes == ["dead-zone"]
    assert steps_.findings[0].parameters["u0_V"] == pytest.approx(0.6, rel=0.02)
    assert steps_.extended_parameters["k_mm_per_Vs"] == pytest.approx(8.0, rel=0.01)
    assert steps_.extended_parameters["tau_s"] == pytest.approx(0.07, rel=0.03)
    clean = diagnose(load_record(DATA / "clean.csv"))
    assert not clean.findings and not clean.unexplained
    assert clean.nominal_parameters["k_mm_per_Vs"] == pytest.approx(8.0, rel=0.005)
    for name, cause, key, value in (("velocity_saturation", "velocity-saturation", "vmax_mm_per_s", 25.0),
                                    ("backlash", "backlash", "width_mm", 1.0),
                                    ("time_delay", "time-delay", "delay_s", 0.06),
                                    ("asymmetric_gain", "asymmetric-gain", "k_neg_ratio", 0.8),
                                    ("closed_loop", "dead-zone", "u0_V", 0.6)):
        r = diagnose(load_record(DATA / f"{name}.csv"))
        assert r.causes == [cause], (name, r.causes)
        assert r.findings[0].parameters[key] == pytest.approx(value, rel=0.1), name
        assert r.findings[0].gain_points > 0
