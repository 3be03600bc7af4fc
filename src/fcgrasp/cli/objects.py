"""The image options of ``synth`` that choose the object, and the object fields of its JSON.

``--point X,Y`` traces the candidate object under a pixel and ``--object K`` the
``K``-th by rank (:mod:`fcgrasp.images.objects`); the JSON's ``image`` gains
``objects`` (every candidate: box, area, score), ``object`` (the traced one's
rank), ``cut_by_frame`` and ``frame_arcs``. Where the object leaves the picture
its outline there is the frame's: those arcs become hard ``avoid`` constraints
(:class:`fcgrasp.closure.constraints.AvoidArc`, as ``--avoid``).
"""

from __future__ import annotations

import argparse

__all__ = ["add_object_options", "object_kwargs", "frame_constraints", "objects_report"]


def _pixel(text: str):
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        return tuple(float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y pixels, got {text!r}") from None


def add_object_options(group) -> None:
    """``--point`` and ``--object`` (dest ``object_rank``, the library's name)."""
    group.add_argument("--point", type=_pixel, metavar="X,Y",
                       help="trace the candidate object under this pixel")
    group.add_argument("--object", dest="object_rank", type=int, metavar="K",
                       help="trace the K-th candidate object by rank (0: the first; the "
                       "JSON's image.objects lists them)")


def object_kwargs(args) -> dict:
    """The object choice of ``args`` as keyword arguments of the image pipeline."""
    return {k: getattr(args, k, None) for k in ("point", "object_rank")
            if getattr(args, k, None) is not None}


def frame_constraints(traced) -> list:
    """Hard avoid constraints on the arcs of the traced contour that lie on the frame."""
    from ..batch.job import frame_constraints as library

    return library(traced)


def objects_report(traced) -> dict:
    """The object fields of an image input's JSON ``image``."""
    from ..batch.job import objects_report as library

    return library(traced)
