"""The input outline itself: its noise, resampling, distances and normals.

A contour fitted to an outline is a model of it; a grasp is only reported if it
holds on the outline it came from (:mod:`fcgrasp.synthesis.verify`). This
module answers the questions that check asks of the input polygon:

* how noisy it is (:func:`noise_level`: a difference-based estimator, robust to
  corners), which sets how closely a fit may follow it;
* the same polygon resampled uniformly in arc length (:func:`resample`), so that
  uneven spacing cannot make a Fourier fit ring between far-apart samples;
* the distance of any point to the polygon and the nearest point on it
  (:meth:`Outline.nearest`, compiled in :mod:`fcgrasp._kernels.outline`);
* the polygon's own normal at a place, from a line fitted to its vertices over
  the noise scale (:meth:`Outline.normals`).

Conventions (counter-clockwise, inward normals, ``(x, y)``): ``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numpy as np

from .._kernels.outline import check_pairs, nearest, nearest_vertex, window_normals
from .._kernels.polygon import bin_edges

__all__ = ["Outline", "noise_level", "resample", "polygon_length", "vertex_distance",
           "polygon_corners", "edge_sagitta", "NORMAL_TILT", "CORNER_TURN", "MAX_CORNERS", "CORNER_SHARE"]

#: The local normal fit spans enough of the outline that its noise tilts the fitted
#: line by at most about this angle (radians): half-width noise / tan(angle) ...
NORMAL_TILT = np.radians(1.0)
#: ... at least this many mean sample spacings ...
_NORMAL_SPACING = 2.0
#: ... unless the noise is below this fraction of a spacing: a clean polygon, whose
#: edges' own normals are its normals.
_CLEAN = 0.01
#: ... and at most this fraction of R (the curve's own bend).
_NORMAL_MAX = 0.25
#: A vertex whose edges turn by less than this (radians) lies inside a straight side: float
#: rounding of points placed on a line turns them by ~1e-12, sampled curves by far more.
CORNER_TURN = 1e-7
#: A vertex's turn within this many times ``noise (1 / l_before + 1 / l_after)`` may be
#: the noise's (:func:`edge_sagitta`).
_SAGITTA_NOISE = 3.0
#: An outline is a polygon with straight sides (:meth:`Outline.corners`) when its corners
#: are at most this many ...
MAX_CORNERS = 128
#: ... and at most this share of its vertices (the others lie on its straight sides: the
#: input itself says that its sides are straight).
CORNER_SHARE = 0.5


def polygon_length(pts: np.ndarray) -> tuple[np.ndarray, float]:
    """Cumulative arc length at each vertex of a closed polygon ``(N, 2)``, and the perimeter."""
    seg = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1)
    return np.concatenate(([0.0], np.cumsum(seg[:-1]))), float(seg.sum())


def resample(pts: np.ndarray, m: int) -> np.ndarray:
    """``m`` points uniform in arc length along a closed polygon, the first vertex first.

    Parameters
    ----------
    pts : ndarray of shape (N, 2)
    m : int

    Returns
    -------
    ndarray of shape (m, 2)
        Points on the polygon's edges (linear interpolation: the polygon itself).
    """
    cum, length = polygon_length(pts)
    closed = np.vstack([pts, pts[:1]])
    knots = np.concatenate([cum, [length]])
    t = np.arange(m) * (length / m)
    return np.column_stack([np.interp(t, knots, closed[:, 0]), np.interp(t, knots, closed[:, 1])])


def vertex_distance(xy: np.ndarray, q) -> np.ndarray:
    """Distances from points ``q`` (M, 2) to the nearest of the points ``xy`` (N, 2).

    The closed polygon through ``xy`` is binned into a grid of about ``N`` cells, as
    :meth:`Outline.nearest` bins its edges (each point is in the cells of the edge that
    starts at it), and each query searches rings of cells around it
    (:func:`fcgrasp._kernels.outline.nearest_vertex`): exact, the distances of a k-d tree's
    query to the last bit, and fast when ``xy`` are samples along a curve.

    Returns
    -------
    ndarray of shape (M,)
    """
    xy = _read_only(xy)
    side = int(math.sqrt(xy.shape[0])) + 1
    origin, cell, start, edges = bin_edges(xy, side)
    return nearest_vertex(_read_only(np.atleast_2d(q)), xy, origin, cell, side, start, edges)


def _read_only(a) -> np.ndarray:
    """A read-only C-contiguous float64 view: the kernels then have one signature (an
    Outline's points are read-only), and a command loads one compiled version, not two."""
    a = np.ascontiguousarray(a, dtype=float).view()
    a.setflags(write=False)
    return a


#: Noise above this fraction of the mean sample spacing tilts the chord of a vertex's
#: neighbours: the deviations are then taken from the chord of farther vertices ...
_LAG_NOISE = 0.5
#: ... ``lag`` of them away, with ``lag * spacing`` this many noise levels.
_LAG_SPAN = 3.0
#: The uneven-spacing estimate counts the vertices whose gaps are this many noise levels
#: or more ...
_UNEVEN_GAP = 2.0
#: ... if at least this many are.
_UNEVEN_MIN = 16
#: The spectral estimate reads the top of the band: frequencies above this fraction of
#: the Nyquist frequency (a smooth curve sampled at 4 or more points a wave is below it).
_HIGH_BAND = 0.7


def _deviations(pts: np.ndarray, lag: int) -> np.ndarray:
    """Signed distance of each vertex from the chord of the vertices ``lag`` before and
    after it."""
    prev = np.roll(pts, lag, axis=0)
    nxt = np.roll(pts, -lag, axis=0)
    chord = nxt - prev
    norm = np.linalg.norm(chord, axis=1)
    norm = np.where(norm > 0.0, norm, 1.0)
    return (chord[:, 0] * (pts[:, 1] - prev[:, 1])
            - chord[:, 1] * (pts[:, 0] - prev[:, 0])) / norm


def _difference_estimate(e: np.ndarray, lag: int) -> float:
    """The noise from the differences of the deviations ``e`` (:func:`noise_level`)."""
    d = np.diff(np.concatenate([e, e[:1]]))
    first = 1.4826 * np.median(np.abs(d))
    if lag > 1:  # e_i = n_i - (n_{i-lag} + n_{i+lag}) / 2: its differences have variance 3
        return float(first / math.sqrt(3.0))
    d2 = np.diff(np.concatenate([d, d[:1]]))
    second = 1.4826 * np.median(np.abs(d2)) / math.sqrt(17.5)
    return float(min(first / math.sqrt(5.0), second))


def _uneven_estimate(pts: np.ndarray, e: np.ndarray, sigma: float) -> float:
    """The noise from the differences of ``e_i / (a_i b_i)`` (``a_i, b_i`` the gaps before
    and after vertex ``i``), each divided by its own noise deviation.

    On a smooth curve ``e_i ~ kappa a_i b_i / 2``: unevenly spaced samples make ``e``
    jump with the gaps, ``e / (a b)`` still varies slowly. Its noise is
    ``n_i - w_i n_{i-1} - (1 - w_i) n_{i+1}``, ``w_i = b_i / (a_i + b_i)``, of variance
    ``1 + w_i**2 + (1 - w_i)**2``, and consecutive ones have covariance
    ``-w_{i+1} - (1 - w_i)`` (per ``sigma**2``), which give each difference's deviation.
    For even spacing it is the first difference estimate of :func:`noise_level`.

    Where a gap is not well above the noise the neighbours' chord tilts with it (the
    deviation is then less than the noise): only differences whose vertices' gaps are all
    at least :data:`_UNEVEN_GAP` times the noise count, with the larger of ``sigma`` (a
    first estimate) and this one's own, twice (all of them if fewer than
    :data:`_UNEVEN_MIN` remain)."""
    gap = np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1)  # b_i; a_i = gap[i - 1]
    a = np.roll(gap, 1)
    g = a * gap
    ok = g > 0.0
    g = np.where(ok, g, 1.0)
    w = np.where(ok, gap / np.where(ok, a + gap, 1.0), 0.5)
    c = e / g
    var = 1.0 + w * w + (1.0 - w) ** 2
    g1, var1, w1 = np.roll(g, -1), np.roll(var, -1), np.roll(w, -1)
    cov = -w1 - (1.0 - w)
    sd = np.sqrt(var1 / g1 ** 2 + var / g ** 2 - 2.0 * cov / (g * g1))
    z = np.abs(np.roll(c, -1) - c) / sd
    small = np.minimum(np.minimum(a, gap), np.roll(np.minimum(a, gap), -1))
    est = float(1.4826 * np.median(z))
    for _ in range(2):
        keep = small >= _UNEVEN_GAP * max(sigma, est)
        if np.count_nonzero(keep) < _UNEVEN_MIN:
            break
        est = float(1.4826 * np.median(z[keep]))
    return est


