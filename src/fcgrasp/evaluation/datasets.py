"""The whole pipeline (image -> contour -> grasp) run over a folder of real images.

``evaluate_cornell`` scores the top grasp of every Cornell photo with the
rectangle metric (:mod:`fcgrasp.evaluation.rectangles`); ``evaluate_silhouettes``
reports the fraction of silhouettes with a force-closure grasp. Neither data
set is shipped: point them at a folder (see ``../shared/data/README.md``).
"""

from __future__ import annotations

import functools
import glob
import os
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from .. import checks
from ..io.images import read_color_image
from ..images.photo import COLOUR_THRESHOLD, HEIGHT_THRESHOLD, check_thresholds
from ..images.pipeline import contour_from_image, hole_contours
from ..images.section import GRASP_HEIGHT
from ..io.jsonsafe import finite_json
from ..io.progress import Progress
from ..gripper import Gripper
from ..synthesis import synthesize
from ..synthesis.choice import grasp_for_gripper
from ..synthesis.holes import with_holes
from .baseline import principal_axis_rectangle
from .rectangles import read_rectangles, rectangle_match

__all__ = ["ImageResult", "CornellReport", "SilhouetteReport", "evaluate_cornell",
           "evaluate_silhouettes", "bootstrap_interval"]

#: Resamples of the bootstrap intervals (fixed seed: the same report every run).
BOOTSTRAP = 2000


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
    baseline_correct : bool or None
        Cornell only: the principal-axis baseline on the same mask
        (:mod:`fcgrasp.evaluation.baseline`) by the same metric.
    executable : bool or None
        The gripper can execute the grasp.
    kind : str or None
        ``"external"``, ``"rim"`` or ``"internal"`` (with holes).
    lift_force : float or None
        Grip force per unit weight that lifts the object with it.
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
    baseline_correct: bool | None = None
    executable: bool | None = None
    lift_force: float | None = None
    kind: str | None = None


