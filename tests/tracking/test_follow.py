"""Following the object: each frame searched around the last frame's object, the whole frame
as the fallback (``fcgrasp.tracking.frames``)."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from fcgrasp.images.pipeline import contour_from_array
from fcgrasp.shapes import ellipse
from fcgrasp.tracking.frames import (FOLLOW_AREA, FOLLOW_GUARD, FOLLOW_MARGIN, FOLLOW_MOTION,
                                     FOLLOW_STRIDE, FRAME_NODES, Followed, kept_in_region,
                                     search_region, track_frames)
from common import MU
from rendering import render_photo, render_silhouette

SHAPE = (240, 320)  # rows, cols: the object is a small part of the frame
WHOLE = (0, 0, SHAPE[1], SHAPE[0])
#: The region's segmentation and the whole frame's may decide an edge pixel differently.
PIXEL = 1.0


def _ellipse(k, jump_at=None, jump=(0.0, 0.0)):
    """Frame k's object: sliding right and turning, optionally jumping at frame ``jump_at``."""
    cx, cy = 110.0 + 3.0 * k, 120.0 + 1.0 * k
    if jump_at is not None and k >= jump_at:
        cx, cy = cx + jump[0], cy + jump[1]
    return ellipse(34.0 - 0.4 * k, 21.0 + 0.3 * k, center=(cx, cy), angle=0.3 + 0.05 * k)


def _video(kind, n=10, **jump):
    if kind == "photo":
        return [render_photo(_ellipse(k, **jump), SHAPE, colour=(60, 50, 140), seed=k)
                for k in range(n)]
    return [render_silhouette(_ellipse(k, **jump), SHAPE) for k in range(n)]


def _gap(a, b):
    """Largest distance from a point of either contour to the other (pixels)."""
    pa, pb = a.sample(2048), b.sample(2048)
    return max(cKDTree(pb).query(pa)[0].max(), cKDTree(pa).query(pb)[0].max())


def _whole_frame(frames, harmonics):
    return [contour_from_array(f, harmonics=harmonics, nodes=FRAME_NODES).contour for f in frames]


@pytest.mark.parametrize("kind", ["photo", "silhouette"])
def test_the_followed_object_is_the_whole_frame_s(kind):
    frames = _video(kind)
    results = list(track_frames(frames, mu=MU))
    assert all(r.ok for r in results), [r.error for r in results]
    # the first frames of the chains are whole; each later one is searched around the
    # object of the frame a stride before (a chain's second frame may not: its region knows
    # no motion yet, and this object moves 4 px a frame, a stride's move at the margin)
    assert FOLLOW_STRIDE == 2
    assert [r.searched for r in results[:2]] == [WHOLE, WHOLE]
    regions = [r.searched for r in results[4:]]
    assert all(reg != WHOLE for reg in regions), regions  # searched in a region, not the frame
    whole = _whole_frame(frames, results[0].track.contour.harmonics)
    for r, c in zip(results, whole):
        gap = _gap(r.track.contour, c)
        assert gap <= PIXEL, f"frame {r.index}: {gap:.2f} px from the whole frame's contour"
        # and the region held the object with room to spare
        x0, y0, x1, y1 = r.searched
        p = r.track.contour.sample(512)
        assert p[:, 0].min() > x0 and p[:, 0].max() < x1 - 1
        assert p[:, 1].min() > y0 and p[:, 1].max() < y1 - 1


@pytest.mark.parametrize("jump", [(150.0, -40.0), (30.0, 25.0)])
def test_an_object_that_leaves_the_region_is_found_by_the_whole_frame(jump):
    """At frame 4 the object jumps: out of the region (150, -40 px) or across its edge (30, 25)."""
    frames = _video("photo", n=10, jump_at=4, jump=jump)
    results = list(track_frames(frames, mu=MU))
    assert all(r.ok for r in results), [r.error for r in results]
    assert results[2].searched != WHOLE and results[3].searched != WHOLE
    # the fallback: in both chains, frame 4 searched around frame 2's object, 5 around 3's
    assert results[4].searched == WHOLE and results[5].searched == WHOLE
    # following again once the motion is the object's (the jump widens the regions of
    # frames 6 and 7, drawn from 4 and 5)
    assert results[8].searched != WHOLE and results[9].searched != WHOLE
    whole = _whole_frame(frames, results[0].track.contour.harmonics)
    for r, c in zip(results, whole):
        assert _gap(r.track.contour, c) <= PIXEL, r.index
    # the jumped object is where it was drawn, not in the region of the frame before
    centre = results[4].track.contour.center
    np.testing.assert_allclose(centre, _ellipse(4, jump_at=4, jump=jump).center, atol=PIXEL)


def test_a_frame_without_the_object_and_the_frame_after():
    frames = _video("photo", n=6)
    frames[2] = render_photo(_ellipse(2), SHAPE, seed=2, colour=(60, 50, 140))
    frames[2][:] = frames[2][0, 0]  # blank: no object
    results = list(track_frames(frames, mu=MU))
    assert not results[2].ok and "no object" in results[2].error
    assert results[2].searched == WHOLE  # not found in the region, nor in the frame
    assert results[3].ok and results[3].searched != WHOLE  # around frame 1's object
    assert results[4].ok and results[4].searched == WHOLE  # nothing to follow from
    assert results[5].searched != WHOLE


def test_results_do_not_depend_on_the_threads():
    frames = _video("photo", n=8, jump_at=5, jump=(80.0, 0.0))
    runs = [list(track_frames(frames, mu=MU, workers=w)) for w in (1, 2, 1)]
    for other in runs[1:]:
        for a, b in zip(runs[0], other):
            assert a.searched == b.searched
            np.testing.assert_array_equal(a.track.contour.coefficients,
                                          b.track.contour.coefficients)
            np.testing.assert_array_equal(a.track.points, b.track.points)


