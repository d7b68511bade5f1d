"""The normalised fit of thesis eq. (4.19) (rigtools.fit): closed forms and refusals."""
import numpy as np
import pytest

from rigtools.fit import fit_percent


def test_closed_forms():
    y = np.array([1.0, 2.0, 3.0, 4.0])
    assert fit_percent(y, y) == 100.0
    assert fit_percent(y, np.full(4, 2.5)) == pytest.approx(0.0, abs=1e-12)   # the mean
    # ||y - y_hat|| = 1, ||y - mean|| = sqrt(5): 100 (1 - 1/sqrt(5))
    assert fit_percent(y, y + np.array([1.0, 0, 0, 0])) == pytest.approx(100 * (1 - 1 / np.sqrt(5)), rel=1e-12)
    assert fit_percent(y, -y) < 0  # worse than the mean
    assert fit_percent(y[:, None], y) == 100.0  # shapes are flattened


@pytest.mark.parametrize("y, y_hat, match", [
    ([1.0, 2.0], [1.0], "2 values but y_hat has 1"),
    ([1.0], [1.0], "at least two values"),
    ([2.0, 2.0, 2.0], [1.0, 2.0, 3.0], "constant"),
])
def test_refusals(y, y_hat, match):
    with pytest.raises(ValueError, match=match):
        fit_percent(y, y_hat)
