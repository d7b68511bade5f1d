"""The ``isolation`` kind: its sampled loop, base reconstruction, refusals, friction and the records in data/."""
import math
from pathlib import Path

import control as ct
import numpy as np
import pytest
from scipy import signal

from rigtools.design.vibration import digital_loop, paper_design
from rigtools.diagnosis import NotIdentifiable, catalogue, diagnose
from rigtools.diagnosis.kinds.isolation import DESIGNS, Isolation, design_for
from rigtools.physics.loop import LoopCauses, base_acceleration
from rigtools.records import make_record
from rigtools.rigs.platform import axis
from rigtools.virtual_rig.campaign import compensation_for, run_test
from rigtools.virtual_rig.platform import PlatformHardware, Sensors, VirtualPlatformAxis, sweep_base

DATA = Path(__file__).resolve().parents[1] / "data" / "platform"
TAU = 2 * math.pi
DT = 1e-3


@pytest.fixture(scope="module")
def loop():
    return digital_loop(paper_design("y"), DT)


def _fast_radius(loop, g, causes):
    """Largest |eigenvalue| among the loop's modes above 5 Hz (the slow ones are always there)."""
    lam = np.linalg.eigvals(loop.matrices(g, causes)[0])
    return float(np.max(np.abs(lam[np.abs(np.angle(lam)) > TAU * 5 * DT])))


def test_catalogue_is_the_contract():
    kind = catalogue()["isolation"]
    assert kind["nominal"] == ["loop_gain_ratio", "top_gain"]
    names = {c: [getattr(p, "name", p) for p in ps] for c, ps in kind["causes"].items()}
    assert names == {"resonance": ["f_Hz", "zeta"], "time-delay": ["delay_s"],
                     "command-saturation": [], "sensor-filter": ["fc_Hz"], "friction": ["Tc_Nm"]}
    # the declarations: the significance test counts what the kind always counted
    assert [Isolation.causes[c].extra_parameters for c in names] == [2, 1, 0, 1, 1]


def _record(duration_s=6.0, f_lo=2.0, f_hi=15.0, amplitude=4.0, top_noise=0.01, base_noise=0.01, **meta):
    """A record whose top is the kind's own nominal loop (for the refusals only)."""
    rng = np.random.default_rng(3)
    n = int(round(duration_s / DT))
    t = np.arange(n) * DT
    f = np.geomspace(f_lo, f_hi, 8) if f_hi > f_lo else np.array([f_lo])
    base = amplitude * np.sum(np.sin(TAU * np.outer(t, f) + rng.uniform(0, TAU, f.size)), axis=1) / math.sqrt(f.size)
    base *= np.clip(t / 0.5, 0, 1)
    d = paper_design("y")
    top = digital_loop(d, DT).simulate(base_acceleration(base, DT, d.conditioning), base)[0]
    top = top + top_noise * rng.standard_normal(n)
    base = base + base_noise * rng.standard_normal(n)
    meta = {"axis": "y", "design": "paper", **meta}
    meta = {k: v for k, v in meta.items() if v is not None}
    return make_record("isolation", {"time [s]": t.round(6), "base [m/s^2]": base, "top [m/s^2]": top}, **meta)


def test_a_record_of_the_design_model_gives_its_own_parameters():
    r = diagnose(_record())
    assert r.findings == [] and not r.unexplained
    assert r.nominal_parameters["loop_gain_ratio"] == pytest.approx(1.0, abs=0.02)
    assert r.nominal_parameters["top_gain"] == pytest.approx(1.0, abs=0.01)
    assert r.nominal_fit_percent > 95


@pytest.mark.parametrize("missing", ["axis", "design"])
def test_a_record_must_name_its_axis_and_design(missing):
    with pytest.raises(NotIdentifiable, match=f"missing metadata key '{missing}'"):
        diagnose(_record(**{missing: None}))


