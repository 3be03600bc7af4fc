"""The cross-section a gripper closes on, with depth (fcgrasp.images.section)."""

import numpy as np
import pytest

from fcgrasp.images.section import grasp_section

ROWS, COLS = 240, 320


def _standing_box(top_height=40.0):
    """A box standing up seen in perspective: its top face (rows 50-99) at ``top_height``
    and, below it in the image, the wall facing the camera (rows 100-129) falling
    linearly to the table (heights in noise levels)."""
    mask = np.zeros((ROWS, COLS), dtype=bool)
    mask[50:130, 100:200] = True
    height = np.zeros((ROWS, COLS))
    height[50:100, 100:200] = top_height
    rows = np.arange(100, 130)
    height[100:130, 100:200] = (top_height * (130 - rows) / 30.0)[:, None]
    return mask, height


def test_grasp_section_of_a_box_standing_up_is_its_top_and_upper_walls():
    mask, height = _standing_box(40.0)
    cut, unfilled, level = grasp_section(mask, mask, height, 8.0)
    assert level == pytest.approx(20.0)   # half of the top's height
    # the wall reaches 20 at row 115 exactly: rows 50..115 (heights >= 20) are the section
    expected = np.zeros_like(mask)
    expected[50:116, 100:200] = True
    assert np.array_equal(cut, expected) and np.array_equal(unfilled, expected)


def test_grasp_section_keeps_lying_cylinders_flat_objects_and_unknown_depth():
    # a cylinder of radius 20 lying along the rows: its surface is r + sqrt(r^2 - x^2),
    # at least r (half its top) across its whole width, so the section is all of it
    mask = np.zeros((ROWS, COLS), dtype=bool)
    mask[40:200, 140:181] = True
    x = np.arange(140, 181) - 160.0
    height = np.zeros((ROWS, COLS))
    height[40:200, 140:181] = 20.0 + np.sqrt(np.clip(400.0 - x * x, 0.0, None))[None, :]
    cut, _, level = grasp_section(mask, mask, height, 8.0)
    assert level == pytest.approx(20.0, rel=1e-3) and np.array_equal(cut, mask)
    # flat at the depth's resolution (half its height within the threshold): the whole mask
    box, tall = _standing_box(14.0)
    cut, _, level = grasp_section(box, box, tall, 8.0)
    assert level is None and np.array_equal(cut, box)
    # pixels of unknown depth are kept; a hole stays a hole in `unfilled`
    box, tall = _standing_box(40.0)
    tall[112:123, 100:200] = np.nan       # a band of the wall without depth
    ring = box.copy()
    ring[60:80, 130:160] = False          # a hole through the top face
    cut, unfilled, _ = grasp_section(box, ring, tall, 8.0)
    assert cut[122, 150] and not cut[123, 150] and cut[70, 145] and not unfilled[70, 145]

