"""The whole pipeline (image -> contour -> grasp) run over a folder of real images.

``evaluate_cornell`` scores the top grasp of every Cornell photo with the
rectangle metric (:mod:`fcgrasp.evaluation.rectangles`); ``evaluate_silhouettes``
reports the fraction of silhouettes with a force-closure grasp. Neither data
set is shipped: point them at a folder (see ``../shared/data/README.md``).
"""

from __future__ import annotations

import glob
import os
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from .. import checks
from ..closure.constraints import NearCenter
from ..io.images import read_color_image
from ..images.photo import COLOUR_THRESHOLD, HEIGHT_THRESHOLD, check_thresholds
from ..images.pipeline import contour_from_image
from ..io.jsonsafe import finite_json
from ..io.progress import Progress
from ..synthesis import DEFAULT_STARTS, synthesize
from .rectangles import grasp_rectangle, read_rectangles, rectangle_match

__all__ = ["ImageResult", "CornellReport", "SilhouetteReport", "evaluate_cornell",
           "evaluate_silhouettes", "grasp_near_center"]


@dataclass(frozen=True)
class ImageResult:
    """One image of an evaluation.

    Attributes
    ----------
    name : str
    force_closure : bool
    status : str
        The grasp's status, or ``"error"``.
    quality, opening : float
    harmonics, n_objects : int
    segmentation : str
    elapsed_ms : float
        The whole pipeline: reading, segmentation, fit and synthesis.
    correct : bool or None
        Cornell only: the rectangle metric.
    iou, angle_deg : float or None
        Cornell only: best IoU among labels within the angle, smallest angle difference.
    error : str or None
        Why the image could not be processed.
    """

    name: str
    force_closure: bool
    status: str
    quality: float = float("nan")
    opening: float = float("nan")
    harmonics: int = 0
    n_objects: int = 0
    segmentation: str = ""
    elapsed_ms: float = 0.0
    correct: bool | None = None
    iou: float | None = None
    angle_deg: float | None = None
    error: str | None = None


@dataclass(frozen=True)
class CornellReport:
    """The rectangle-metric evaluation of a Cornell folder."""

    images: tuple = field(repr=False)
    success_rate: float
    force_closure_rate: float
    median_ms: float
    max_ms: float
    settings: dict

    def to_dict(self) -> dict:
        """JSON-ready: a value that is not there (NaN) is ``None``."""
        return finite_json({
            "success_rate": self.success_rate, "force_closure_rate": self.force_closure_rate,
            "median_ms": self.median_ms, "max_ms": self.max_ms, "settings": self.settings,
            "images": [asdict(r) for r in self.images]})


@dataclass(frozen=True)
class SilhouetteReport:
    """Force-closure grasps on a folder of silhouettes."""

    images: tuple = field(repr=False)
    force_closure_rate: float
    median_ms: float
    max_ms: float
    settings: dict

    def to_dict(self) -> dict:
        """JSON-ready: a value that is not there (NaN) is ``None``."""
        return finite_json({
            "force_closure_rate": self.force_closure_rate, "median_ms": self.median_ms,
            "max_ms": self.max_ms, "settings": self.settings,
            "images": [asdict(r) for r in self.images]})


def grasp_near_center(contour, *, mu: float, max_opening=None, center: float = 0.5,
                      quality_tolerance: float = 0.05):
    """The grasp policy of the evaluations: a good grasp near the middle of the object.

    Among force-closure grasps within ``max_opening``, those whose contacts'
    midpoint is within ``center * R`` of the area centroid (a hard
    :class:`~fcgrasp.closure.constraints.NearCenter`); qualities within
    ``quality_tolerance`` tie and the smaller opening wins. Without such a
    grasp, the best one anywhere. ``center = 0`` skips the preference. The
    search is the :data:`~fcgrasp.synthesis.DEFAULT_STARTS` spread starts
    without the shape's seeds: the policy (and its scores) were set on that
    search, and a wider one finds narrower, off-centre grasps that it ranks
    first (the README's sensitivity table).
    """
    if center > 0:
        g = synthesize(contour, mu=mu, max_opening=max_opening, starts=DEFAULT_STARTS,
                       constraints=[NearCenter(max_distance=center * contour.scale)],
                       quality_tolerance=quality_tolerance)
        if g.force_closure:
            return g
    return synthesize(contour, mu=mu, max_opening=max_opening, starts=DEFAULT_STARTS,
                      quality_tolerance=quality_tolerance)