def test_unknown_axis_or_design_is_refused():
    with pytest.raises(NotIdentifiable, match="'axis: w' is not one of x, y, z"):
        diagnose(_record(axis="w"))
    with pytest.raises(NotIdentifiable, match="is not one of " + ", ".join(DESIGNS)):
        diagnose(_record(design="best"))
    with pytest.raises(ValueError, match="unknown design"):
        design_for("y", "best")


def test_short_records_are_refused():
    with pytest.raises(NotIdentifiable, match="too short to fit loop_gain_ratio and top_gain"):
        diagnose(_record(duration_s=2.0))


def test_a_base_that_does_not_move_is_refused():
    with pytest.raises(NotIdentifiable, match="does not excite the loop.*loop_gain_ratio and top_gain cannot"):
        diagnose(_record(amplitude=1e-5, top_noise=0.01))


def test_a_dead_top_channel_is_refused():
    rec = _record(top_noise=0.0)
    dead = make_record("isolation", {"time [s]": rec["time"], "base [m/s^2]": rec["base"],
                                     "top [m/s^2]": np.zeros(len(rec))}, axis="y", design="paper")
    with pytest.raises(NotIdentifiable, match="top reading is constant"):
        diagnose(dead)


def test_a_rate_the_loop_model_cannot_run_is_refused():
    t = np.arange(1200) * 0.005
    rec = make_record("isolation", {"time [s]": t, "base [m/s^2]": np.sin(TAU * 3 * t),
                                    "top [m/s^2]": 0.3 * np.sin(TAU * 3 * t)}, axis="y", design="paper")
    with pytest.raises(NotIdentifiable, match="sampled at 200 Hz"):
        diagnose(rec)


def test_what_one_tone_and_a_low_level_cannot_show():
    kind = Isolation()
    data = kind.prepare(_record(f_lo=5.0, f_hi=5.0, amplitude=0.3))
    for cause in ("resonance", "time-delay", "sensor-filter"):
        assert "cannot be told from the loop gain" in kind.not_identifiable(cause, data)
    # at 0.3 m/s^2 the command peaks far below any drive's limit
    assert "saturation is unreachable" in kind.not_identifiable("command-saturation", data)
    assert kind.not_identifiable("command-saturation", kind.prepare(_record())) is None


def test_the_paper_design_leaves_little_room_for_modes_and_latency(loop):
    # the brief's 15-40 Hz modes and 2-10 ms latencies make the paper's loop unstable ...
    assert _fast_radius(loop, 1.0, LoopCauses(f_Hz=30.0, zeta=0.05)) > 1.0
    assert _fast_radius(loop, 1.0, LoopCauses(delay_s=2e-3)) > 1.0
    assert _fast_radius(loop, 1.0, LoopCauses(delay_s=0.6e-3)) > 1.0
    # ... while the ranges the hidden-effect tests plant keep it stable
    for g in (0.6, 0.75):
        for f in (100.0, 150.0):
            for zeta in (0.02, 0.1):
                assert _fast_radius(loop, g, LoopCauses(f_Hz=f, zeta=zeta)) < 0.998
    for g in (0.9, 1.0):
        assert _fast_radius(loop, g, LoopCauses(delay_s=0.4e-3)) < 0.999
    for g in (0.85, 0.98):
        for fc in (15.0, 25.0, 40.0):
            assert _fast_radius(loop, g, LoopCauses(fc_Hz=fc)) < 0.999


@pytest.mark.parametrize("name, cause, parameter, truth, tolerance", [
    ("isolation_filter", "sensor-filter", "fc_Hz", 25.0, 2.5),
    ("isolation_delay", "time-delay", "delay_s", 0.25e-3, 0.08e-3),
    ("isolation_resonance", "resonance", "f_Hz", 130.0, 20.0),
    ("isolation_saturation", "command-saturation", "limit_Nm", 0.045, 0.0045),
])
def test_the_records_in_data_show_their_cause(name, cause, parameter, truth, tolerance):
    r = diagnose(DATA / f"{name}.csv")
    assert r.causes[0] == cause and r.findings[0].gain_points > 1.0
    estimate = r.extended_parameters[parameter]
    assert abs(estimate - truth) <= tolerance, estimate


