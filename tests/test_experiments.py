"""The experiment kinds' contract (rigtools.experiments, DESIGN sections 4 and 5): columns, units,
minimum rows, time series, the lookup and its refusal."""
import pytest

from rigtools.experiments import EXPERIMENTS, ExperimentSpec, UnknownExperimentError, get_experiment, known_experiments


def test_experiment_table():
    assert sorted(EXPERIMENTS) == sorted([
        "shaker-stroke", "shaker-frame", "servo", "mount", "axis-friction",
        "axis-dynamics", "isolation", "potentiometer", "inverter"])
    assert EXPERIMENTS["shaker-stroke"].columns == (
        ("x", "mm"), ("omega", "rad/s"), ("a", "m/s^2"))
    assert EXPERIMENTS["axis-friction"].columns == (("v", "rad/s"), ("T", "N m"))
    assert EXPERIMENTS["axis-dynamics"].header == "time [s],force [N],position [m]"
    assert [EXPERIMENTS[k].min_rows for k in (
        "shaker-stroke", "shaker-frame", "servo", "mount", "axis-friction",
        "axis-dynamics", "isolation")] == [8, 64, 50, 8, 8, 200, 200]
    assert [EXPERIMENTS[k].time_series for k in (
        "shaker-stroke", "shaker-frame", "servo", "mount", "axis-friction",
        "axis-dynamics", "isolation")] == [False, True, True, False, False, True, True]
    assert isinstance(get_experiment("mount"), ExperimentSpec)
    assert get_experiment("isolation").time_column == "time"
    assert get_experiment("mount").time_column is None


def test_get_experiment_unknown_lists_kinds():
    with pytest.raises(UnknownExperimentError) as info:
        get_experiment("srvo")
    message = str(info.value)
    assert isinstance(info.value, KeyError) and isinstance(info.value, ValueError)
    assert message.startswith("unknown experiment 'srvo'")
    assert "did you mean 'servo'" in message
    assert ("axis-dynamics, axis-friction, inverter, isolation, mount, potentiometer, servo, "
            "shaker-frame, shaker-stroke") in message


def test_known_experiments_is_sorted_and_complete():
    names = known_experiments()
    assert names == sorted(EXPERIMENTS) and len(names) == 9
    assert names[0] == "axis-dynamics" and names[-1] == "shaker-stroke"


def test_the_mount_kind_spec():
    spec = get_experiment("mount")
    assert spec.columns == (("f", "Hz"), ("base", "m/s^2"), ("top", "m/s^2"))
    assert spec.header == "f [Hz],base [m/s^2],top [m/s^2]"
    assert not spec.time_series and spec.min_rows == 8


def test_a_non_string_name_is_refused_without_a_suggestion():
    with pytest.raises(UnknownExperimentError) as info:
        get_experiment(3)
    assert str(info.value).startswith("unknown experiment 3; known kinds: axis-dynamics")
