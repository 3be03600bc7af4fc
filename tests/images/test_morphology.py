"""The shift-based morphology against SciPy's, bit for bit."""

import numpy as np
import pytest
from scipy import ndimage

from fcgrasp.images.morphology import dilate, erode, opening


def _masks():
    rng = np.random.default_rng(7)
    out = [rng.random((37, 53)) < p for p in (0.2, 0.5, 0.8, 0.97)]
    blob = ndimage.gaussian_filter(rng.normal(size=(64, 48)), 3) > 0.0  # touches the border
    out += [blob, np.ones((9, 11), bool), np.zeros((9, 11), bool), np.eye(12, dtype=bool)]
    return out


@pytest.mark.parametrize("iterations", [0, 1, 2, 4])
def test_the_same_sets_as_scipy(iterations):
    for m in _masks():
        if iterations:
            np.testing.assert_array_equal(erode(m, iterations),
                                          ndimage.binary_erosion(m, iterations=iterations))
            np.testing.assert_array_equal(dilate(m, iterations),
                                          ndimage.binary_dilation(m, iterations=iterations))
            np.testing.assert_array_equal(opening(m, iterations),
                                          ndimage.binary_opening(m, iterations=iterations))
        else:  # no step: the mask itself, as a new array
            for f in (erode, dilate, opening):
                out = f(m, 0)
                np.testing.assert_array_equal(out, m)
                assert out is not m


def test_the_input_is_not_changed_and_bad_arguments_are_named():
    m = _masks()[1]
    keep = m.copy()
    erode(m, 2), dilate(m, 2)
    np.testing.assert_array_equal(m, keep)
    with pytest.raises(ValueError, match="iterations"):
        erode(m, -1)
    with pytest.raises(ValueError, match="iterations"):
        dilate(m, 1.5)
    with pytest.raises(ValueError, match="mask"):
        opening(np.zeros(5, bool))