def _write_figure(figures, name, path, grasp, traced, title, *, labels=None, rectangle=None):
    if figures is None or grasp is None:
        return
    from matplotlib.figure import Figure

    from ..plots import plot_overlay, save_figure

    fig = Figure(figsize=(8, 6), layout="constrained")
    ax = fig.subplots()
    plot_overlay(read_color_image(path), grasp, outline=traced.outline, labels=labels,
                 rectangle=rectangle, zoom=labels is not None, ax=ax, title=title)
    save_figure(fig, os.path.join(figures, f"{name}.png"))


def _check_folder(folder, pattern, what):
    folder = os.fspath(folder)
    if not os.path.isdir(folder):
        raise ValueError(f"DIR: no such folder {folder!r}")
    files = sorted(glob.glob(os.path.join(folder, pattern)))
    if not files:
        raise ValueError(f"DIR: no {what} in {folder!r} (expected {pattern})")
    return files


def evaluate_cornell(folder, *, mu: float = 0.364, max_opening: float | None = 100.0,
                     center: float = 0.5, use_depth: bool = True, figures=None,
                     progress: bool | None = None, height_threshold: float = HEIGHT_THRESHOLD,
                     colour_threshold: float = COLOUR_THRESHOLD) -> CornellReport:
    """Run the pipeline on every ``pcdNNNNr.png`` of a Cornell folder and score it.

    Parameters
    ----------
    folder : str or path-like
        With ``pcdNNNNr.png`` photos, ``pcdNNNNcpos.txt`` labels and, for
        ``use_depth``, ``pcdNNNNd.tiff`` depth images.
    mu : float
    max_opening : float, optional
        The gripper's maximal opening, pixels.
    center : float
        See :func:`grasp_near_center`.
    use_depth : bool
        Add the depth cue (``pcdNNNNd.tiff``, where present) to the segmentation.
    figures : str or path-like, optional
        Folder for per-image overlays.
    progress : bool, optional
        Progress bar on standard error (default: when it is a terminal).
    height_threshold, colour_threshold : float
        The segmentation's thresholds (:func:`~fcgrasp.images.photo.segment_photo`).

    Returns
    -------
    CornellReport
        A photo counts as correct when its top grasp is force closure and its
        rectangle (centred on the contacts' midpoint, along the closing
        direction, width = opening, jaw size = the labels' median) is within
        30 degrees and IoU > 0.25 of a positive label.
    """
    checks.positive(mu, "mu")
    if max_opening is not None:
        checks.positive(max_opening, "max_opening")
    checks.non_negative(center, "center")
    checks.boolean(use_depth, "use_depth")
    check_thresholds(height_threshold=height_threshold, colour_threshold=colour_threshold)
    files = _check_folder(folder, "pcd*r.png", "Cornell photos")
    if figures is not None:
        os.makedirs(figures, exist_ok=True)
    bar = Progress(len(files), label="cornell", unit="photos", enabled=progress)
    results = []
    for path in files:
        name = os.path.basename(path)[:-5]
        bar.update(note=name)
        labels_path = path[:-5] + "cpos.txt"
        t0 = time.perf_counter()
        try:
            labels = read_rectangles(labels_path)
            if labels.shape[0] == 0:
                raise ValueError(f"labels: no positive rectangle in {labels_path}")
            depth = path[:-5] + "d.tiff"
            depth = depth if use_depth and os.path.isfile(depth) else None
            traced = contour_from_image(path, depth=depth, height_threshold=height_threshold,
                                        colour_threshold=colour_threshold)
            g = grasp_near_center(traced.contour, mu=mu, max_opening=max_opening, center=center)
            elapsed = (time.perf_counter() - t0) * 1e3
        except (ValueError, OSError) as exc:
            results.append(ImageResult(name=name, force_closure=False, status="error",
                                       correct=False, error=str(exc),
                                       elapsed_ms=(time.perf_counter() - t0) * 1e3))
            continue
        jaw = float(np.median(np.linalg.norm(labels[:, 2] - labels[:, 1], axis=1)))
        rect = grasp_rectangle(g.points[0], g.points[1], jaw)
        ok, iou, ang = rectangle_match(rect, labels)
        ok = bool(ok and g.force_closure)
        results.append(ImageResult(
            name=name, force_closure=g.force_closure, status=g.status, quality=g.quality,
            opening=g.opening, harmonics=g.contour.harmonics, n_objects=traced.n_objects,
            segmentation=traced.method, elapsed_ms=elapsed, correct=ok, iou=float(iou),
            angle_deg=float(ang)))
        _write_figure(figures, name, path, g, traced,
                      f"{name}: {'correct' if ok else 'wrong'}, IoU {iou:.2f}, "
                      f"angle {ang:.0f} deg, m = {g.quality:.2f}", labels=labels, rectangle=rect)
    bar.close()
    times = np.array([r.elapsed_ms for r in results if r.error is None] or [np.nan])
    return CornellReport(
        images=tuple(results), success_rate=float(np.mean([bool(r.correct) for r in results])),
        force_closure_rate=float(np.mean([r.force_closure for r in results])),
        median_ms=float(np.median(times)), max_ms=float(np.max(times)),
        settings={"mu": mu, "max_opening": max_opening, "center": center,
                  "use_depth": use_depth, "height_threshold": height_threshold,
                  "colour_threshold": colour_threshold})


