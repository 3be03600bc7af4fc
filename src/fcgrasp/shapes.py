"""Exact analytic curves and example outlines (re-exported from :mod:`fcgrasp.geometry.shapes`)."""

from .geometry.shapes import (ellipse, pen, phone_outline, rounded_rectangle_outline, star,
                              superellipse)

__all__ = ["ellipse", "star", "superellipse", "pen", "rounded_rectangle_outline",
           "phone_outline"]
