"""The one bounded multistart least-squares search: parameters, spaces, starts, bounds, log scale."""
import math

import numpy as np
import pytest

from rigtools.identification.search import Parameter, ParameterSpace, multistart_least_squares


def test_parameter_refuses_bad_declarations():
    with pytest.raises(ValueError, match="lower"):
        Parameter("k_N_per_m", 2.0, 1.0)
    with pytest.raises(ValueError, match="log parameter needs a positive lower"):
        Parameter("fc_Hz", 0.0, 10.0, log=True)
    with pytest.raises(ValueError, match="outside"):
        Parameter("x_m", 0.0, 1.0, starts=(2.0,))


def test_negligible_ranges():
    fc = Parameter("fc_Hz", 1.0, 1e5, log=True, no_effect=math.inf, negligible=(1e4, math.inf))
    assert fc.is_negligible(2e4) and fc.is_negligible(math.inf) and not fc.is_negligible(50.0)
    delay = Parameter("delay_s", 0.0, 0.1, no_effect=0.0)
    assert delay.is_negligible(0.0) and not delay.is_negligible(1e-6)


def test_space_internal_coordinates_round_trip_and_grid():
    space = ParameterSpace((Parameter("a", -1.0, 1.0, starts=(-0.5, 0.5)),
                            Parameter("b_Hz", 1.0, 100.0, log=True, starts=(2.0, 20.0, 50.0))))
    z = space.to_internal({"a": 0.25, "b_Hz": 10.0})
    np.testing.assert_allclose(z, [0.25, math.log(10.0)])
    assert space.from_internal(z) == pytest.approx({"a": 0.25, "b_Hz": 10.0})
    assert len(space.start_grid()) == 6
    assert space.replace("a", upper=2.0)["a"].upper == 2.0
    with pytest.raises(ValueError, match="named twice"):
        ParameterSpace((Parameter("a", 0.0, 1.0), Parameter("a", 0.0, 1.0)))
    with pytest.raises(KeyError, match="no parameter 'c'"):
        space["c"]


def test_multistart_finds_the_global_minimum_a_single_start_misses():
    # y = sin(w t): from w = 1 the local search stays near a wrong frequency; the grid finds 7.3
    t = np.linspace(0.0, 3.0, 300)
    y = np.sin(7.3 * t)
    space = ParameterSpace((Parameter("w_rad_per_s", 0.5, 20.0, starts=(1.0, 4.0, 8.0, 12.0)),))
    one = multistart_least_squares(lambda p: np.sin(p["w_rad_per_s"] * t) - y, space, starts=[{"w_rad_per_s": 1.0}])
    best = multistart_least_squares(lambda p: np.sin(p["w_rad_per_s"] * t) - y, space)
    assert abs(one.values["w_rad_per_s"] - 7.3) > 0.5
    assert best.values["w_rad_per_s"] == pytest.approx(7.3, rel=1e-8)
    assert best.starts_tried == 4 and best.cost < 1e-20


def test_log_parameter_and_bound_reporting():
    f = np.logspace(0, 3, 40)
    fc = 37.0
    y = 1.0 / np.sqrt(1.0 + (f / fc) ** 2)
    space = ParameterSpace((Parameter("fc_Hz", 1.0, 1e4, log=True),))
    res = multistart_least_squares(lambda p: 1.0 / np.sqrt(1.0 + (f / p["fc_Hz"]) ** 2) - y, space)
    assert res.values["fc_Hz"] == pytest.approx(fc, rel=1e-7) and res.at_bound == ()
    # a truth outside the bounds ends at the bound and says so
    tight = ParameterSpace((Parameter("fc_Hz", 1.0, 20.0, log=True),))
    res = multistart_least_squares(lambda p: 1.0 / np.sqrt(1.0 + (f / p["fc_Hz"]) ** 2) - y, tight)
    assert res.values["fc_Hz"] == pytest.approx(20.0, rel=1e-3) and res.at_bound == ("fc_Hz",)


def test_an_empty_space_evaluates_once():
    res = multistart_least_squares(lambda p: np.array([3.0, 4.0]), ParameterSpace(()))
    assert res.values == {} and res.cost == pytest.approx(12.5)
