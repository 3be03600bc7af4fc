"""The :class:`Contour`: a smooth closed curve parametrised by arc length."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pyefd

from .. import checks
from .._kernels.curve import Curve
from .fourier import DEFAULT_NODES, arc_length_table, evaluate_s, evaluate_u
from .outline import Outline, resample, vertex_distance
from .polygon import as_points, clean_polygon, self_intersects

__all__ = ["Contour", "CurveFrame", "HARMONICS_LADDER", "LOOSE_FIT"]

#: Harmonic counts tried, smallest first, when ``harmonics=None``.
HARMONICS_LADDER = (8, 12, 16, 24, 32, 48, 64, 96, 128)

#: Default fit tolerance (RMS distance of the input points from the fit),
#: relative to the outline's radius ``R = perimeter / (2 pi)``: its floor.
DEFAULT_RELATIVE_TOLERANCE = 5e-4
#: The default tolerance is this many noise levels of the outline (when above the floor):
#: the RMS residual of a fit that does not follow the noise is about one noise level.
NOISE_FACTOR = 1.5
#: A fit that deviates from its outline by more than this (times R) does not follow it
#: (the command line says so; grasps are checked on the outline in any case).
LOOSE_FIT = 0.05
#: Outlines spanning less than this, or more, are refused: beyond, the kernels' squares and
#: cubes of lengths (curvature, the LM normal equations) leave the floating-point range.
MIN_EXTENT = 1e-80
MAX_EXTENT = 1e80
#: Outlines are resampled to at least this many points uniform in arc length ...
RESAMPLE = 1024
#: ... and at most this many.
MAX_RESAMPLE = 8192
#: Samples of the fit per input sample when measuring the deviation between samples.
_DENSE = 4


@dataclass(frozen=True)
class CurveFrame:
    """Differential geometry of a contour at an array of arc lengths.

    Attributes
    ----------
    s : ndarray of shape (M,)
        Arc lengths, wrapped into ``[0, L)``.
    points : ndarray of shape (M, 2)
    tangents : ndarray of shape (M, 2)
        Unit tangents ``tau = dp/ds`` (eq. (2)).
    normals : ndarray of shape (M, 2)
        Unit inward normals ``n = (-tau_y, tau_x)`` (eq. (3)).
    curvature : ndarray of shape (M,)
        Signed curvature, ``> 0`` on convex arcs.
    normal_derivative : ndarray of shape (M, 2)
        ``dn/ds = -kappa tau``.
    """

    s: np.ndarray
    points: np.ndarray
    tangents: np.ndarray
    normals: np.ndarray
    curvature: np.ndarray
    normal_derivative: np.ndarray


def _fit_ladder(pts, candidates, tolerance):
    """The first rung whose fit to ``pts`` (uniform in arc length) is within ``tolerance``
    (RMS distance normal to the fit) and simple; else the closest simple fit.
    Returns ``(residual, H, coef, center)``."""
    m = pts.shape[0]
    u_pts = np.arange(m) / m
    cx, cy = pyefd.calculate_dc_coefficients(pts)
    center = np.array([cx, cy])
    # A harmonic's coefficients do not depend on how many are fitted: compute them
    # once for the first rungs of the ladder, once more if it climbs higher.
    pool = np.zeros((0, 4))

    def coefficients(h):
        nonlocal pool
        if pool.shape[0] < h:
            order = max(h, min(32, candidates[-1]) if h <= 32 else candidates[-1])
            pool = pyefd.elliptic_fourier_descriptors(pts, order=order)
        return pool[:h].copy()

    def simple(h, coef):
        k = 8 * max(h, 32)
        return not self_intersects(evaluate_u(coef, center, np.arange(k) / k)[:, :2])

    tried = []  # (residual, h, coef)
    for h in candidates:
        coef = coefficients(h)
        f = evaluate_u(coef, center, u_pts)
        # the residual normal to the fit: a noisy outline's arc length runs ahead of the
        # curve's, and the along-curve drift that makes is no misfit
        tangent = f[:, 2:4] / np.linalg.norm(f[:, 2:4], axis=1)[:, None]
        d = pts - f[:, :2]
        normal = d[:, 0] * tangent[:, 1] - d[:, 1] * tangent[:, 0]
        residual = float(np.sqrt(np.mean(normal ** 2)))
        tried.append((residual, h, coef))
        if residual <= tolerance and simple(h, coef):
            return residual, h, coef, center
    for residual, h, coef in sorted(tried, key=lambda e: e[0]):
        if simple(h, coef):  # none within tolerance: the closest fit that does not cross itself
            return residual, h, coef, center
    raise ValueError(f"input: every fit of {', '.join(str(e[1]) for e in tried)} harmonics "
                     "crosses itself; give more points or other harmonics")


def _deviation(contour, outline) -> float:
    """The largest distance between a fitted contour and its outline, either way, between
    samples too: fit points ``_DENSE`` times denser than the outline against its edges,
    and the outline's vertices against the dense fit."""
    k = max(_DENSE * outline.points.shape[0], 4096)
    dense = contour.point(np.arange(k) * (contour.length / k))
    to_outline = outline.nearest(dense)[0].max()
    to_fit = vertex_distance(dense, outline.points).max()
    return float(max(to_outline, to_fit))


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


