"""The seeded watershed's pieces (``fcgrasp.images.refine``)."""

import numpy as np
from scipy import ndimage


def test_shadow_like_where_gives_the_same_answer_on_those_pixels():
    from fcgrasp.images.refine import shadow_like

    rng = np.random.default_rng(6)
    paper = rng.random((60, 80)) < 0.5
    rgb = rng.uniform(0, 255, (60, 80, 3))
    rgb[paper] = [200.0, 190.0, 180.0] + rng.normal(0, 2, (int(paper.sum()), 3))
    shade = rng.random((60, 80)) < 0.3
    rgb[shade] = rgb[shade] * 0.7
    where = rng.random((60, 80)) < 0.4
    full = shadow_like(rgb, paper)
    assert full.any() and not full.all()
    part = shadow_like(rgb, paper, where=where)
    np.testing.assert_array_equal(part, full & where)


def test_shadow_like_is_the_test_over_the_channels_as_an_array():
    """The channel-by-channel arithmetic is numpy's over an (N, 3) array, bit for bit."""
    from fcgrasp.images.refine import SHADOW_FLOOR, shadow_like

    rng = np.random.default_rng(7)
    rgb = rng.uniform(0, 255, (50, 70, 3))
    paper = rng.random((50, 70)) < 0.3
    rgb[paper] = [180.0, 200.0, 190.0] + rng.normal(0, 2, (int(paper.sum()), 3))
    rgb[10:30, 10:40] = rgb[10:30, 10:40][..., :1] * [0.8, 0.83, 0.81]  # shade-like
    ref = np.maximum(np.median(rgb[paper], axis=0), 1.0)
    q = rgb / ref
    k = q.mean(axis=2)
    dev = np.abs(q - k[..., None]).max(axis=2)
    qp = q[paper]
    noise = 1.4826 * np.median(np.abs(qp - qp.mean(axis=1)[:, None]).max(axis=1)) + 1e-3
    expected = (k >= SHADOW_FLOOR) & (k < 1.0) & (dev * k < 3.0 * noise)
    assert expected.any()
    np.testing.assert_array_equal(shadow_like(rgb, paper), expected)


def test_the_gradient_of_8_bit_channels_is_the_float64_one():
    """Computed in integers: SciPy's float64 Sobel responses, the same numbers, integers
    below 2^23 (the compiled watershed's levels)."""
    from fcgrasp._kernels.masks import AGE_BITS
    from fcgrasp.images.refine import _squared_gradient

    rng = np.random.default_rng(8)
    for shape in [(40, 60, 3), (33, 21, 1), (9, 9, 2), (1, 7, 3), (5, 1, 3), (1, 1, 3)]:
        img = rng.integers(0, 256, shape).astype(np.uint8)
        img[:4] = 255
        img[4:8, ::2] = 0  # the largest responses: 0 beside 255
        fast = _squared_gradient(img)
        assert fast.dtype == np.int64
        ref = sum(ndimage.sobel(img[..., c].astype(float), axis=0) ** 2
                  + ndimage.sobel(img[..., c].astype(float), axis=1) ** 2
                  for c in range(shape[2]))
        np.testing.assert_array_equal(fast.astype(float), ref)
        np.testing.assert_array_equal(fast.astype(float), _squared_gradient(img.astype(float)))
        assert fast.max() < 2 ** (63 - AGE_BITS)