"""The table of named defaults: registration, reading, overriding and restoring."""
import pytest

from rigtools import config


def test_register_get_and_reset():
    config.register({"test_config.size": 3, "test_config.level": 0.25})
    assert config.get("test_config.size") == 3
    assert config.get("test_config.size", 7) == 7          # an explicit value wins
    config.defaults["test_config.level"] = 0.5
    assert config.get("test_config.level") == 0.5
    config.reset()
    assert config.get("test_config.level") == 0.25


def test_registering_again_with_the_same_value_is_allowed_another_is_refused():
    config.register({"test_config.twice": 1})
    config.register({"test_config.twice": 1})
    with pytest.raises(ValueError, match="already registered"):
        config.register({"test_config.twice": 2})


def test_names_must_be_dotted_and_known():
    with pytest.raises(ValueError, match="dotted"):
        config.register({"nodot": 1})
    with pytest.raises(KeyError, match="no default named 'test_config.absent'"):
        config.get("test_config.absent")


def test_the_diagnosis_reads_its_level_from_the_table():
    import rigtools.diagnosis.engine  # noqa: F401  (registers the diagnosis's defaults)
    assert config.defaults["diagnosis.alpha"] == 1e-3
    assert config.defaults["diagnosis.min_reduction"] == 0.05
