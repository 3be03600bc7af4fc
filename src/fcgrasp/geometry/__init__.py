"""Geometry of closed curves: Fourier (EFD) curves in arc length, polygons, exact shapes."""

from . import shapes
from .contour import HARMONICS_LADDER, Contour, CurveFrame
from .fourier import DEFAULT_NODES, arc_length_table
from .polygon import clean_polygon, self_intersects, signed_area

__all__ = ["Contour", "CurveFrame", "HARMONICS_LADDER", "DEFAULT_NODES", "arc_length_table",
           "clean_polygon", "self_intersects", "signed_area", "shapes"]
