"""The seeded watershed's pieces (``fcgrasp.images.refine``)."""

import numpy as np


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