def evaluate_silhouettes(folder, *, mu: float = 0.364, figures=None,
                         progress: bool | None = None) -> SilhouetteReport:
    """Run the pipeline on every image of a folder of silhouettes (GIF/PNG).

    Returns
    -------
    SilhouetteReport
        Per image: force closure, status, harmonics chosen, time, or the
        reason it failed.
    """
    checks.positive(mu, "mu")
    files = [f for f in _check_folder(folder, "*", "silhouettes")
             if os.path.splitext(f)[1].lower() in (".gif", ".png", ".bmp", ".tif", ".tiff")]
    if not files:
        raise ValueError(f"DIR: no silhouettes (gif/png/bmp/tif) in {os.fspath(folder)!r}")
    if figures is not None:
        os.makedirs(figures, exist_ok=True)
    bar = Progress(len(files), label="silhouettes", unit="images", enabled=progress)
    results = []
    for path in files:
        name = os.path.splitext(os.path.basename(path))[0]
        bar.update(note=name)
        t0 = time.perf_counter()
        try:
            traced = contour_from_image(path)
            g = synthesize(traced.contour, mu=mu)
        except (ValueError, OSError) as exc:
            results.append(ImageResult(name=name, force_closure=False, status="error",
                                       error=str(exc),
                                       elapsed_ms=(time.perf_counter() - t0) * 1e3))
            continue
        results.append(ImageResult(
            name=name, force_closure=g.force_closure, status=g.status, quality=g.quality,
            opening=g.opening, harmonics=g.contour.harmonics, n_objects=traced.n_objects,
            segmentation=traced.method, elapsed_ms=(time.perf_counter() - t0) * 1e3,
            error=None if g.force_closure else g.reason))
        _write_figure(figures, name, path, g, traced, None)
    bar.close()
    times = np.array([r.elapsed_ms for r in results if r.status != "error"] or [np.nan])
    return SilhouetteReport(
        images=tuple(results), force_closure_rate=float(np.mean([r.force_closure
                                                                 for r in results])),
        median_ms=float(np.median(times)), max_ms=float(np.max(times)),
        settings={"mu": mu})
