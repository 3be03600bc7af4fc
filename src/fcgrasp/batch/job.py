"""The per-item job: one input (contour file or photo) to its grasp and its JSON.

This is the work ``fcgrasp synth`` does for each input and ``fcgrasp batch`` for each item,
one function for both (:func:`grasp_item`), so that a batch row holds the same grasp as
``synth`` for that item. :class:`Settings` are the synthesis options (what the command line's
``--mu``, ``--gripper``, ``--avoid``, ... give), :func:`item_payload` the JSON that
``synth --json`` writes.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, field, replace

from ..closure.problem import DEFAULT_TARGET_QUALITY

__all__ = ["Settings", "ItemResult", "grasp_item", "item_payload", "image_report",
           "objects_report", "frame_constraints", "settings_hash", "warm_kernels"]


@dataclass(frozen=True)
class Settings:
    """The synthesis options of one run (the keyword arguments of ``synthesize`` and
    ``grasp_for_gripper``, and of the image pipeline).

    ``constraints`` are the user's (:mod:`fcgrasp.closure.constraints`); an image's frame
    arcs are added per item (:func:`frame_constraints`). ``holes``: an image's grasp may also be
    across a hole's rim or inside it (:func:`fcgrasp.synthesis.holes.with_holes`). With a ``gripper`` the grasp is the
    one it can execute, chosen by ``rank`` (``"auto"``: ``"lift"`` for images, ``"quality"``
    for contour files). ``scale`` (mm per pixel) only adds millimetre fields to the JSON.
    """

    mu: float = 0.364
    start: tuple | None = None
    starts: int | None = None
    law: str = "lm"
    target_quality: float = DEFAULT_TARGET_QUALITY
    max_iter: int | None = None
    constraints: tuple = ()
    gripper: object = None
    rank: str = "auto"
    harmonics: int | None = None
    roi: tuple | None = None
    height_threshold: float | None = None
    colour_threshold: float | None = None
    choice: dict = field(default_factory=dict)  # point / object_rank of the image pipeline
    scale: float | None = None
    holes: bool = False  # also grasps across the rims of an image's holes and inside them

    def with_item(self, *, roi=None, gripper=None) -> Settings:
        """These settings with an item's own ROI or gripper (a manifest's columns)."""
        out = self
        if roi is not None:
            out = replace(out, roi=tuple(roi))
        if gripper is not None:
            out = replace(out, gripper=gripper)
        return out

    def describe(self) -> dict:
        """A JSON-ready description: equal settings, equal description (the resume key)."""
        def plain(value):
            if hasattr(value, "to_dict"):
                return value.to_dict()
            if isinstance(value, (tuple, list)):
                return [plain(v) for v in value]
            return value

        out = {k: plain(getattr(self, k)) for k in self.__dataclass_fields__
               if k not in ("constraints", "choice")}
        out["constraints"] = [{"type": type(c).__name__,
                               **{k: repr(v) for k, v in sorted(vars(c).items())}}
                              for c in self.constraints]
        out["choice"] = {k: plain(v) for k, v in sorted(self.choice.items())}
        return out


def settings_hash(settings: Settings) -> str:
    """A short hash of :meth:`Settings.describe` and the fcgrasp version (a new version may
    find other grasps: its rows are not the old ones)."""
    from ..version import __version__

    text = json.dumps({"settings": settings.describe(), "version": __version__},
                      sort_keys=True, default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


@dataclass(frozen=True)
class ItemResult:
    """One item's grasp, its image tracing (or ``None``) and the time of each stage (s):
    ``load`` (reading, segmentation, fit) and ``synth`` (the grasp)."""

    grasp: object
    traced: object
    load_s: float
    synth_s: float

    @property
    def total_s(self) -> float:
        return self.load_s + self.synth_s


def frame_constraints(traced) -> list:
    """Hard avoid constraints on the arcs of the traced contour that lie on the frame."""
    if traced is None or not getattr(traced, "frame_arcs", ()):
        return []
    from ..closure.constraints import AvoidArc

    return [AvoidArc(a, b) for a, b in traced.frame_arcs]


def grasp_item(path, settings: Settings, *, depth=None) -> ItemResult:
    """Load ``path`` (contour file or image, with its ``depth`` image) and find its grasp.

    Raises
    ------
    ValueError, OSError
        For an input that cannot be read or fitted (the caller makes it an error row).
    """
    from ..io.inputs import load_input
    from ..synthesis import synthesize

    s = settings
    t0 = time.perf_counter()
    contour, traced = load_input(path, harmonics=s.harmonics, depth=depth, roi=s.roi,
                                 height_threshold=s.height_threshold,
                                 colour_threshold=s.colour_threshold, **s.choice)
    t1 = time.perf_counter()
    constraints = list(s.constraints) + frame_constraints(traced)
    if s.gripper is None:
        grasp = synthesize(contour, mu=s.mu, start=s.start, starts=s.starts, law=s.law,
                           target_quality=s.target_quality, max_iter=s.max_iter,
                           constraints=constraints)
    else:
        from ..synthesis.choice import grasp_for_gripper  # the gripper's modules: only here

        rank = s.rank if s.rank != "auto" else ("quality" if traced is None else "lift")
        starts = [s.start] if s.start is not None else s.starts
        grasp = grasp_for_gripper(contour, mu=s.mu, gripper=s.gripper, rank=rank,
                                  starts=starts, law=s.law, target_quality=s.target_quality,
                                  max_iter=s.max_iter, constraints=constraints)
    if s.holes and traced is not None:
        from ..images.pipeline import hole_contours
        from ..synthesis.holes import with_holes

        g = s.gripper
        width = 0.0 if g is None else g.width   # a pad or fingertip fits in it
        grasp = with_holes(grasp, hole_contours(traced, min_width=width), gripper=g)
    return ItemResult(grasp, traced, t1 - t0, time.perf_counter() - t1)


def objects_report(traced) -> dict:
    """The object fields of an image input's JSON ``image``."""
    return {"objects": [o.to_json() for o in traced.objects], "object": int(traced.chosen),
            "cut_by_frame": bool(traced.cut_by_frame),
            "frame_arcs": [list(a) for a in traced.frame_arcs],
            "table_residual": traced.table_residual, "section_height": traced.section_height}


