"""The engine on a toy kind declared as data: a planted cause is named with its parameter, clean
data gives nothing, the context reaches every call and the kind keeps no state between records."""
import numpy as np
import pytest

from rigtools.diagnosis.catalogue import Cause, Context
from rigtools.diagnosis.engine import FittedModel, NotIdentifiable, TableKind, metadata_number, run_diagnosis
from rigtools.identification.search import Parameter, ParameterSpace, multistart_least_squares
from rigtools.records import make_record


class Toy(TableKind):
    """y = a x + b on axis-friction's columns (v -> x, T -> y); cause ``curve`` adds c x^2."""

    name = "toy"
    nominal_parameters = ("a", "b")
    causes = {"curve": Cause("curve", (Parameter("c", -10.0, 10.0, starts=(0.0,), negligible=(-1e-9, 1e-9)),),
                             "a quadratic term", "c = {c:.3f}, the error falls by {reduction_pct:.0f} %")}
    seen = []

    def prepare(self, record):
        return Context({"x": record["v"], "y": record["T"]}, record)

    def regressors(self, ctx):
        Toy.seen.append(type(ctx).__name__)
        return {"x": ctx["x"]}

    def fit(self, causes, ctx, part=None, start=None):
        d = self.subset(ctx, part)
        space = ParameterSpace((Parameter("a", -10.0, 10.0), Parameter("b", -10.0, 10.0)))
        if "curve" in causes:
            space = space + self.causes["curve"].space

        def predict(p, dd):
            return p["a"] * dd["x"] + p["b"] + p.get("c", 0.0) * dd["x"] ** 2

        res = multistart_least_squares(lambda p: predict(p, d) - d["y"], space)
        return FittedModel(tuple(causes), res.values, lambda dd, p=res.values: predict(p, dd))


def _record(c, seed):
    rng = np.random.default_rng(seed)
    v = np.linspace(-3.0, 3.0, 60)
    T = 0.7 * v + 0.2 + c * v**2 + 0.05 * rng.standard_normal(v.size)
    return make_record("axis-friction", {"v [rad/s]": v, "T [N m]": T})


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_planted_curve_is_named_with_its_size(seed):
    c = np.random.default_rng(100 + seed).uniform(0.1, 0.5)
    result = run_diagnosis(Toy(), _record(c, seed))
    assert result.causes == ["curve"]
    assert result.findings[0].parameters["c"] == pytest.approx(c, abs=0.02)
    assert result.findings[0].evidence.startswith(f"c = {result.findings[0].parameters['c']:.3f}")
    assert result.findings[0].gain_points == pytest.approx(result.extended_fit_percent - result.nominal_fit_percent)


@pytest.mark.parametrize("seed", [4, 5, 6])
def test_clean_data_gives_nothing(seed):
    result = run_diagnosis(Toy(), _record(0.0, seed))
    assert result.findings == [] and result.extended_causes == []


def test_the_engine_hands_a_context_and_the_kind_keeps_no_state():
    Toy.seen.clear()
    kind = Toy()
    first = run_diagnosis(kind, _record(0.3, 7)).to_json()
    run_diagnosis(kind, _record(0.0, 8))
    again = run_diagnosis(kind, _record(0.3, 7)).to_json()
    assert first == again
    assert set(Toy.seen) == {"Context"}
    assert vars(kind) == {}


def test_metadata_number():
    record = make_record("axis-friction", {"v [rad/s]": np.arange(10.0), "T [N m]": np.arange(10.0)}, gain="2.5", bad="x")
    assert metadata_number(record, "gain", 1.0) == 2.5
    assert metadata_number(record, "absent", 1.0) == 1.0
    with pytest.raises(NotIdentifiable, match="metadata bad 'x' is not a positive number"):
        metadata_number(record, "bad", 1.0)
