"""Hidden-effect tests for ``axis-friction``: a planted cause, drawn at random, must be named.

32 cases (tests/planted_axis_friction.py): a Stribeck hump (Ts 1.3-2 Tc, vs 2-8 rad/s),
an asymmetry (one direction's whole law scaled by 1.2-1.4 or its inverse, the
misalignment mechanism of Chapter 10, or its slope alone), a torque offset
(6-20 mN m, either sign), the paper's pair Stribeck + asymmetry, or nothing (8
cases); friction levels, grids, noise and route drawn from a seeded generator.  Half
the records come from the virtual friction rig (time domain, stick-slip, encoder,
ripple, misalignment along the stroke), half from a smooth tanh law with a rational
Stribeck decay the catalogue does not have.

Tolerances: Ts within 25 % (the hump is extrapolated below the slowest speed, and in
the rig stick-slip at low speed pulls the mean torque below the curve), c_neg within
12 %, T0 within 10 % or 1 mN m.  In a sweep over twenty master seeds (this one, 1-3
and 11-26: 640 cases, 160 clean) two planted asymmetries were reported as offsets, one
Stribeck record gained an extra offset finding, and no clean case gave a finding.
"""
import pytest

from hidden import assert_planted_cause_named, clean_count, false_findings
from planted_axis_friction import draw_cases, make_case_record, truths
from rigtools.diagnosis import diagnose

CASES = draw_cases(32, master_seed=20261212, clean=8)
MAIN = {"stribeck": "Ts_Nm", "asymmetric-friction": "c_neg_Nms", "torque-offset": "T0_Nm"}


def tolerance(parameter, truth):
    if parameter == "Ts_Nm":
        return 0.25 * truth
    if parameter == "c_neg_Nms":
        return 0.12 * truth
    return max(0.10 * abs(truth), 1e-3)


@pytest.fixture(scope="module")
def results():
    return [diagnose(make_case_record(case)) for case in CASES]


@pytest.mark.parametrize("i", [i for i, c in enumerate(CASES) if c.plant is not None])
def test_planted_causes_are_named_first(results, i):
    case, result = CASES[i], results[i]
    truth = truths(case)
    named = result.causes[:len(case.causes)]
    assert sorted(named) == sorted(case.causes), f"case {i}: planted {case.causes}, found {result.causes}"
    for cause in case.causes:
        finding = next(f for f in result.findings if f.cause == cause)
        if len(case.causes) == 1:
            assert_planted_cause_named(i, cause, result, MAIN[cause], truth[MAIN[cause]],
                                       tolerance(MAIN[cause], truth[MAIN[cause]]))
        else:
            assert finding.gain_points > 0
            p = MAIN[cause]
            assert abs(finding.parameters[p] - truth[p]) <= tolerance(p, truth[p]), (
                f"case {i}: {p} = {finding.parameters[p]:.4g}, planted {truth[p]:.4g}")


def test_clean_cases_give_at_most_one_false_finding(results):
    assert clean_count(CASES) >= 6
    false = false_findings(CASES, results)
    assert len(false) <= 1, false


def test_a_pure_offset_is_never_called_an_asymmetry(results):
    wrong = [r.causes for c, r in zip(CASES, results) if c.plant == "torque-offset"
             and "asymmetric-friction" in r.causes]
    assert not wrong, wrong


def test_cases_cover_every_plant_and_both_routes():
    kinds = {(c.plant, c.route) for c in CASES}
    for plant in ("stribeck", "asymmetric-friction", "torque-offset", "stribeck+asymmetric-friction", None):
        assert {(plant, "rig"), (plant, "smooth")} <= kinds, plant
    assert {c.asymmetry for c in CASES if c.asymmetry} == {"ratio", "slopes"}


def test_nothing_else_is_found_where_one_cause_is_planted(results):
    extra = [(i, r.causes) for i, (c, r) in enumerate(zip(CASES, results))
             if c.plant and len(r.findings) > len(c.causes)]
    assert len(extra) <= 1, extra