@dataclass(frozen=True)
class CornellReport:
    """The rectangle-metric evaluation of a Cornell folder."""

    images: tuple = field(repr=False)
    success_rate: float
    force_closure_rate: float
    median_ms: float
    max_ms: float
    settings: dict
    baseline_rate: float = float("nan")
    success_interval: tuple = (float("nan"), float("nan"))
    baseline_interval: tuple = (float("nan"), float("nan"))
    difference_interval: tuple = (float("nan"), float("nan"))

    def to_dict(self) -> dict:
        """JSON-ready: a value that is not there (NaN) is ``None``."""
        return finite_json({
            "success_rate": self.success_rate, "baseline_rate": self.baseline_rate,
            "success_interval_95": list(self.success_interval),
            "baseline_interval_95": list(self.baseline_interval),
            "difference_interval_95": list(self.difference_interval),
            "force_closure_rate": self.force_closure_rate,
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


def bootstrap_interval(values, *, paired=None, resamples: int = BOOTSTRAP,
                       seed: int = 0) -> tuple[float, float]:
    """95% percentile-bootstrap interval of a mean over images (of ``values - paired``).

    Parameters
    ----------
    values : array_like of shape (N,)
        Per-image scores (``0``/``1``).
    paired : array_like of shape (N,), optional
        The other method's scores on the same images: the interval is then
        that of the difference of the two means, resampling images.

    Returns
    -------
    (low, high) : tuple of float
    """
    v = np.asarray(values, dtype=float)
    if paired is not None:
        v = v - np.asarray(paired, dtype=float)
    if v.size == 0:
        return (float("nan"), float("nan"))
    rng = np.random.default_rng(seed)
    means = v[rng.integers(0, v.size, size=(int(resamples), v.size))].mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return (float(lo), float(hi))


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


def _map(one, files, runner, bar) -> list:
    """``[one(path) for path in files]``, through ``runner`` if given, counted on ``bar``."""
    try:
        if runner is not None:
            return list(runner(one, files, lambda n: bar.update(n)))
        out = []
        for path in files:
            bar.update(note=os.path.basename(path))
            out.append(one(path))
        return out
    finally:
        bar.close()


def _cornell_image(path, *, mu, gripper, rank, use_depth, figures, thresholds,
                   holes) -> ImageResult:
    """One Cornell photo of :func:`evaluate_cornell`."""
    name = os.path.basename(path)[:-5]
    labels_path = path[:-5] + "cpos.txt"
    t0 = time.perf_counter()
    try:
        labels = read_rectangles(labels_path)
        if labels.shape[0] == 0:
            raise ValueError(f"labels: no positive rectangle in {labels_path}")
        depth = path[:-5] + "d.tiff"
        depth = depth if use_depth and os.path.isfile(depth) else None
        traced = contour_from_image(path, depth=depth, **thresholds)
        g = grasp_for_gripper(traced.contour, mu=mu, gripper=gripper, rank=rank)
        if holes:
            g = with_holes(g, hole_contours(traced, min_width=gripper.width), gripper=gripper)
        elapsed = (time.perf_counter() - t0) * 1e3
    except (ValueError, OSError) as exc:
        return ImageResult(name=name, force_closure=False, status="error", correct=False,
                           baseline_correct=False, error=str(exc),
                           elapsed_ms=(time.perf_counter() - t0) * 1e3)
    inner = hasattr(g, "curves")   # a grasp across a rim or in a hole
    rect = gripper.rectangle(*g.points) if inner else g.execution.rectangle
    ok, iou, ang = rectangle_match(rect, labels)
    ok = bool(ok and g.force_closure)
    base = bool(rectangle_match(principal_axis_rectangle(traced.mask, gripper), labels)[0])
    _write_figure(figures, name, path, g, traced,
                  f"{name}: {'correct' if ok else 'wrong'}, IoU {iou:.2f}, "
                  f"angle {ang:.0f} deg, m = {g.quality:.2f}", labels=labels, rectangle=rect)
    return ImageResult(
        name=name, force_closure=g.force_closure, status=g.status, quality=g.quality,
        opening=g.opening, harmonics=traced.contour.harmonics,
        n_objects=traced.n_objects, segmentation=traced.method, elapsed_ms=elapsed,
        correct=ok, iou=float(iou), angle_deg=float(ang), baseline_correct=base,
        executable=bool(g.force_closure) if inner else g.execution.executable,
        lift_force=None if inner else float(g.execution.lift_force),
        kind=g.kind if inner else "external")

def evaluate_cornell(folder, *, mu: float = 0.364, gripper: Gripper | None = None,
                     rank: str = "lift", holes: bool = True, use_depth: bool = True,
                     figures=None,
                     progress: bool | None = None, height_threshold: float = HEIGHT_THRESHOLD,
                     colour_threshold: float = COLOUR_THRESHOLD,
                     grasp_height: float = GRASP_HEIGHT, runner=None) -> CornellReport:
    """Run the pipeline on every ``pcdNNNNr.png`` of a Cornell folder and score it.

    Each photo is segmented, fitted, and grasped as ``fcgrasp synth`` does for
    an image with a gripper (:func:`~fcgrasp.synthesis.choice.grasp_for_gripper`,
    the same policy); the principal-axis baseline runs on the same mask in the
    same loop (:func:`~fcgrasp.evaluation.baseline.principal_axis_rectangle`).

    Parameters
    ----------
    folder : str or path-like
        With ``pcdNNNNr.png`` photos, ``pcdNNNNcpos.txt`` labels and, for
        ``use_depth``, ``pcdNNNNd.tiff`` depth images.
    mu : float
    gripper : Gripper, optional
        Default: ``Gripper.named("cornell")`` (100 px opening, 20 px jaws, 8 px
        clearance; ``"cornell-crops"`` for the crops).
    rank : {"lift", "quality"}
        The grasp choice (:mod:`fcgrasp.synthesis.choice`).
    holes : bool
        Also grasp across the rims of holes the gripper's pads can enter, and
        inside them, as ``fcgrasp synth --holes`` (:func:`~fcgrasp.synthesis.holes.with_holes`).
    use_depth : bool
        Add the depth cue (``pcdNNNNd.tiff``, where present) to the segmentation.
    figures : str or path-like, optional
        Folder for per-image overlays.
    progress : bool, optional
        Progress bar on standard error (default: when it is a terminal).
    height_threshold, colour_threshold : float
        The segmentation's thresholds (:func:`~fcgrasp.images.photo.segment_photo`).
    grasp_height : float
        With depth: the fraction of an object's height it is traced at, where the
        gripper closes (:func:`~fcgrasp.images.section.grasp_section`).
    runner : callable, optional
        ``runner(function, paths, done)`` returns ``[function(p) for p in paths]``, calling
        ``done(n)`` as results come (e.g. on Dask: :func:`fcgrasp.batch.engine.map_ordered`);
        default a loop in this process.

    Returns
    -------
    CornellReport
        A photo counts as correct when its grasp is force closure, executable by
        the gripper, and the gripper's rectangle (:meth:`Gripper.rectangle`) is
        within 30 degrees and IoU > 0.25 of a positive label; the baseline's
        rectangle by the same test. Rates come with 95% bootstrap intervals over
        photos, and the interval of fcgrasp's rate minus the baseline's.
    """
    checks.positive(mu, "mu")
    gripper = Gripper.named("cornell") if gripper is None else gripper
    checks.instance(gripper, "gripper", Gripper)
    checks.boolean(use_depth, "use_depth")
    check_thresholds(height_threshold=height_threshold, colour_threshold=colour_threshold)
    checks.in_range(grasp_height, "grasp_height", 0.0, 1.0)
    files = _check_folder(folder, "pcd*r.png", "Cornell photos")
    if figures is not None:
        os.makedirs(figures, exist_ok=True)
    one = functools.partial(_cornell_image, mu=mu, gripper=gripper, rank=rank,
                            use_depth=use_depth, figures=figures, holes=holes,
                            thresholds={"height_threshold": height_threshold,
                                        "colour_threshold": colour_threshold,
                                        "grasp_height": grasp_height})
    results = _map(one, files, runner, Progress(len(files), label="cornell", unit="photos",
                                                enabled=progress))
    times = np.array([r.elapsed_ms for r in results if r.error is None] or [np.nan])
    ours = np.array([bool(r.correct) for r in results])
    base = np.array([bool(r.baseline_correct) for r in results])
    return CornellReport(
        images=tuple(results), success_rate=float(ours.mean()),
        force_closure_rate=float(np.mean([r.force_closure for r in results])),
        median_ms=float(np.median(times)), max_ms=float(np.max(times)),
        settings={"mu": mu, "gripper": gripper.to_dict(), "rank": rank, "holes": holes,
                  "use_depth": use_depth, "height_threshold": height_threshold,
                  "colour_threshold": colour_threshold, "grasp_height": grasp_height},
        baseline_rate=float(base.mean()), success_interval=bootstrap_interval(ours),
        baseline_interval=bootstrap_interval(base),
        difference_interval=bootstrap_interval(ours, paired=base))


def _silhouette_image(path, *, mu, gripper, rank, figures, holes) -> ImageResult:
    """One silhouette of :func:`evaluate_silhouettes`."""
    name = os.path.splitext(os.path.basename(path))[0]
    t0 = time.perf_counter()
    try:
        traced = contour_from_image(path)
        g = (synthesize(traced.contour, mu=mu) if gripper is None else
             grasp_for_gripper(traced.contour, mu=mu, gripper=gripper, rank=rank))
        if holes:
            width = 0.0 if gripper is None else gripper.width
            g = with_holes(g, hole_contours(traced, min_width=width), gripper=gripper)
    except (ValueError, OSError) as exc:
        return ImageResult(name=name, force_closure=False, status="error", error=str(exc),
                           elapsed_ms=(time.perf_counter() - t0) * 1e3)
    inner = hasattr(g, "curves")   # a grasp across a rim or in a hole
    ex = None if inner else g.execution
    elapsed = (time.perf_counter() - t0) * 1e3
    _write_figure(figures, name, path, g, traced, None)
    return ImageResult(
        name=name, force_closure=g.force_closure, status=g.status, quality=g.quality,
        opening=g.opening, harmonics=g.contour.harmonics, n_objects=traced.n_objects,
        segmentation=traced.method, elapsed_ms=elapsed,
        error=None if g.force_closure else g.reason,
        executable=(bool(g.force_closure) if inner and gripper is not None else
                    None if ex is None else ex.executable),
        lift_force=None if ex is None else float(ex.lift_force),
        kind=g.kind if inner else "external")


def evaluate_silhouettes(folder, *, mu: float = 0.364, gripper: Gripper | None = None,
                         rank: str = "lift", holes: bool = True, figures=None,
                         progress: bool | None = None, runner=None) -> SilhouetteReport:
    """Run the pipeline on every image of a folder of silhouettes (GIF/PNG).

    Parameters
    ----------
    folder : str or path-like
    mu : float
    gripper : Gripper, optional
        With a gripper (e.g. ``Gripper.fingertips(radius=3)``), the grasp it can
        execute (:func:`~fcgrasp.synthesis.choice.grasp_for_gripper`, as ``synth``
        chooses for an image); without, the best grasp by quality.
    rank : {"lift", "quality"}
        With a gripper: the grasp choice.
    holes : bool
        Also grasp across the rims of the silhouette's holes (those the gripper's
        fingers can enter) and inside them, as :func:`evaluate_cornell`.
    figures : str or path-like, optional
    progress : bool, optional
    runner : callable, optional
        As in :func:`evaluate_cornell`.

    Returns
    -------
    SilhouetteReport
        Per image: force closure (and executable, with a gripper), status,
        harmonics chosen, time, or the reason it failed.
    """
    checks.positive(mu, "mu")
    if gripper is not None:
        checks.instance(gripper, "gripper", Gripper)
    files = [f for f in _check_folder(folder, "*", "silhouettes")
             if os.path.splitext(f)[1].lower() in (".gif", ".png", ".bmp", ".tif", ".tiff")]
    if not files:
        raise ValueError(f"DIR: no silhouettes (gif/png/bmp/tif) in {os.fspath(folder)!r}")
    if figures is not None:
        os.makedirs(figures, exist_ok=True)
    checks.boolean(holes, "holes")
    one = functools.partial(_silhouette_image, mu=mu, gripper=gripper, rank=rank,
                            figures=figures, holes=holes)
    results = _map(one, files, runner, Progress(len(files), label="silhouettes",
                                                unit="images", enabled=progress))
    times = np.array([r.elapsed_ms for r in results if r.status != "error"] or [np.nan])
    settings = {"mu": mu, "holes": holes}
    if gripper is not None:
        settings.update(gripper=gripper.to_dict(), rank=rank)
    return SilhouetteReport(
        images=tuple(results), force_closure_rate=float(np.mean([r.force_closure
                                                                 for r in results])),
        median_ms=float(np.median(times)), max_ms=float(np.max(times)),
        settings=settings)
