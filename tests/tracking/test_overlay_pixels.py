"""The overlay's outline (``fcgrasp.plots.raster``) is skimage's polygon perimeter, pixel for pixel."""

import numpy as np
import pytest
from skimage.draw import polygon_perimeter

from fcgrasp.plots.raster import _outline_pixels
from fcgrasp.shapes import ellipse, rounded_rectangle_outline
from fcgrasp import Contour

SHAPE = (120, 160)


def _cases():
    rng = np.random.default_rng(3)
    out = []
    for _ in range(40):  # in view, across the frame, wholly outside
        c = ellipse(rng.uniform(2.0, 90.0), rng.uniform(2.0, 90.0),
                    center=rng.uniform(-40.0, 200.0, 2), angle=rng.uniform(0.0, 3.0))
        out += [c.sample(n) for n in (int(max(64, c.length)), 9, 33)]  # a pixel apart, and sparse
    phone = Contour.from_points(rounded_rectangle_outline(50.0, 90.0, 9.0, n=400) + (80.0, 60.0),
                                harmonics=32)
    out.append(phone.sample(300))
    return out


@pytest.mark.parametrize("k", range(len(_cases())))
def test_the_same_pixels_as_polygon_perimeter(k):
    pts = _cases()[k]
    r, c = polygon_perimeter(pts[:, 1].round(), pts[:, 0].round(), shape=SHAPE, clip=False)
    ok = (r >= 0) & (r < SHAPE[0]) & (c >= 0) & (c < SHAPE[1])
    expected = set(zip(r[ok].tolist(), c[ok].tolist()))
    rr, cc = _outline_pixels(pts[:, 0], pts[:, 1], SHAPE)
    assert set(zip(rr.tolist(), cc.tolist())) == expected
    assert ((rr >= 0) & (rr < SHAPE[0]) & (cc >= 0) & (cc < SHAPE[1])).all()