class Contour:
    """A closed, simple, counter-clockwise curve parametrised by arc length.

    The curve is a finite Fourier series (elliptic Fourier descriptors) in a
    parameter ``u`` of period 1, re-parametrised by true arc length ``s`` in
    ``[0, L)`` through a table (see :mod:`fcgrasp.geometry.fourier`). Build it
    with :meth:`from_points`, :func:`fcgrasp.images.contour_from_image` or the exact
    shapes of :mod:`fcgrasp.shapes`; the constructor takes Fourier coefficients.

    Parameters
    ----------
    coefficients : array_like of shape (H, 4)
        ``(a_n, b_n, c_n, d_n)`` for ``n = 1 .. H`` (pyefd's layout).
    center : array_like of shape (2,)
        The constant term ``(cx, cy)``.
    nodes : int, optional
        Intervals of the arc-length table.
    fit_residual : float, optional
        RMS distance from the fitted input points to the curve (at their own
        parameter), if the curve was fitted.
    n_input_points : int, optional
        Number of input points the curve was fitted to.

    Notes
    -----
    ``s = 0`` is ``u = 0``; for a fitted contour that is the input's first
    point, and ``s`` grows counter-clockwise. Conventions:
    ``docs/conventions.md``.
    """

    def __init__(self, coefficients, center=(0.0, 0.0), *, nodes: int = DEFAULT_NODES,
                 fit_residual: float | None = None, n_input_points: int | None = None):
        coef = np.asarray(coefficients, dtype=float)
        if coef.ndim != 2 or coef.shape[1] != 4 or coef.shape[0] < 1:
            raise ValueError(f"coefficients: wrong shape {coef.shape}, expected (H, 4) with H >= 1")
        if not np.isfinite(coef).all():
            raise ValueError("coefficients: contains NaN or infinite values")
        ctr = np.asarray(center, dtype=float)
        if ctr.shape != (2,) or not np.isfinite(ctr).all():
            raise ValueError(f"center: expected two finite numbers, got shape {ctr.shape}")
        if not isinstance(nodes, (int, np.integer)) or nodes < 16:
            raise ValueError(f"nodes: expected an integer >= 16, got {nodes!r}")
        self._coef = _readonly(coef)
        self._center = _readonly(ctr)
        tab_u, tab_du, tab_ddu, length = arc_length_table(coef, ctr, nodes=int(nodes))
        area = math.pi * float(np.sum(np.arange(1, coef.shape[0] + 1)
                                      * (coef[:, 0] * coef[:, 3] - coef[:, 1] * coef[:, 2])))
        if not area > 0.0:
            raise ValueError("coefficients: the curve must enclose a positive area "
                             "counter-clockwise")
        self._tab_u = _readonly(tab_u)
        self._tab_du = _readonly(tab_du)
        self._tab_ddu = _readonly(tab_ddu)
        self._length = float(length)
        self._area = area
        self._fit_residual = fit_residual
        self._centroid = None
        self._n_input = n_input_points
        self._outline = None
        self._tolerance = None
        self._fit_max = None
        self._curve = tuple(Curve(coefficients=self._coef, center=self._center,
                                  table_u=self._tab_u, table_du=self._tab_du,
                                  table_ddu=self._tab_ddu, length=self._length))

    # ------------------------------------------------------------------ build
    @classmethod
    def from_points(cls, xy, *, harmonics: int | None = None, tolerance: float | None = None,
                    nodes: int = DEFAULT_NODES) -> "Contour":
        """Fit a smooth contour to an outline by elliptic Fourier descriptors.

        Parameters
        ----------
        xy : array_like of shape (N, 2)
            Outline points in either orientation, without or with a repeated
            closing point. The first point becomes ``s = 0``.
        harmonics : int, optional
            Number of harmonics ``H``. By default the smallest ``H`` of
            :data:`HARMONICS_LADDER` whose fit passes within ``tolerance``
            (RMS) of the outline and does not cross itself (if none does, the
            closest fit that does not cross itself).
        tolerance : float, optional
            RMS fit tolerance in the input's units; default the outline's own
            noise level (:func:`fcgrasp.geometry.outline.noise_level`) times
            :data:`NOISE_FACTOR`, and at least ``5e-4 R`` with
            ``R = perimeter / (2 pi)``: a fit closer than the noise follows it.
        nodes : int, optional
            Intervals of the arc-length table.

        Returns
        -------
        Contour
            With :attr:`outline` (the input polygon a grasp must hold on:
            :mod:`fcgrasp.synthesis.verify`), :attr:`fit_residual` (RMS) and
            :attr:`fit_max` (the largest deviation, anywhere).

        Raises
        ------
        ValueError
            For outlines that are not simple closed polygons of at least
            8 distinct finite points, or an invalid ``harmonics``.

        Notes
        -----
        The outline is resampled uniformly in arc length (:data:`RESAMPLE`
        points, or as many as it has) before fitting, so that uneven spacing
        cannot make the fit ring between far-apart samples; the residual is
        measured at those samples, the deviation (:attr:`fit_max`) between
        them too. A fit that cannot follow the outline (sharp corners, a
        jagged or spiky outline) is kept, closest first, and says so by its
        :attr:`fit_max`: every grasp on it is checked on the outline itself
        before it is reported.
        """
        pts = as_points(xy, "xy")
        extent = float(np.max(np.ptp(pts, axis=0))) if pts.shape[0] > 1 else 0.0
        if extent > 0 and not (MIN_EXTENT <= extent <= MAX_EXTENT):  # one point: below
            raise ValueError(f"xy: the outline spans {extent:.3g}, outside the range "
                             f"{MIN_EXTENT:g} to {MAX_EXTENT:g} the computation can represent; "
                             "rescale it (grasps do not depend on the units)")
        pts = clean_polygon(pts, "xy")
        outline = Outline(pts)
        n = pts.shape[0]
        perimeter = outline.length
        scale = perimeter / (2.0 * math.pi)
        m = int(min(max(n, RESAMPLE), MAX_RESAMPLE))
        even = resample(pts, m)
        max_h = max(1, (min(n, m) - 1) // 2)
        if tolerance is None:
            tolerance = max(DEFAULT_RELATIVE_TOLERANCE * scale, NOISE_FACTOR * outline.noise)
        else:
            tolerance = checks.positive(tolerance, "tolerance")
        if harmonics is not None:
            harmonics = checks.integer(harmonics, "harmonics")
            if harmonics > max_h:
                raise ValueError(f"harmonics: {harmonics} is too many for {n} distinct points "
                                 f"(at most {max_h})")
            candidates = [harmonics]
        else:
            candidates = [h for h in HARMONICS_LADDER if h <= max_h] or [max_h]
        # fit in units of the outline's extent about its mean: the descriptors' sums of
        # squares neither overflow nor lose digits, whatever the input's units
        origin = pts.mean(axis=0)
        residual, h, coef, center = _fit_ladder((even - origin) / extent, candidates,
                                                tolerance / extent)
        contour = cls(coef * extent, center * extent + origin, nodes=nodes,
                      fit_residual=residual * extent, n_input_points=n)
        contour._outline = outline
        contour._tolerance = float(tolerance)
        return contour

    # ------------------------------------------------------------- properties
    @property
    def coefficients(self) -> np.ndarray:
        """ndarray of shape (H, 4): the Fourier coefficients."""
        return self._coef

    @property
    def center(self) -> np.ndarray:
        """ndarray of shape (2,): the constant Fourier term."""
        return self._center

    @property
    def harmonics(self) -> int:
        """int: number of harmonics ``H``."""
        return int(self._coef.shape[0])

    @property
    def length(self) -> float:
        """float: the perimeter ``L``."""
        return self._length

    @property
    def scale(self) -> float:
        """float: the radius of the circle of equal perimeter, ``R = L / (2 pi)``.

        Every default gain, step and tolerance is a multiple of a power of
        ``R``, which makes results independent of units.
        """
        return self._length / (2.0 * math.pi)

    @property
    def area(self) -> float:
        """float: the enclosed area (exact for the Fourier series)."""
        return self._area

    @property
    def centroid(self) -> np.ndarray:
        """ndarray of shape (2,): the centroid of the enclosed area."""
        if self._centroid is None:
            self._centroid = _readonly(self._compute_centroid())
        return self._centroid

    def _compute_centroid(self) -> np.ndarray:
        k = max(4096, 8 * self.harmonics)
        f = evaluate_u(self._coef, self._center, np.arange(k) / k)
        x, y, dx, dy = f[:, 0], f[:, 1], f[:, 2], f[:, 3]
        # Green: A c = (1/3) int (x, y) (x y' - y x') du, exact for a
        # trigonometric integrand sampled above its bandwidth (H < k / 3).
        w = x * dy - y * dx
        return np.array([np.mean(x * w), np.mean(y * w)]) / (3.0 * self._area)

    @property
    def fit_residual(self) -> float | None:
        """float or None: RMS distance from the input points to the fit."""
        return self._fit_residual

    @property
    def outline(self):
        """Outline or None: the input polygon a fitted contour must hold on
        (:class:`fcgrasp.geometry.outline.Outline`); None for exact shapes."""
        return self._outline

    @property
    def fit_max(self) -> float | None:
        """float or None: the largest distance between the fit and its outline, either way,
        between samples too (computed on first use: a few milliseconds)."""
        if self._fit_max is None and self._outline is not None:
            self._fit_max = _deviation(self, self._outline)
        return self._fit_max

    @property
    def fit_tolerance(self) -> float | None:
        """float or None: the RMS tolerance the harmonics were chosen against."""
        return self._tolerance

    @property
    def n_input_points(self) -> int | None:
        """int or None: number of distinct input points of a fitted contour."""
        return self._n_input

    @property
    def curve(self) -> tuple:
        """tuple: the contour as the compiled kernels take it: the fields of
        :data:`fcgrasp._kernels.curve.Curve` (coefficients, arc-length table, length) as a
        plain tuple, which the kernels name inside (``docs/conventions.md``)."""
        return self._curve

    # -------------------------------------------------------------- evaluate
    def wrap(self, s) -> np.ndarray:
        """Arc lengths wrapped into ``[0, L)``."""
        return np.mod(np.asarray(s, dtype=float), self._length)

    def evaluate(self, s) -> CurveFrame:
        """Point, tangent, normal, curvature and ``dn/ds`` at arc lengths ``s``.

        Parameters
        ----------
        s : array_like of shape (M,) or scalar

        Returns
        -------
        CurveFrame
        """
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if s.ndim != 1:
            raise ValueError(f"s: wrong shape {s.shape}, expected (M,)")
        if not np.isfinite(s).all():
            raise ValueError("s: contains NaN or infinite values")
        f = evaluate_s(self._curve, s)
        tangents = f[:, 2:4]
        normals = np.column_stack([-f[:, 3], f[:, 2]])
        kappa = f[:, 4]
        return CurveFrame(s=self.wrap(s), points=f[:, :2], tangents=tangents,
                          normals=normals, curvature=kappa,
                          normal_derivative=-kappa[:, None] * tangents)

    def point(self, s) -> np.ndarray:
        """ndarray of shape (M, 2): points at arc lengths ``s``."""
        return self.evaluate(s).points

    def normal(self, s) -> np.ndarray:
        """ndarray of shape (M, 2): unit inward normals at arc lengths ``s``."""
        return self.evaluate(s).normals

    def tangent(self, s) -> np.ndarray:
        """ndarray of shape (M, 2): unit tangents at arc lengths ``s``."""
        return self.evaluate(s).tangents

    def curvature(self, s) -> np.ndarray:
        """ndarray of shape (M,): signed curvature at arc lengths ``s``."""
        return self.evaluate(s).curvature

    def sample(self, n: int = 512) -> np.ndarray:
        """ndarray of shape (n, 2): ``n`` points uniform in arc length from ``s = 0``."""
        return self.point(np.arange(n) * (self._length / n))

    def __repr__(self) -> str:
        return (f"Contour(harmonics={self.harmonics}, length={self._length:.6g}, "
                f"area={self._area:.6g})")