def _spectral_estimate(e: np.ndarray) -> float:
    """The noise from the top of the periodogram of the deviations ``e`` (lag 1).

    ``e_i = n_i - (n_{i-1} + n_{i+1}) / 2`` filters white noise by
    ``1 - cos(omega)``; each periodogram ordinate of white noise is exponential with
    mean ``N sigma**2 (1 - cos omega)**2``, so the median of the ordinates above
    :data:`_HIGH_BAND` of the Nyquist frequency, divided by their filter and by
    ``N ln 2``, is ``sigma**2``. A smooth curve's own deviations vary slowly (a few
    samples a wave at least) and hardly reach that band, however sparse the samples; a
    corner reaches every frequency (the difference estimate, robust to corners, is the
    other one)."""
    n = e.shape[0]
    spectrum = np.fft.rfft(e)
    omega = 2.0 * math.pi * np.arange(spectrum.shape[0]) / n
    band = omega >= _HIGH_BAND * math.pi
    if not band.any():
        return math.inf
    power = np.abs(spectrum[band]) ** 2 / (1.0 - np.cos(omega[band])) ** 2 / n
    return float(math.sqrt(np.median(power) / math.log(2.0)))


def noise_level(pts: np.ndarray) -> float:
    """Standard deviation of the outline's noise normal to the curve, estimated from the points.

    For each vertex, ``e_i`` is its signed distance from the chord of its two
    neighbours. On a smooth curve ``e_i`` varies slowly (it is about
    ``kappa h**2 / 2``), so its first differences ``e_{i+1} - e_i`` are noise:
    with independent normal noise of deviation ``sigma`` they have variance
    ``5 sigma**2`` (second differences: ``17.5 sigma**2``; the smaller of the
    two estimates is taken, the less biased by the curve's own variation
    between sparse samples). The median absolute difference makes the
    estimate robust to corners and to a few outliers (a difference-based
    variance estimator, as in nonparametric regression).

    Two cases the differences misread are handled apart:

    * noise above half a sample spacing tilts the neighbours' chord with the
      noise (the estimate falls to about 0.6 of it): the chords are then taken
      between the vertices ``lag`` away, ``lag`` spacings about three noise
      levels (differences of variance ``3 sigma**2``);
    * on sparse samples (a few a wave of the curve) the curve's own variation
      of ``e`` reads as noise; the top of ``e``'s spectrum
      (:func:`_spectral_estimate`, a smooth curve's ``e`` is slow) does not, nor
      do the differences of ``e / (a b)`` on uneven samples
      (:func:`_uneven_estimate`), and the smallest of the three estimates is
      taken -- for samples of a curve, whose every vertex turns: an outline with
      straight runs (a polygon sampled along its sides, a pixel staircase, whose
      deviations are structured, not slow) keeps the difference estimate.

    Parameters
    ----------
    pts : ndarray of shape (N, 2)
        A closed polygon, ``N >= 5``.

    Returns
    -------
    float
        ``sigma`` in the input's units (0 for a polygon whose vertices lie on
        a smooth curve, up to its curvature's variation).
    """
    e = _deviations(pts, 1)
    sigma = _difference_estimate(e, 1)
    n = pts.shape[0]
    spacing = polygon_length(pts)[1] / n
    if sigma > _LAG_NOISE * spacing:
        lag = min(int(math.ceil(_LAG_SPAN * sigma / spacing)), max(n // 8, 2))
        return _difference_estimate(_deviations(pts, lag), lag)
    if np.count_nonzero(np.abs(_turns(pts)[0]) < CORNER_TURN):
        return sigma  # straight runs (a polygon's sides, a pixel staircase): not a sampled curve
    return min(sigma, _uneven_estimate(pts, e, sigma), _spectral_estimate(e))


def _turns(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The turning angle at each vertex of a closed polygon and the length of each edge
    (edge ``k`` from vertex ``k`` to ``k + 1``)."""
    e = np.roll(pts, -1, axis=0) - pts
    prev = np.roll(e, 1, axis=0)
    turn = np.arctan2(prev[:, 0] * e[:, 1] - prev[:, 1] * e[:, 0],
                      np.einsum("ki,ki->k", prev, e))
    return turn, np.linalg.norm(e, axis=1)


def edge_sagitta(pts: np.ndarray, noise: float = 0.0) -> np.ndarray:
    """How far a smooth curve through the vertices may stray from each edge: the sagitta
    ``l**2 kappa / 8`` of the edge's length ``l`` at the smaller of the two curvatures its
    end vertices imply (``kappa_j = turn_j / ((l_{j-1} + l_j) / 2)``).

    Between two far-apart samples of a curve the input says nothing closer: a contact
    there may lie that far from the edge. A circle sampled at ``N`` even points gives each
    edge its own sagitta ``R (1 - cos(pi / N))`` to second order. A turn the noise could
    make (within :data:`_SAGITTA_NOISE` times ``noise (1 / l_{j-1} + 1 / l_j)``) implies no
    curvature; the smaller end's curvature, so that one noisy short neighbour does not
    bend a long edge. An edge with a vertex that does not turn (below
    :data:`CORNER_TURN`) is part of a straight side, and a side is its own curve: 0, also
    next to a corner (the smooth curve rounding a polygon's corner does not follow the
    input).

    Parameters
    ----------
    pts : ndarray of shape (N, 2)
    noise : float
        The outline's noise level.

    Returns
    -------
    ndarray of shape (N,)
        Edge ``k`` from vertex ``k`` to ``k + 1``.
    """
    turn, length = _turns(pts)
    before = np.roll(length, 1)
    bend = np.abs(turn)
    noisy = _SAGITTA_NOISE * noise * (1.0 / np.maximum(before, 1e-300)
                                      + 1.0 / np.maximum(length, 1e-300))
    bend = np.where(bend > noisy, bend, 0.0)
    kappa = bend / np.maximum(0.5 * (before + length), 1e-300)
    sag = length ** 2 * np.minimum(kappa, np.roll(kappa, -1)) / 8.0
    straight = np.minimum(np.abs(turn), np.abs(np.roll(turn, -1))) < CORNER_TURN
    return np.where(straight, 0.0, sag)


def polygon_corners(pts: np.ndarray) -> np.ndarray:
    """Indices of the vertices of a closed polygon ``(N, 2)`` where it turns by at least
    :data:`CORNER_TURN`: its corners, the others lying inside straight sides."""
    turn = _turns(pts)[0]
    return np.nonzero(np.abs(turn) >= CORNER_TURN)[0]


class Outline:
    """A closed counter-clockwise input polygon, with the queries a check on it needs.

    Parameters
    ----------
    points : ndarray of shape (N, 2)
        The cleaned, counter-clockwise input polygon
        (:func:`fcgrasp.geometry.polygon.clean_polygon`).
    noise : float, optional
        Its noise level; default :func:`noise_level`.
    """

    def __init__(self, points: np.ndarray, *, noise: float | None = None):
        pts = np.array(points, dtype=float)
        pts.setflags(write=False)
        self._pts = pts
        self._cum, self._length = polygon_length(pts)
        self._noise = noise_level(pts) if noise is None else float(noise)
        self._bins = None
        self._polygon = None
        self._window = None  # (contour scale, window): the last asked
        self._corners = False  # not computed yet

    @property
    def points(self) -> np.ndarray:
        """ndarray of shape (N, 2): the polygon's vertices."""
        return self._pts

    @property
    def length(self) -> float:
        """float: the perimeter."""
        return self._length

    @property
    def noise(self) -> float:
        """float: the estimated noise level normal to the outline."""
        return self._noise

    @property
    def spacing(self) -> float:
        """float: the mean distance between consecutive vertices."""
        return self._length / self._pts.shape[0]

    def corners(self) -> np.ndarray | None:
        """The corners of a polygon with straight sides, else None.

        An outline is such a polygon when at most :data:`MAX_CORNERS` of its vertices,
        and at most :data:`CORNER_SHARE` of them, are corners (:func:`polygon_corners`):
        the others lie on straight lines to rounding (no noise), a polygon sampled along
        its sides, as a drawing or a CAD outline gives it. A smooth curve's samples all
        turn, a noisy outline's too: None. (The noise level is not asked: with few
        samples a side, the corners spoil its median.)

        Returns
        -------
        ndarray of shape (V, 2) or None
            The corners in order (counter-clockwise, read-only).
        """
        if self._corners is False:
            self._corners = None
            k = polygon_corners(self._pts)
            if 3 <= k.size <= min(MAX_CORNERS, CORNER_SHARE * self._pts.shape[0]):
                v = self._pts[k].copy()
                v.setflags(write=False)
                self._corners = v
        return self._corners

    def _grid(self):
        if self._bins is None:
            side = int(math.sqrt(self._pts.shape[0])) + 1
            self._bins = (side,) + tuple(bin_edges(self._pts, side))
        return self._bins

    def nearest(self, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Nearest points of the polygon's edges to query points.

        Parameters
        ----------
        q : array_like of shape (M, 2)

        Returns
        -------
        distance : ndarray of shape (M,)
        point : ndarray of shape (M, 2)
            The nearest point on the polygon's edges.
        arc : ndarray of shape (M,)
            Its arc length along the polygon from the first vertex.

        Notes
        -----
        The edges are binned once into a grid of about ``N`` cells; a query
        searches rings of cells around it until no unsearched cell can hold a
        nearer edge (:func:`fcgrasp._kernels.outline.nearest`): exact, and
        about constant time for an outline whose edges are of similar length.
        """
        q = np.ascontiguousarray(np.atleast_2d(np.asarray(q, dtype=float)))
        side, origin, cell, start, edges = self._grid()
        out = nearest(q, self._pts, self._cum, self._length, origin, cell, side, start, edges)
        return out[:, 0], out[:, 1:3], out[:, 3]

    def check(self, contour, s, half_width: float) -> np.ndarray:
        """Contact pairs ``s`` (B, 2) of ``contour`` on this polygon: ``(B, 4)`` of
        ``theta1, theta2`` by the polygon's own normals and the contacts' distances
        (:func:`fcgrasp._kernels.outline.check_pairs`)."""
        return check_pairs(np.ascontiguousarray(s, dtype=float), contour.curve,
                           *self.polygon(), float(half_width))

    def polygon(self) -> tuple:
        """The polygon as the compiled checks take it, a plain tuple: ``(xy, cum, length,
        origin, cell, side, start, edges, sagitta)`` (vertices, arc length at each,
        perimeter, the edge grid of :func:`fcgrasp._kernels.polygon.bin_edges`, each
        edge's :func:`edge_sagitta`); built once."""
        if self._polygon is None:
            side, origin, cell, start, edges = self._grid()
            sag = edge_sagitta(self._pts, self._noise)
            sag.setflags(write=False)
            self._polygon = (self._pts, self._cum, self._length, origin, cell, side, start,
                             edges, sag)
        return self._polygon

    def window(self, contour_scale: float) -> float:
        """float: half-width (arc length) of the local normal fit, from the noise scale:
        ``noise / tan(NORMAL_TILT)``, at most ``R / 4``. A clean outline (noise far below
        a sample spacing) gets no window: each contact is judged by its own edge's normal,
        exact for the polygon, and never blended across a corner."""
        last = self._window
        if last is not None and last[0] == contour_scale:
            return last[1]
        w = self._window_at(contour_scale)
        self._window = (contour_scale, w)
        return w

    def _window_at(self, contour_scale: float) -> float:
        w = self._noise / math.tan(NORMAL_TILT)
        if w < _NORMAL_SPACING * self.spacing and self._noise < _CLEAN * self.spacing:
            return 0.0
        return min(max(w, _NORMAL_SPACING * self.spacing), _NORMAL_MAX * contour_scale)

    def normals(self, arc, *, half_width: float) -> np.ndarray:
        """The polygon's own inward unit normals at arc lengths ``arc``.

        Each is the normal of the line fitted (total least squares) to the
        vertices within ``half_width`` of arc length, oriented along the
        polygon's direction there; with fewer than two such vertices, the
        normal of the edge itself.

        Parameters
        ----------
        arc : array_like of shape (M,)
        half_width : float

        Returns
        -------
        ndarray of shape (M, 2)
        """
        arc = np.ascontiguousarray(np.atleast_1d(np.asarray(arc, dtype=float)))
        return window_normals(arc, float(half_width), self._pts, self._cum, self._length)