def test_follow_off_segments_every_frame_whole():
    frames = _video("silhouette", n=4)
    off = list(track_frames(frames, mu=MU, follow=False, workers=2))
    assert [r.searched for r in off] == [WHOLE] * 4
    with pytest.raises(ValueError, match="follow"):
        next(track_frames(frames, mu=MU, follow="yes"))


def _followed(box, area=1000, motion=0.0, silhouette=True):
    x0, y0, x1, y1 = box
    return Followed(box=box, area=area, centroid=np.array([(x0 + x1) / 2, (y0 + y1) / 2]),
                    motion=motion, silhouette=silhouette)


def test_the_region_grows_with_the_motion_and_stays_in_the_image():
    still = _followed((100, 80, 160, 120))
    m = FOLLOW_MARGIN
    assert search_region(still, SHAPE) == (100 - m, 80 - m, 160 + m, 120 + m)
    moving = _followed((100, 80, 160, 120), motion=5.0)
    m = int(np.ceil(FOLLOW_MARGIN + FOLLOW_MOTION * 5.0))
    assert search_region(moving, SHAPE) == (100 - m, 80 - m, 160 + m, 120 + m)
    photo = search_region(_followed((100, 80, 160, 120), silhouette=False), SHAPE)
    assert photo[0] < 100 - FOLLOW_MARGIN and photo[2] - photo[0] > 60 + 2 * FOLLOW_MARGIN
    assert search_region(_followed((2, 3, 50, 60)), SHAPE)[:2] == (0, 0)  # clipped
    assert search_region(_followed((2, 3, 318, 238)), SHAPE) is None  # the whole image


def test_what_the_region_s_object_must_satisfy():
    last = _followed((100, 80, 160, 120), area=1800, motion=2.0)
    region = search_region(last, SHAPE)
    assert kept_in_region(_followed((103, 81, 163, 121), area=1850), last, region, SHAPE) is None
    g = FOLLOW_GUARD
    edge = _followed((region[0] + g - 1, 81, 150, 121), area=1800)
    assert "edge" in kept_in_region(edge, last, region, SHAPE)
    big = _followed((100, 80, 160, 120), area=int(1800 * (1 + FOLLOW_AREA)) + 1)
    assert "area" in kept_in_region(big, last, region, SHAPE)
    far = Followed(box=(100, 80, 160, 120), area=1800, motion=0.0, silhouette=True,
                   centroid=last.centroid + [FOLLOW_MARGIN + FOLLOW_MOTION * 2.0, 0.0])
    assert "moved" in kept_in_region(far, last, region, SHAPE)
    # a side of the region on the image's frame is no edge of the search
    corner = _followed((0, 0, 40, 30), area=900)
    assert kept_in_region(corner, corner, search_region(corner, SHAPE), SHAPE) is None


def test_the_first_frame_with_an_object_chooses_the_harmonics_for_all():
    """Frames read before the choice is known segment at once and fit with it (any threads)."""
    frames = _video("photo", n=7)
    frames[0] = frames[0].copy()
    frames[0][:] = frames[0][0, 0]  # blank: frame 1 is the first with an object
    chosen = contour_from_array(frames[1], nodes=FRAME_NODES).contour.harmonics  # synth's
    for workers in (1, 2):
        results = list(track_frames(frames, mu=MU, workers=workers))
        assert not results[0].ok and all(r.ok for r in results[1:])
        assert [r.track.contour.harmonics for r in results[1:]] == [chosen] * 6



def test_frames_without_an_object_each_wait_for_one_stage(monkeypatch):
    """Before the first object, a frame waits for the stage of the frame before it only: a
    long run of empty frames costs the same per frame (counted, not timed)."""
    import fcgrasp.tracking.frames as frames_module

    frames = _video("photo", n=3)
    blank = frames[0].copy()
    blank[:] = blank[0, 0]
    chosen = contour_from_array(frames[0], nodes=FRAME_NODES).contour.harmonics
    calls = []
    real = frames_module._value
    monkeypatch.setattr(frames_module, "_value", lambda p: calls.append(1) or real(p))
    for empty in (20, 40):
        calls.clear()
        results = list(track_frames([blank] * empty + frames, mu=MU, workers=2))
        assert [r.ok for r in results] == [False] * empty + [True] * 3
        assert [r.track.contour.harmonics for r in results[empty:]] == [chosen] * 3
        # each frame: its chain's last stage, the frame before's, its own result
        assert len(calls) <= 3 * (empty + 3)

def test_followed_reads_the_mask_in_the_searched_region_as_in_the_whole_image():
    from types import SimpleNamespace

    from fcgrasp.images.photo import segment_photo

    frame = _video("photo", n=1)[0]
    for roi in (None, (40, 60, 200, 190)):
        seg = segment_photo(frame, roi=roi)
        got = Followed.of(seg)
        rows, cols = np.nonzero(seg.mask)  # the whole image's pixels, independently
        assert got.box == (cols.min(), rows.min(), cols.max() + 1, rows.max() + 1)
        assert got.area == rows.size
        np.testing.assert_allclose(got.centroid, [cols.mean(), rows.mean()], rtol=0, atol=1e-9)
        # without a searched region, the whole mask
        bare = Followed.of(SimpleNamespace(mask=seg.mask, method=seg.method), got)
        assert (bare.box, bare.area, bare.motion) == (got.box, got.area, 0.0)
