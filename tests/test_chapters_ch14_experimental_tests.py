"""Chapter 14's analysis of a run (rigtools.chapters.ch14_experimental_tests): a planted line and its harmonics."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from rigtools.chapters.ch14_experimental_tests import harmonics

TAU = 2 * math.pi


def test_harmonics_finds_the_line_and_the_rest():
    t = np.arange(6000) * 1e-3
    top = 0.8 * np.sin(TAU * 5 * t) + 0.3 * np.sin(TAU * 15 * t) + 0.4 * np.sin(TAU * 25 * t)
    line, rest = harmonics(SimpleNamespace(time=t, top_true=top), 5.0)
    assert line == pytest.approx(0.8, rel=1e-9)
    assert rest == pytest.approx(math.sqrt((0.3 ** 2 + 0.4 ** 2) / 2), rel=1e-9)
