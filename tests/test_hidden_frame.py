"""Hidden-effect tests for ``shaker-frame``: a planted cause, drawn at random, must be named.

32 single-cause cases from a shuffled balanced list (nothing; the linkage's or a slider-crank's
overtones; a speed ripple of 0.6-4 % at 2 Hz to 0.6 of the frame frequency; a sensor range of
2-5 g overdriven by 10-60 %), by two routes that do not use the catalogue's model
(tests/planted_frame.py): the time-domain virtual rig, and a slider-crank exciter whose crank
speed is integrated from an induction motor's torque balance and read by a continuous-time
sensor.  Noise, sampling rate (500-2000 Hz), record length, gravity along the axis and the
sensor's gain are drawn too.  Six more cases put a ripple or a saturation on the shaker's own
linkage, whose overtones are always there: both must be named.

Tolerances: the second overtone within 10 % (plus three standard errors of the noise), the
ripple frequency within 3 % and its depth within 25 %, the saturation limit within 2 %; for
clean records the tone's amplitude within 2 % and its frequency within 0.1 %, each plus five
standard deviations of the Cramer-Rao bound (some clean records are one tone in heavy noise).
"""
import numpy as np
import pytest

from planted_frame import draw_cases, draw_combined_cases, make_case_record
from rigtools.diagnosis import diagnose
from rigtools.spectra import tone_crlb

CASES = draw_cases(32, master_seed=20261213)
COMBINED = draw_combined_cases(6, master_seed=4)


@pytest.fixture(scope="module")
def results():
    out = []
    for case in CASES + COMBINED:
        record, case = make_case_record(case)
        out.append((case, record, diagnose(record)))
    return out


def _within(case, record, cause, params):
    """Why ``params`` of ``cause`` miss the planted truth (empty if they do not)."""
    truth = case.truth
    if cause == "linkage-overtones":
        n_fit = 2 * len(record) // 3
        tol = 0.10 * truth["A2_m_per_s2"] + 3 * truth["noise"] * np.sqrt(2.0 / n_fit)
        err = abs(params["A2_m_per_s2"] - truth["A2_m_per_s2"])
        return "" if err <= tol else f"A2 = {params['A2_m_per_s2']:.4g}, planted {truth['A2_m_per_s2']:.4g}"
    if cause == "speed-ripple":
        bad = []
        if abs(params["ripple_Hz"] / truth["ripple_Hz"] - 1) > 0.03:
            bad.append(f"ripple_Hz = {params['ripple_Hz']:.4g}, planted {truth['ripple_Hz']:.4g}")
        if abs(params["depth"] / truth["depth"] - 1) > 0.25:
            bad.append(f"depth = {params['depth']:.4g}, planted {truth['depth']:.4g}")
        return "; ".join(bad)
    limit = params["limit_m_per_s2"]
    return "" if abs(limit / truth["limit_m_per_s2"] - 1) <= 0.02 else \
        f"limit = {limit:.4g}, planted {truth['limit_m_per_s2']:.4g}"


@pytest.mark.parametrize("i", [i for i, c in enumerate(CASES) if c.cause is not None])
def test_planted_cause_is_named(results, i):
    case, record, result = results[i]
    assert result.findings, f"case {i} ({case.route}): nothing found"
    first = result.findings[0]
    assert first.cause == case.cause, f"case {i} ({case.route}): found {result.causes}"
    assert first.gain_points > 0
    miss = _within(case, record, first.cause, first.parameters)
    assert not miss, f"case {i} ({case.route}): {miss}"


def test_clean_cases_give_at_most_one_false_finding(results):
    clean = [(c, r) for c, _, r in results if c.cause is None]
    assert len(clean) >= 8
    false = [(c.route, r.causes, r.structure) for c, r in clean if r.findings or r.unexplained]
    assert len(false) <= 1, false


def test_clean_cases_give_the_tone(results):
    # within 2 % (0.1 %) plus five standard deviations of the Cramer-Rao bound of the fitted part
    for case, record, result in results:
        if case.cause is not None:
            continue
        p, truth = result.nominal_parameters, case.truth
        bound = tone_crlb(truth["A_m_per_s2"], truth["noise"], 2 * len(record) // 3, record.sample_rate_hz)
        tol_a = 0.02 * truth["A_m_per_s2"] + 5 * np.sqrt(bound["amplitude"])
        tol_w = 1e-3 * truth["omega_rad_s"] + 5 * 2 * np.pi * np.sqrt(bound["frequency_hz"])
        assert abs(p["A_m_per_s2"] - truth["A_m_per_s2"]) <= tol_a, case
        assert abs(p["omega_rad_s"] - truth["omega_rad_s"]) <= tol_w, case


def test_nothing_else_is_found_where_one_cause_is_planted(results):
    extra = [(c.cause, r.causes) for c, _, r in results[:len(CASES)] if c.cause and len(r.findings) > 1]
    assert len(extra) <= 1, extra


@pytest.mark.parametrize("j", range(len(COMBINED)))
def test_a_second_cause_on_the_linkage_is_named_beside_its_overtones(results, j):
    case, record, result = results[len(CASES) + j]
    assert set(result.causes) == {case.cause, "linkage-overtones"}, result.causes
    for f in result.findings:
        assert f.gain_points > 0
        miss = _within(case, record, f.cause, f.parameters)
        assert not miss, f"combined case {j}: {miss}"


def test_cases_cover_every_cause_and_both_routes():
    kinds = {(c.cause, c.route) for c in CASES}
    for cause in (None, "linkage-overtones", "speed-ripple", "sensor-saturation"):
        assert {(cause, "rig"), (cause, "ode")} <= kinds, cause
    assert sum(c.cause is None for c in CASES) == 8
