"""Hidden-effect tests for ``axis-dynamics``: a planted cause, drawn at random, must be named.

The cause (Coulomb friction of 5-30 N; a force offset of 3-15 N either way; a
Stribeck friction that falls from 10-30 N at rest over 6-20 mm/s, with no
Coulomb level left at speed; a spring of 400-3000 N/m; a compliant belt that
lets the screw side swing against the motor at 10-30 Hz, 75-92 % of the mass on
the screw side, with a little friction; Coulomb friction and an offset together;
nothing), its size, the mass (6-16 kg), the viscous coefficient (50-250 N s/m),
the excitation, the force noise and the route that makes the record (the virtual
axis with stick-slip friction, a drive and a digital PID; or a continuous model
through ``solve_ivp`` with tanh friction, a current loop and a cascade
controller) are drawn from a seeded generator (tests/planted_axis_dynamics.py).
Every record is closed loop: the force is the controller's answer to the
measured position.  The test names say nothing of the answer.

Tolerances on the main parameter: F_c within 10 % or 1 N; F0 within 10 % or
0.5 N; Fs within 15 %; k within 10 %; the belt's frequency within 8 % (its
screw-side share, and so its free-free frequency, is weakly determined by a
position-controlled record and is not asserted).
"""
import math

import pytest

from hidden import assert_planted_cause_named, clean_count, false_findings
from planted_axis_dynamics import CAUSES, MAIN, draw_cases, make_case_record
from rigtools.diagnosis import diagnose

CASES = draw_cases(3, master_seed=20261214, clean=6)


def _tolerance(cause, truth):
    return {"coulomb": max(0.10 * abs(truth), 1.0), "force-offset": max(0.10 * abs(truth), 0.5),
            "stribeck": 0.15 * truth, "spring": 0.10 * truth, "belt-resonance": 0.08 * truth,
            "coulomb+force-offset": max(0.10 * abs(truth), 1.0)}[cause]


@pytest.fixture(scope="module")
def results():
    return [diagnose(make_case_record(case)) for case in CASES]


@pytest.mark.parametrize("i", [i for i, c in enumerate(CASES) if c.cause not in (None, "coulomb+force-offset")])
def test_planted_cause_is_named(results, i):
    case = CASES[i]
    assert_planted_cause_named(i, case.cause, results[i], MAIN[case.cause], case.size,
                               _tolerance(case.cause, case.size))


@pytest.mark.parametrize("i", [i for i, c in enumerate(CASES) if c.cause == "coulomb+force-offset"])
def test_coulomb_and_offset_are_both_named(results, i):
    case, result = CASES[i], results[i]
    assert set(result.causes[:2]) == {"coulomb", "force-offset"}, f"case {i}: found {result.causes}"
    assert all(f.gain_points > 0 for f in result.findings[:2])
    p = result.extended_parameters
    assert p["Fc_N"] == pytest.approx(case.Fc_N, abs=_tolerance("coulomb", case.Fc_N))
    assert p["F0_N"] == pytest.approx(case.F0_N, abs=_tolerance("force-offset", case.F0_N))


def test_clean_cases_give_at_most_one_false_finding(results):
    assert clean_count(CASES) >= 6
    false = false_findings(CASES, results)
    assert len(false) <= 1, false


def test_mass_and_viscous_coefficient_of_clean_cases(results):
    # where nothing is planted the nominal model is the axis: M and c as drawn
    for c, r in zip(CASES, results):
        if c.cause is None:
            assert r.nominal_parameters["M_kg"] == pytest.approx(c.mass_kg, rel=0.03)
            assert r.nominal_parameters["c_Ns_per_m"] == pytest.approx(c.c_Ns_per_m, rel=0.10)


def test_cases_cover_every_cause_and_both_routes():
    kinds = {(c.cause, c.route) for c in CASES}
    for cause in CAUSES:
        assert {(cause, "rig"), (cause, "ivp")} <= kinds
    assert len(CASES) >= 20
    assert all(math.isnan(c.size) == (c.cause is None) for c in CASES)


# also planted, and so not "else": the belt's cases carry a little friction, and a spring whose rest
# position is not the record's mean position pulls with a constant force there
ALSO_PLANTED = {"belt-resonance": {"coulomb"}, "spring": {"force-offset"}}


# The second route's Stribeck hump is not the catalogue's Gaussian: it falls as fast through the
# hump and far more slowly beyond it (independent_axis_dynamics.hump).  Over a record's speeds
# that tail is a small constant friction, which the catalogue can only call ``coulomb``; so a
# coulomb beside a planted Stribeck hump is not "else" where it is small against the hump
# (below TAIL_SHARE of the planted static level Fs) -- a larger one is.
TAIL_SHARE = 0.15


def _also_planted(case, result):
    also = set(ALSO_PLANTED.get(case.cause, set()))
    if case.cause == "stribeck" and "coulomb" in result.causes:
        fc = next(f.parameters["Fc_N"] for f in result.findings if f.cause == "coulomb")
        if abs(fc) < TAIL_SHARE * case.Fs_N:
            also.add("coulomb")
    return also


def test_nothing_else_is_found_where_one_cause_is_planted(results):
    extra = [(i, r.causes) for i, (c, r) in enumerate(zip(CASES, results))
             if c.cause and "+" not in c.cause and set(r.causes) - {c.cause} - _also_planted(c, r)]
    assert len(extra) <= 2, extra
