import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))


import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _restore_defaults():
    """Every test starts from the registered named defaults (python-control's ``editsdefaults``)."""
    yield
    from rigtools import config
    config.reset()