def image_report(traced, grasp, scale=None) -> dict:
    """The JSON fields of an image input: objects found, segmentation, millimetres."""
    rows, cols = traced.image_shape
    out = {"image": {"width": int(cols), "height": int(rows), "n_objects": int(traced.n_objects),
                     "segmentation": traced.method,
                     "fit_rms_px": float(traced.contour.fit_residual or 0.0),
                     **objects_report(traced)}}
    if scale is not None:
        out["scale_mm_per_px"] = float(scale)
        out["opening_mm"] = grasp.opening * scale
        out["contour_length_mm"] = traced.contour.length * scale
    return out


def item_payload(grasp, traced, scale=None, compile_ms: float = 0.0, *, gripper=None) -> dict:
    """The JSON of one input as ``fcgrasp synth --json`` writes it (``gripper``: the run's, for
    the rectangle of a grasp across a rim or in a hole)."""
    from ..closure.wrenches import epsilon

    payload = grasp.to_dict()
    payload["fingers"] = 2
    external = getattr(grasp, "kind", "external") == "external"  # else across a rim / in a hole
    payload["epsilon"] = float(epsilon(grasp.contour, grasp.s, mu=grasp.mu)) if external else None
    payload["compile_ms"] = float(compile_ms)
    if gripper is not None and "gripper" not in payload:  # a grasp across a rim or in a hole
        payload["gripper"] = {**gripper.to_dict(),
                              "opening": float(gripper.pregrasp_opening(grasp.opening)),
                              "rectangle": gripper.rectangle(*grasp.points).tolist()}
    if traced is not None:
        payload.update(image_report(traced, grasp, scale))
    elif scale is not None:
        payload["scale_mm_per_px"] = float(scale)
        payload["opening_mm"] = grasp.opening * scale
    return payload


def warm_kernels() -> float:
    """Load (or compile) the kernels a batch runs, on a small ellipse; returns seconds."""
    from ..geometry.contour import Contour
    from ..geometry.shapes import ellipse
    from ..gripper import Gripper
    from ..synthesis import synthesize
    from ..synthesis.choice import grasp_for_gripper

    t0 = time.perf_counter()
    contour = Contour.from_points(ellipse(3.0, 2.0).sample(64))
    synthesize(contour, mu=0.364)
    grasp_for_gripper(contour, mu=0.364, gripper=Gripper.parallel_jaw(
        max_opening=5.0, jaw=0.5, clearance=0.2))
    return time.perf_counter() - t0
