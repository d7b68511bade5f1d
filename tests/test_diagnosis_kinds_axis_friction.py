"""The axis-friction kind (rigtools.diagnosis.kinds.axis_friction): planted causes, refusals, the records in data."""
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

from rigtools.diagnosis import NotIdentifiable, diagnose
from rigtools.diagnosis.kinds import KINDS
from rigtools.records import load_record, make_record
from rigtools.virtual_rig.platform_friction import FRICTION_CLEAN_RIG, FRICTION_OFFSET_RIG, FRICTION_X_RIG


def _record(v, t, **meta):
    return make_record("axis-friction", {"v [rad/s]": v, "T [N m]": t}, **meta)


def test_kind_recovers_an_exact_offset_and_calls_it_an_offset():
    rng = np.random.default_rng(0)
    v, t = _cv_table(symmetric_friction(0.05, 1.2e-3))
    v = np.tile(v, 2)
    t = np.tile(t, 2) + 0.008 + 3e-4 * rng.standard_normal(v.size)
    r = diagnose(_record(v, t))
    assert r.causes == ["torque-offset"]
    assert r.findings[0].parameters["T0_Nm"] == pytest.approx(0.008, abs=3e-4)
    assert r.extended_parameters["Tc_Nm"] == pytest.approx(0.05, abs=5e-4)


def test_kind_calls_a_difference_of_slopes_an_asymmetry():
    rng = np.random.default_rng(1)
    f = Friction(0.05, 0.05, 1.2e-3, 0.05, 0.05, 1.5e-3, 4.0)
    v, t = _cv_table(f)
    v = np.tile(v, 2)
    t = np.tile(t, 2) + 3e-4 * rng.standard_normal(v.size)
    r = diagnose(_record(v, t))
    assert r.causes == ["asymmetric-friction"]
    p = r.findings[0].parameters
    assert p["c_neg_Nms"] == pytest.approx(1.5e-3, rel=0.03)
    assert p["Ts_neg_Nm"] == p["Tc_neg_Nm"]          # no hump without stribeck


def test_kind_refusals_and_notes():
    v, t = _cv_table(X)
    with pytest.raises(NotIdentifiable, match="zero speed"):
        diagnose(_record(np.append(v, 0.0), np.append(t, 0.0)))
    with pytest.raises(NotIdentifiable, match="opposes the speed"):
        diagnose(_record(v, -t))
    with pytest.raises(NotIdentifiable, match="at least 3"):
        diagnose(_record(np.array([5.0, 5.0, 10.0, 10.0, -5.0, -5.0, -10.0, -10.0]),
                         friction_torque(np.array([5.0, 5.0, 10.0, 10.0, -5.0, -5.0, -10.0, -10.0]), X)))
    with pytest.raises(NotIdentifiable, match="ratio under 2"):
        vv = np.array([10.0, 11.0, 12.0, 13.0, -10.0, -11.0, -12.0, -13.0])
        diagnose(_record(vv, friction_torque(vv, X)))
    with pytest.raises(NotIdentifiable, match="relative_error"):
        diagnose(_record(v, t, relative_error="-1"))
    one = diagnose(_record(v[v > 0], t[v > 0]))
    assert any("torque-offset not tested" in n and "0 negative" in n for n in one.notes)
    assert any("asymmetric-friction not tested" in n for n in one.notes)
    fast = np.abs(v) >= 20
    narrow = diagnose(_record(v[fast], t[fast]))
    assert any("stribeck not tested" in n and "decade" in n for n in narrow.notes)


def test_kind_catalogue_is_the_contract():
    kind = KINDS["axis-friction"]
    assert kind.nominal_parameters == ("Tc_Nm", "c_Nms")
    assert {c: i.names for c, i in kind.causes.items()} == {
        "stribeck": ("Ts_Nm", "vs_rad_per_s"),
        "asymmetric-friction": ("Tc_neg_Nm", "c_neg_Nms", "Ts_neg_Nm"),
        "torque-offset": ("T0_Nm",)}


@pytest.fixture(scope="module")
def data_results():
    return {name: diagnose(load_record(f"{DATA}/friction_{name}.csv")) for name in ("x", "clean", "offset")}


def test_x_axis_record_shows_stribeck_and_asymmetry(data_results):
    r = data_results["x"]
    assert sorted(r.causes) == ["asymmetric-friction", "stribeck"]
    assert not r.unexplained and all(f.gain_points > 1 for f in r.findings)
    p, f = r.extended_parameters, FRICTION_X_RIG.friction_law
    # the rig's friction is 2-3 % above its law (misalignment along the stroke)
    assert p["Ts_Nm"] == pytest.approx(f.Ts_pos_Nm, rel=0.05)
    assert p["Ts_neg_Nm"] == pytest.approx(f.Ts_neg_Nm, rel=0.05)
    assert p["vs_rad_per_s"] == pytest.approx(f.vs_rad_per_s, rel=0.1)
    assert p["c_neg_Nms"] == pytest.approx(f.c_neg_Nms, rel=0.05)
    assert p["c_Nms"] == pytest.approx(f.c_pos_Nms, rel=0.05)


def test_clean_record_gives_nothing_and_offset_record_an_offset(data_results):
    clean, off = data_results["clean"], data_results["offset"]
    assert clean.findings == [] and not clean.unexplained
    assert off.causes == ["torque-offset"]
    assert off.findings[0].parameters["T0_Nm"] == pytest.approx(FRICTION_OFFSET_RIG.torque_offset_Nm, rel=0.05)
    assert clean.nominal_parameters["Tc_Nm"] == pytest.approx(FRICTION_CLEAN_RIG.friction_law.Tc_pos_Nm, rel=0.03)


def test_the_kind_keeps_no_record_on_itself():
    kind = KINDS["axis-friction"]
    before = dict(vars(kind))
    diagnose(load_record(f"{DATA}/friction_offset.csv"))
    assert dict(vars(kind)) == before == {}


def test_declarations_carry_the_search():
    from rigtools.diagnosis.kinds.axis_friction import CAUSES, AxisFriction
    space = AxisFriction.shape_space(np.array([-150.0, -0.5, 0.5, 150.0]))
    assert space.names == ("vs_rad_per_s", "delta")
    assert space["vs_rad_per_s"].lower == 0.5 and space["vs_rad_per_s"].upper == pytest.approx(45.0)
    assert space["delta"].starts == (1.0, 1.4, 2.0, 2.8)
    assert CAUSES["stribeck"].extra_parameters == 2        # delta is a shape nuisance, not counted
    assert [c.extra_parameters for c in CAUSES.values()] == [2, 3, 1]
