"""Hidden-effect tests for ``isolation``: a planted cause, drawn at random, must be named.

The cause (a mode under the top accelerometer at 100-150 Hz, damping 0.02-0.1, on a
drive with 0.6-0.75 of the design's gain; an extra latency of 0.2-0.35 ms; the torque
clipped at 40-80 % of the peak the command reaches without the clip; an extra
2nd-order low-pass of 15-40 Hz in the top channel; nothing), the excitation (a sweep,
a multisine or band-limited noise from 1-3 Hz up to 10-20 Hz, or 30-50 Hz), its level
(2-8 m/s^2), the drive's gain, the top channel's sensitivity and the noise are drawn
from a seeded generator, and the record is made by one of two routes that share none of
the kind's equations (tests/planted_isolation.py).  The planted sizes lie where the
paper's loop stays stable: it has a 3 dB gain margin and less than half a millisecond
of delay margin, and a mode below about 110 Hz destabilises it (the brief's 15-40 Hz
modes and 2-10 ms latencies would leave no record).  Four more cases plant friction
(tests/planted_isolation.py, ``draw_friction_cases``): the rig's direction-dependent
Stribeck law with stick-slip, or a smooth (tanh) law with an exponential Stribeck bump
integrated with the ODE, at 0.5-1.3 times the axis's levels (0.02-0.08 N m Coulomb for
the ODE), against a compensation of a share of 0.5-1.0 of the law with a dead band, or
none but the design's viscous part; the base inside the platform's 0-10 Hz working band
(up to 8-12 Hz), 2-8 m/s^2.  The test names say nothing of the answer.

Tolerances on the main parameter: f_Hz within 15 % (the mode lies above the excited
band: the record holds its low-frequency skirt); delay_s within 30 % or 0.08 ms (a
tenth of a sample trades against the loop gain); fc_Hz within 12 %; the saturation's
limit_Nm (no contract parameter; the fitted level in the extended model) within 15 %;
Tc_Nm within 30 % of the midpoint of the planted Coulomb and static levels (the Coulomb
law of the kind stands for both: its level lies between them, and 25 % of the midpoint
spans them both for the axis's static-to-Coulomb ratio of 1.67), the compensation's share
within 0.25 of the planted one, and a record whose controller compensates only the viscous
part found so.
"""
import math

import pytest

from hidden import assert_planted_cause_named, clean_count, false_findings
from planted_isolation import CAUSES, MAIN, draw_cases, draw_friction_cases, make_case_record
from rigtools.diagnosis import diagnose

CASES = draw_cases(20, master_seed=20261214, extra_clean=2) + draw_friction_cases(4, master_seed=20261215)


def _tolerance(cause, truth):
    return {"resonance": 0.15 * truth, "time-delay": max(0.30 * truth, 8e-5),
            "sensor-filter": 0.12 * truth, "command-saturation": 0.15 * truth, "friction": 0.30 * truth}[cause]


@pytest.fixture(scope="module")
def results():
    out = []
    for case in CASES:
        record, limit = make_case_record(case)
        out.append((diagnose(record), limit))
    return out


@pytest.mark.parametrize("i", [i for i, c in enumerate(CASES) if c.cause is not None])
def test_planted_cause_is_named(results, i):
    case = CASES[i]
    result, limit = results[i]
    if case.cause == "command-saturation":
        assert result.findings and result.findings[0].cause == case.cause, f"case {i}: found {result.causes}"
        assert result.findings[0].gain_points > 0
        estimate = result.extended_parameters["limit_Nm"]
        assert abs(estimate - limit) <= _tolerance(case.cause, limit), (
            f"case {i}: limit_Nm = {estimate:.4g}, planted {limit:.4g}")
    else:
        assert_planted_cause_named(i, case.cause, result, MAIN[case.cause], case.size,
                                   _tolerance(case.cause, case.size))
    if case.cause == "friction":
        p = result.extended_parameters
        if case.compensation_share:
            assert p.get("compensation_share", -1.0) == pytest.approx(case.compensation_share, abs=0.25), p
        else:
            assert "compensation_share" not in p and p["compensation_Nm"] == 0.0, p


def test_clean_cases_give_at_most_one_false_finding(results):
    assert clean_count(CASES) >= 6
    false = false_findings(CASES, [r for r, _ in results])
    assert len(false) <= 1, false


def test_loop_gain_and_top_gain_of_clean_cases(results):
    # where nothing is planted the nominal parameters are the drive's gain and the channel's sensitivity
    for c, (r, _) in zip(CASES, results):
        if c.cause is None:
            assert r.nominal_parameters["loop_gain_ratio"] == pytest.approx(c.loop_gain, rel=0.06)
            assert r.nominal_parameters["top_gain"] == pytest.approx(c.top_sensitivity, rel=0.03)


def test_cases_cover_every_cause_and_both_routes():
    kinds = {(c.cause, c.route) for c in CASES}
    for cause in CAUSES:
        assert {(cause, "rig"), (cause, "ode")} <= kinds
    assert {c.excitation for c in CASES} == {"sweep", "multisine", "noise"}
    assert all(math.isnan(c.size) == (c.cause in (None, "command-saturation")) for c in CASES)
    friction = [c for c in CASES if c.cause == "friction"]
    assert {c.compensation_share > 0 for c in friction} == {True, False}


def test_nothing_else_is_found_where_one_cause_is_planted(results):
    extra = [(i, r.causes) for i, (c, (r, _)) in enumerate(zip(CASES, results)) if c.cause and len(r.findings) > 1]
    assert len(extra) <= 2, extra
