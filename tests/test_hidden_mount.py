"""Hidden-effect tests for ``mount``: a planted cause, drawn at random, must be named.

The cause (roll-damper friction mu = 0.2-0.7 of the lowest base level; a cubic
spring whose backbone moves 3-10 % at the top level; a second mass of 8-30 % of
the payload at 1.5-2.4 f_n; nothing), the mount (f_n = 6-11 Hz, zeta), the
frequency grid (band, 14-24 points, uneven), the base levels (2-4 levels from
0.3 m/s^2 up, a factor 1.6-2.4 apart), the noise and the route that makes the
record (time-domain virtual mount with a smooth friction law, or the
independent steady-state route of tests/independent_mount.py) are all drawn from a seeded generator
(tests/planted_mount.py); the test names say nothing of the answer.

Tolerances of the main parameter: mu within 20 % (the describing function of the
model against the stick-slip of the time-domain mount biases it low by up to
about 7 %), k3 within 30 %, f2 within 5 %.
"""
import pytest

from hidden import assert_planted_cause_named, clean_count, false_findings
from planted_mount import CAUSES, MAIN, draw_cases, make_case_record
from rigtools.diagnosis import diagnose

CASES = draw_cases(24, master_seed=20261213)
TOLERANCE = {"friction-damping": 0.20, "stiffening-spring": 0.30, "second-mode": 0.05}


@pytest.fixture(scope="module")
def results():
    return [diagnose(make_case_record(case)) for case in CASES]


@pytest.mark.parametrize("i", [i for i, c in enumerate(CASES) if c.cause is not None])
def test_planted_cause_is_named(results, i):
    case = CASES[i]
    assert_planted_cause_named(i, case.cause, results[i], MAIN[case.cause], case.truth,
                               TOLERANCE[case.cause] * abs(case.truth))


def test_clean_cases_give_at_most_one_false_finding(results):
    assert clean_count(CASES) >= 6
    false = false_findings(CASES, results)
    assert len(false) <= 1, false


def test_the_nominal_fit_of_a_clean_record_recovers_the_mount(results):
    for c, r in zip(CASES, results):
        if c.cause is None:
            assert r.nominal_parameters["fn_Hz"] == pytest.approx(c.fn_Hz, rel=0.01)
            assert r.nominal_parameters["zeta"] == pytest.approx(c.zeta, rel=0.05)


def test_cases_cover_every_cause_and_both_routes():
    kinds = {(c.cause, c.route) for c in CASES}
    for cause in CAUSES:
        assert {(cause, "time"), (cause, "table")} <= kinds


def test_nothing_else_is_found_where_the_model_is_exact(results):
    # On the table route (the independent steady state of tests/independent_mount.py: a pure sine base,
    # no sensor dynamics) only the describing function's own approximation separates the records from
    # the models; on the time route its error near sticking may earn friction a companion cause.
    extra = [r.causes for c, r in zip(CASES, results) if c.cause and c.route == "table" and len(r.findings) > 1]
    assert len(extra) <= 1, extra
