"""The :class:`Contour`: a smooth closed curve parametrised by arc length."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pyefd

from .fourier import DEFAULT_NODES, arc_length_table, evaluate_s, evaluate_u
from .polygon import clean_polygon, self_intersects

__all__ = ["Contour", "CurveFrame", "HARMONICS_LADDER"]

#: Harmonic counts tried, smallest first, when ``harmonics=None``.
HARMONICS_LADDER = (8, 12, 16, 24, 32, 48, 64, 96, 128)

#: Default fit tolerance (RMS distance of the input points from the fit),
#: relative to the outline's radius ``R = perimeter / (2 pi)``.
DEFAULT_RELATIVE_TOLERANCE = 5e-4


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
        self._kernel_args = (self._coef, self._center, self._tab_u, self._tab_du, self._length,
                             self._tab_ddu)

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
            :data:`HARMONICS_LADDER` (at most ``(N - 1) // 2``) whose fit
            passes within ``tolerance`` (RMS) of the input points and does not
            cross itself (if none does, the closest fit that does not cross
            itself). The RMS residual falls with ``H`` until it reaches
            the noise of the outline (about 0.25 px for a traced silhouette),
            so the rule stops before the fit follows the noise; round outlines
            stop at 8, rectangle-like ones need 24 to 64.
        tolerance : float, optional
            RMS fit tolerance in the input's units; default ``5e-4 R`` with
            ``R = perimeter / (2 pi)`` of the input polygon.
        nodes : int, optional
            Intervals of the arc-length table.

        Returns
        -------
        Contour

        Raises
        ------
        ValueError
            For outlines that are not simple closed polygons of at least
            8 distinct finite points, or an invalid ``harmonics``.
        """
        pts = clean_polygon(xy, "xy")
        n = pts.shape[0]
        max_h = max(1, (n - 1) // 2)
        seg = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1)
        perimeter = float(seg.sum())
        u_pts = np.concatenate(([0.0], np.cumsum(seg[:-1]))) / perimeter
        if tolerance is None:
            tolerance = DEFAULT_RELATIVE_TOLERANCE * perimeter / (2.0 * math.pi)
        elif not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance)
                  and tolerance > 0):
            raise ValueError(f"tolerance: expected a positive number, got {tolerance!r}")
        if harmonics is not None:
            if (isinstance(harmonics, bool) or not isinstance(harmonics, (int, np.integer))
                    or harmonics < 1):
                raise ValueError(f"harmonics: expected a positive integer, got {harmonics!r}")
            if harmonics > max_h:
                raise ValueError(f"harmonics: {harmonics} is too many for {n} distinct points "
                                 f"(at most {max_h})")
            candidates = [int(harmonics)]
        else:
            candidates = [h for h in HARMONICS_LADDER if h <= max_h] or [max_h]
        cx, cy = pyefd.calculate_dc_coefficients(pts)
        center = np.array([cx, cy])
        # A harmonic's coefficients do not depend on how many are fitted: compute
        # them once for the first rungs of the ladder, once more if it climbs higher.
        pool = np.zeros((0, 4))

        def coefficients(h):
            nonlocal pool
            if pool.shape[0] < h:
                order = max(h, min(32, candidates[-1]) if h <= 32 else candidates[-1])
                pool = pyefd.elliptic_fourier_descriptors(pts, order=order)
            return pool[:h].copy()

        def simple(h, coef):
            m = 8 * max(h, 32)
            return not self_intersects(evaluate_u(coef, center, np.arange(m) / m)[:, :2])

        tried = []  # (residual, h, coef)
        chosen = None
        for h in candidates:
            coef = coefficients(h)
            fit = evaluate_u(coef, center, u_pts)[:, :2]
            residual = float(np.sqrt(np.mean(np.sum((fit - pts) ** 2, axis=1))))
            tried.append((residual, h, coef))
            if residual <= tolerance and simple(h, coef):
                chosen = tried[-1]
                break
        if chosen is None:  # none within tolerance: the closest fit that does not cross itself
            for entry in sorted(tried, key=lambda e: e[0]):
                if simple(entry[1], entry[2]):
                    chosen = entry
                    break
        if chosen is None:
            raise ValueError(f"harmonics: the fit with {tried[-1][1]} harmonics intersects "
                             "itself; give more points or other harmonics")
        residual, h, coef = chosen
        return cls(coef, center, nodes=nodes, fit_residual=residual, n_input_points=n)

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
    def n_input_points(self) -> int | None:
        """int or None: number of distinct input points of a fitted contour."""
        return self._n_input

    @property
    def kernel_args(self) -> tuple:
        """tuple: the curve as passed to the compiled kernels."""
        return self._kernel_args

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
        f = evaluate_s(self._kernel_args, s)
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
