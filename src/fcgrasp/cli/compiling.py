"""The first run compiles the kernels: say so before it starts, and keep it out of the timings.

The check is :func:`fcgrasp._kernels.cache.cold_kernels`; this module prints the
one line. The grasp's own time is then measured again on the compiled kernels
(see :mod:`fcgrasp.cli.synth`) and the difference reported as ``compile_ms``.
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import sys

from .._kernels.cache import cold_kernels

__all__ = ["compile_notice", "warm_up_image"]

#: The widest gripper (pixels) :func:`warm_up_image` draws its ring for.
WARM_UP_WIDTH = 16.0


def compile_notice(command: str, stream=None) -> bool:
    """Print one line on ``stream`` (standard error) if ``command`` is about to compile kernels.

    Returns
    -------
    bool
        Whether it will compile (the kernels' cache is cold).
    """
    cold = cold_kernels(command)
    if cold:
        stream = sys.stderr if stream is None else stream
        print("fcgrasp: compiling the kernels for their first run (20 s to a few minutes, once; "
              "later runs load them from the cache)", file=stream, flush=True)
    return bool(cold)


def warm_up_image(*, mu: float, gripper=None, holes: bool = False) -> None:
    """Run the image pipeline once on a drawn photo of a ring, so that its kernels compile
    before the first real image is timed: the segmentation's and the tracing's (masks), the
    gripper's fit (pads) and, with ``holes``, the grasp across the rim (two curves).

    The ring's hole is twice the gripper's width across its radius, wide enough for a jaw
    with its clearance and body (or a fingertip) to enter, so the rim's kernels run; a
    gripper wider than :data:`WARM_UP_WIDTH` pixels is scaled down to it (the kernels are
    the same at any size; the photo stays about 160 pixels wide).
    """
    import numpy as np

    from ..images.pipeline import contour_from_array, hole_contours

    w = WARM_UP_WIDTH
    if gripper is not None:
        if gripper.width > WARM_UP_WIDTH:
            gripper = gripper.scaled(WARM_UP_WIDTH / gripper.width)
        w = max(float(gripper.width), 4.0)
    n = int(10 * w)
    yy, xx = np.mgrid[:n, :n]
    r = np.hypot(xx - 0.5 * n, yy - 0.5 * n)
    photo = np.full((n, n, 3), 235, dtype=np.uint8)
    photo[(r > 2 * w) & (r < 4 * w)] = (70, 60, 50)
    traced = contour_from_array(photo)
    if gripper is None:
        from ..synthesis import synthesize

        grasp = synthesize(traced.contour, mu=mu)
    else:
        from ..synthesis.choice import grasp_for_gripper

        grasp = grasp_for_gripper(traced.contour, mu=mu, gripper=gripper)
    if holes:
        from ..synthesis.holes import with_holes

        with_holes(grasp, hole_contours(traced, min_width=0.0 if gripper is None
                                        else gripper.width), gripper=gripper)
