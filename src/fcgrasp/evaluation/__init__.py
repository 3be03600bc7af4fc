"""Evaluation on real data: Cornell grasp rectangles and MPEG-7 silhouettes."""

from .datasets import (CornellReport, ImageResult, SilhouetteReport, evaluate_cornell,
                       evaluate_silhouettes)
from .rectangles import convex_iou, grasp_rectangle, read_rectangles, rectangle_match

__all__ = ["CornellReport", "ImageResult", "SilhouetteReport", "evaluate_cornell",
           "evaluate_silhouettes", "convex_iou", "grasp_rectangle", "read_rectangles",
           "rectangle_match"]