def test_the_clean_record_in_data_shows_nothing():
    r = diagnose(DATA / "isolation_clean.csv")
    assert r.findings == [] and not r.unexplained
    assert r.nominal_fit_percent > 97
    assert r.nominal_parameters["loop_gain_ratio"] == pytest.approx(1.0, abs=0.03)


# --------------------------------------------------------------------------------------------
# friction


def test_friction_needs_a_screw_that_turns():
    kind = Isolation()
    data = kind.prepare(_record(f_lo=5.0, f_hi=5.0, amplitude=0.1, top_noise=0.001, base_noise=0.001))
    assert "hardly slides" in kind.not_identifiable("friction", data)
    assert kind.not_identifiable("friction", kind.prepare(_record())) is None


def _campaign_record(run):
    return make_record("isolation", {"time [s]": run.time.round(6), "base [m/s^2]": run.base, "top [m/s^2]": run.top},
                       axis="y", design="paper", sample_rate_hz="1000")


def test_the_paper_test_1_on_the_virtual_platform_is_friction():
    # a 5 Hz dwell of 4 m/s^2 with the axis's full friction and the book's compensation: the design
    # model fits 7 %, its friction (Coulomb between the axis's Coulomb and static levels, 0.0525 and
    # 0.0875 N m over both directions, compensated at share 1) more than 85 %
    r = diagnose(_campaign_record(run_test(1, seed=3).run))
    assert r.nominal_fit_percent < 15
    assert r.causes == ["friction"] and not r.unexplained
    assert r.extended_fit_percent > 85
    p = r.extended_parameters
    assert 0.0525 <= p["Tc_Nm"] <= 0.0875
    assert p["compensation_share"] == pytest.approx(1.0, abs=0.15)
    assert p["loop_gain_ratio"] == pytest.approx(1.0, abs=0.06)


def test_friction_and_a_sensor_filter_name_no_wrong_cause():
    # friction, its compensation and an extra 60 Hz low-pass in the top channel.  The friction alone
    # fits the first two thirds better than the design model, but judged on the last third neither it
    # nor the filter alone is a significant gain (the friction's kicks ring where the filter has moved
    # the loop's mode), so forward selection never reaches the pair: the diagnosis must not name another
    # cause -- and the pair, fitted, is the truth
    d = paper_design("y")
    hw = PlatformHardware(axis("y"), sensors=Sensors(conditioning=d.conditioning), sensor_filter_Hz=60.0)
    run = VirtualPlatformAxis(hw, d, compensation_for("y"), seed=7).run(8.0, base=sweep_base(3.0, 10.0, 7.5, 6.0))
    record = _campaign_record(run)
    r = diagnose(record)
    assert set(r.causes) <= {"friction", "sensor-filter"}
    kind = Isolation()
    data = kind.prepare(record)
    train, _ = kind.split(data["y"].size)
    nominal = kind.fit((), data, part=train)
    assert kind.fit(("friction",), data, part=train).cost < 0.7 * nominal.cost
    pair = kind.fit(("friction", "sensor-filter"), data, part=train)
    assert pair.cost < 0.02 * nominal.cost
    assert pair.parameters["fc_Hz"] == pytest.approx(60.0, rel=0.05)
    assert 0.0525 <= pair.parameters["Tc_Nm"] <= 0.0875
    assert kind.validate(("friction", "sensor-filter"), data).fit_percent > 80


def test_the_friction_record_in_data_is_friction():
    r = diagnose(DATA / "isolation_friction.csv")
    assert r.nominal_fit_percent < 30
    assert r.causes[0] == "friction" and r.findings[0].gain_points > 40
    p = r.extended_parameters
    assert 0.0525 <= p["Tc_Nm"] <= 0.0875
    assert p["compensation_share"] == pytest.approx(1.0, abs=0.2)
