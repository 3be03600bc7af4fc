"""Shared test shapes and helpers (imported by the test modules)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fcgrasp.shapes import ellipse, star, superellipse

MU = 0.364
ALPHA = math.atan(MU)
SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def exact_shapes():
    """Analytic contours of several kinds (convex and concave)."""
    return {
        "ellipse": ellipse(3.0, 2.0, center=(1.0, -2.0), angle=0.3),
        "thin_ellipse": ellipse(4.0, 0.5),
        "superellipse": superellipse(2.0, 1.0, exponent=4.0),
        "star5": star(amplitude=0.2, lobes=5),
        "star6": star(amplitude=0.15, lobes=6, radius=2.0),
    }


def convex_shapes():
    return {
        "ellipse": ellipse(3.0, 2.0),
        "thin_ellipse": ellipse(4.0, 0.5, angle=0.7),
        "superellipse": superellipse(2.0, 1.0, exponent=4.0),
        "mild_star": star(amplitude=0.02, lobes=3),
    }


def ellipse_points(a, b, n, *, phase=0.0):
    """Points of the ellipse (a cos t, b sin t) at n parameter values."""
    t = phase + 2 * np.pi * np.arange(n) / n
    return np.column_stack([a * np.cos(t), b * np.sin(t)])


def blob_points(n=400):
    """A smooth, asymmetric convex-ish outline (no symmetry: one best grasp)."""
    t = 2 * np.pi * np.arange(n) / n
    r = 2.0 + 0.35 * np.cos(2 * t + 0.4) + 0.12 * np.sin(3 * t + 1.1) + 0.05 * np.cos(5 * t)
    return np.column_stack([1.3 * r * np.cos(t), r * np.sin(t)])


def exact_theta(points, normals):
    """theta1, theta2 of eq. (5)-(6) from points and unit normals (2, 2).

    The angle between two unit vectors as atan2(|cross|, dot): the same
    angle as eq. (5)'s arccos, without its loss of digits near 0
    (arccos(1 - eps) is only good to ~1.5e-8 rad).
    """
    d = points[1] - points[0]
    ell = d / np.linalg.norm(d)
    out = []
    for n, v in ((normals[0], ell), (normals[1], -ell)):
        out.append(math.atan2(abs(n[0] * v[1] - n[1] * v[0]), n @ v))
    return np.array(out)


def ellipse_frame(a, b, t):
    """Exact point, inward unit normal and curvature of (a cos t, b sin t)."""
    p = np.column_stack([a * np.cos(t), b * np.sin(t)])
    dp = np.column_stack([-a * np.sin(t), b * np.cos(t)])
    sp = np.linalg.norm(dp, axis=1)
    tau = dp / sp[:, None]
    n = np.column_stack([-tau[:, 1], tau[:, 0]])
    kappa = a * b / sp**3
    return p, n, kappa


def superellipse_normals(points, a, b, n):
    """Exact inward unit normals of |x/a|^n + |y/b|^n = 1 at (nearby) points (B, 2)."""
    x, y = points[:, 0], points[:, 1]
    gx = n * np.abs(x / a) ** (n - 1) * np.sign(x) / a
    gy = n * np.abs(y / b) ** (n - 1) * np.sign(y) / b
    g = np.column_stack([gx, gy])
    return -g / np.linalg.norm(g, axis=1)[:, None]


def superellipse_residual(points, a, b, n):
    return np.abs(np.abs(points[:, 0] / a) ** n + np.abs(points[:, 1] / b) ** n - 1)


def fd_gradient(f, s, h):
    """4th-order central differences of ``f`` in each of the two arc lengths of ``s`` (..., 2).

    Returns an array of shape ``f(s).shape + (2,)``: the last axis is d/ds1, d/ds2.
    """
    out = []
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        out.append((-f(s + 2 * e) + 8 * f(s + e) - 8 * f(s - e) + f(s - 2 * e)) / (12 * h))
    return np.stack(out, axis=-1)


def run_cli(*args, cwd=None, timeout=300):
    """``python -m fcgrasp ARGS`` in a real subprocess (text output captured).

    Keep one such test per command (start-up, exit code, stdout as a user sees
    it); usage errors and options are tested in process with :func:`call_cli`.
    """
    import os
    import subprocess
    import sys

    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "fcgrasp", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, env=env, timeout=timeout)


def call_cli(capsys, *args):
    """``fcgrasp ARGS`` in process: ``(exit code, stdout, stderr)``."""
    from fcgrasp.cli.main import main

    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


# ---------------------------------------------------------------------------
# Issue 11: does a reported grasp hold on the INPUT? An independent check (plain numpy,
# brute force, none of fcgrasp's geometry) and the fuzzed outlines it is run on.
#
# The rule, decided once here:
# * A contact is on the input polygon if its distance to the nearest edge (point-to-segment,
#   over every edge) is at most ``dist_tol``.
# * Its admissible normals are those of every polygon point within ``dist_tol`` of it (the
#   contact is only known to that distance): the inward normal of each edge the disc of
#   radius ``dist_tol`` meets, and at each vertex inside the disc the whole cone between its two
#   edges' normals (a finger on a corner may push along any normal of the corner's normal cone;
#   a collinear vertex has a cone of one direction).
# * The grasp holds if the chord between the two reported points is within ``alpha`` of an
#   admissible normal at contact 1 and its reverse within ``alpha`` of one at contact 2, up to
#   the chord's own uncertainty ``(d1 + d2) / |chord|`` (the feet are that far from the points).
# For a smooth curve the test knows exactly (``RadialCurve``), the normals are the exact curve's
# at the nearest point of the curve, with a slack for what the input can tell about them
# (``smooth_normal_slack``); the distance is still to the input polygon (the grasp is on it).

from dataclasses import dataclass  # noqa: E402  (issue 11 helpers below)

#: A contact may lie this far (times R) from the input polygon ...
ON_INPUT_DISTANCE_R = 3e-3
#: ... plus this many standard deviations of the input's noise.
ON_INPUT_DISTANCE_NOISE = 5.0
#: Slack on the angles for the numerics of the fit and the kernels (radians).
ANGLE_SLACK = math.radians(0.25)
#: The longest window (times R) over which an outline's own normal can be estimated: beyond
#: it the curve bends. Noise sigma tilts a normal estimated over it by about sigma / window ...
NOISE_WINDOW_R = 0.25
#: ... and a grasp may use this many of those tilts.
NOISE_TILTS = 3.0


def _as_polygon(poly):
    p = np.asarray(poly, dtype=float)
    if np.allclose(p[0], p[-1]):
        p = p[:-1]
    return p


def polygon_orientation(poly) -> float:
    """+1 for a counter-clockwise polygon, -1 for a clockwise one (shoelace)."""
    p = _as_polygon(poly)
    x, y = p[:, 0] - p[:, 0].mean(), p[:, 1] - p[:, 1].mean()
    return 1.0 if np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0 else -1.0


def polygon_edge_normals(poly) -> np.ndarray:
    """Inward unit normals of the edges ``(p_k, p_{k+1})`` of a closed polygon (either
    orientation)."""
    p = _as_polygon(poly)
    e = np.roll(p, -1, axis=0) - p
    t = e / np.linalg.norm(e, axis=1)[:, None]
    return polygon_orientation(p) * np.column_stack([-t[:, 1], t[:, 0]])


def segment_distances(poly, q):
    """Distance from ``q`` (2,) to every edge of a closed polygon, the feet and their parameters."""
    p = _as_polygon(poly)
    e = np.roll(p, -1, axis=0) - p
    len2 = np.einsum("ki,ki->k", e, e)
    t = np.clip(np.einsum("ki,ki->k", q - p, e) / len2, 0.0, 1.0)
    foot = p + t[:, None] * e
    return np.linalg.norm(foot - q, axis=1), foot, t


def brute_nearest(poly, q):
    """Nearest point of a closed polygon's edges to each query point: ``(distance, point)``."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    d = np.empty(q.shape[0])
    f = np.empty_like(q)
    for i, qi in enumerate(q):
        dist, foot, _ = segment_distances(poly, qi)
        k = int(np.argmin(dist))
        d[i], f[i] = dist[k], foot[k]
    return d, f


def angle_between(u, v) -> float:
    """Angle between two vectors (atan2: exact near 0 and near pi)."""
    return math.atan2(abs(u[0] * v[1] - u[1] * v[0]), u[0] * v[0] + u[1] * v[1])


def angle_to_cone(u, a, b) -> float:
    """Angle from direction ``u`` to the cone between unit vectors ``a`` and ``b`` (the
    smaller arc)."""
    ab = angle_between(a, b)
    ua, ub = angle_between(u, a), angle_between(u, b)
    if ua + ub <= ab + 1e-12:
        return 0.0
    return min(ua, ub)


def polygon_admissible_angle(poly, q, u, dist_tol, vertex_tol=None):
    """Smallest angle between ``u`` and an admissible inward normal of the polygon at contact ``q``
    (module rule above), and the contact's distance to the polygon. ``vertex_tol`` (default
    ``dist_tol``) widens the corners alone: the cone of every vertex within it is admissible."""
    p = _as_polygon(poly)
    dist, _, t = segment_distances(p, q)
    normals = polygon_edge_normals(p)
    k0 = int(np.argmin(dist))
    near = np.nonzero(dist <= dist_tol)[0]
    if near.size == 0:  # off the polygon: judge by the nearest edge all the same (reported only)
        near = np.array([k0])
    best = min(angle_between(u, normals[k]) for k in near)
    n = p.shape[0]
    vtol = dist_tol if vertex_tol is None else vertex_tol
    for v in np.nonzero(np.linalg.norm(p - q, axis=1) <= max(vtol, dist[k0]))[0]:
        best = min(best, angle_to_cone(u, normals[(v - 1) % n], normals[v]))
    return best, float(dist[k0])


@dataclass(frozen=True)
class OnInput:
    """What the independent check found: ``holds``; per contact the angle to the admissible
    normals ``theta`` and the distance to the input ``distance``; the limits used."""

    holds: bool
    theta: np.ndarray
    distance: np.ndarray
    alpha: float
    angle_limit: float
    dist_tol: float

    def describe(self) -> str:
        return (f"theta {np.degrees(self.theta).round(3)} deg (limit "
                f"{math.degrees(self.angle_limit):.3f}, alpha {math.degrees(self.alpha):.3f}), "
                f"distance {self.distance} (limit {self.dist_tol:.3g})")


def polygon_grasp_holds(poly, points, mu, *, dist_tol, vertex_tol=None) -> OnInput:
    """Whether contacts ``points`` (2, 2) with friction ``mu`` hold on the polygon ``poly``
    (``vertex_tol``: see :func:`polygon_admissible_angle`)."""
    points = np.asarray(points, dtype=float)
    alpha = math.atan(mu)
    chord = points[1] - points[0]
    length = float(np.linalg.norm(chord))
    if length == 0.0:
        return OnInput(False, np.array([np.pi, np.pi]), np.zeros(2), alpha, alpha, dist_tol)
    u = chord / length
    th1, d1 = polygon_admissible_angle(poly, points[0], u, dist_tol, vertex_tol)
    th2, d2 = polygon_admissible_angle(poly, points[1], -u, dist_tol, vertex_tol)
    limit = alpha + (d1 + d2) / length + 1e-9
    theta, dist = np.array([th1, th2]), np.array([d1, d2])
    holds = bool(theta.max() <= limit and dist.max() <= dist_tol)
    return OnInput(holds, theta, dist, alpha, limit, dist_tol)


def polygon_scale(poly) -> float:
    """R = perimeter / (2 pi) of a closed polygon."""
    p = _as_polygon(poly)
    return float(np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1).sum() / (2 * math.pi))


class RadialCurve:
    """An exact star-shaped curve ``c + size Rot(angle) r(phi) (cos phi, sin phi)``,
    ``r = 1 + sum_k a_k cos(k phi) + b_k sin(k phi)`` (k = 1..K), counter-clockwise in phi.

    Simple whenever ``r > 0``; every quantity here is from the formula (no fitting).
    """

    def __init__(self, a, b, *, size=1.0, center=(0.0, 0.0), angle=0.0):
        self.a = np.asarray(a, dtype=float)
        self.b = np.asarray(b, dtype=float)
        self.k = np.arange(1, self.a.size + 1)
        self.size = float(size)
        self.center = np.asarray(center, dtype=float)
        c, s = math.cos(angle), math.sin(angle)
        self.rot = np.array([[c, -s], [s, c]])
        dense = np.linspace(0.0, 2 * math.pi, 8193)
        self._dense_phi = dense[:-1]
        self._dense = self.point(self._dense_phi)
        seg = np.linalg.norm(np.diff(self.point(dense), axis=0), axis=1)
        self.length = float(seg.sum())
        self.scale = self.length / (2 * math.pi)

    def _r(self, phi):
        phi = np.asarray(phi, dtype=float)[..., None]
        r = 1.0 + np.sum(self.a * np.cos(self.k * phi) + self.b * np.sin(self.k * phi), axis=-1)
        dr = np.sum(self.k * (-self.a * np.sin(self.k * phi) + self.b * np.cos(self.k * phi)),
                    axis=-1)
        return r, dr

    def point(self, phi) -> np.ndarray:
        r, _ = self._r(phi)
        phi = np.asarray(phi, dtype=float)
        local = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)
        return self.center + self.size * local @ self.rot.T

    def tangent(self, phi) -> np.ndarray:
        r, dr = self._r(phi)
        phi = np.asarray(phi, dtype=float)
        d = np.stack([dr * np.cos(phi) - r * np.sin(phi), dr * np.sin(phi) + r * np.cos(phi)],
                     axis=-1) @ self.rot.T
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def normal(self, phi) -> np.ndarray:
        """Inward unit normals (the curve is counter-clockwise)."""
        t = self.tangent(phi)
        return np.stack([-t[..., 1], t[..., 0]], axis=-1)

    def nearest(self, q):
        """Parameters and distances of the curve's nearest points to ``q`` (M, 2): the
        nearest of 8192 samples, refined by golden-section search over its two intervals."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        d2 = ((self._dense[None, :, :] - q[:, None, :]) ** 2).sum(axis=2)
        i = np.argmin(d2, axis=1)
        h = self._dense_phi[1]
        lo, hi = self._dense_phi[i] - h, self._dense_phi[i] + h
        g = (math.sqrt(5) - 1) / 2

        def f(phi):
            return ((self.point(phi) - q) ** 2).sum(axis=1)

        for _ in range(60):
            x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
            left = f(x1) < f(x2)
            hi = np.where(left, x2, hi)
            lo = np.where(left, lo, x1)
        phi = 0.5 * (lo + hi)
        return phi, np.sqrt(f(phi))

    def sample(self, phi, noise=0.0, rng=None) -> np.ndarray:
        """Points at ``phi``, displaced along the exact normal by N(0, noise) (input units)."""
        pts = self.point(phi)
        if noise > 0.0:
            pts = pts + rng.normal(0.0, noise, size=len(phi))[:, None] * self.normal(phi)
        return pts


def _around(phi_samples, phi):
    """The input samples' parameters from two before ``phi`` to one after, increasing."""
    ph = np.sort(np.mod(phi_samples, 2 * math.pi))
    n = ph.size
    k = int(np.searchsorted(ph, phi % (2 * math.pi))) % n  # the sample after phi
    idx = [(k + j) % n for j in (-2, -1, 0, 1)]
    out = ph[idx].copy()
    for j in range(1, 4):
        while out[j] <= out[j - 1]:
            out[j] += 2 * math.pi
    return out


def smooth_normal_slack(curve, phi_samples, phi, noise) -> float:
    """What the input can tell about the exact normal at ``phi``: the turning of the exact
    normal over the input segment it lies on (the sampling's resolution) plus
    ``NOISE_TILTS`` noise tilts over the longest window, plus ``ANGLE_SLACK``."""
    ph = _around(phi_samples, phi)
    span = np.linspace(ph[1], ph[2], 64)
    n0 = curve.normal(np.array([phi]))[0]
    turning = max(angle_between(n0, m) for m in curve.normal(span))
    tilt = math.atan(NOISE_TILTS * noise / (NOISE_WINDOW_R * curve.scale))
    return turning + tilt + ANGLE_SLACK


def smooth_sagitta(curve, phi_samples, phi) -> float:
    """How far the exact curve strays from the chords of the clean input over the three
    input segments around ``phi``: the resolution of the input polygon there."""
    ph = _around(phi_samples, phi)
    worst = 0.0
    for lo, hi in zip(ph[:-1], ph[1:]):
        a, b = curve.point(np.array([lo, hi]))
        arc = curve.point(np.linspace(lo, hi, 33))
        e = b - a
        t = np.clip((arc - a) @ e / (e @ e), 0, 1)
        worst = max(worst, float(np.linalg.norm(a + t[:, None] * e - arc, axis=1).max()))
    return worst


def input_distance_tol(scale, noise=0.0) -> float:
    """The distance a contact may lie from the input polygon (input units)."""
    return ON_INPUT_DISTANCE_R * scale + ON_INPUT_DISTANCE_NOISE * noise


def curve_grasp_holds(curve, poly, phi_samples, points, mu, *, noise) -> OnInput:
    """Whether contacts ``points`` (2, 2) hold on a sampled exact curve.

    Each contact is on the input polygon ``poly`` and near the exact curve: within
    :func:`input_distance_tol` plus the polygon's own sagitta there (:func:`smooth_sagitta`:
    between far-apart samples the input says nothing closer), and the chord is inside both
    friction cones by the exact curve's normals at its nearest points, up to
    :func:`smooth_normal_slack` and the chord's uncertainty ``(d1 + d2) / |chord|``.
    ``distance`` reports the distance beyond the sagitta (input or exact, the larger)."""
    points = np.asarray(points, dtype=float)
    alpha = math.atan(mu)
    dist_tol = input_distance_tol(curve.scale, noise)
    d_in, _ = brute_nearest(poly, points)
    phi, d_ex = curve.nearest(points)
    chord = points[1] - points[0]
    length = float(np.linalg.norm(chord))
    if length == 0.0:
        return OnInput(False, np.array([np.pi, np.pi]), d_in, alpha, alpha, dist_tol)
    u = chord / length
    n = curve.normal(phi)
    theta = np.array([angle_between(n[0], u), angle_between(n[1], -u)])
    slack = np.array([smooth_normal_slack(curve, phi_samples, p, noise) for p in phi])
    sag = np.array([smooth_sagitta(curve, phi_samples, p) for p in phi])
    excess = theta - slack - (d_ex.sum() / length)
    distance = np.maximum(d_in, d_ex) - sag
    holds = bool(excess.max() <= alpha and distance.max() <= dist_tol)
    return OnInput(holds, theta, distance, alpha, alpha + float((theta - excess).max()), dist_tol)


# --- fuzzed outlines ---------------------------------------------------------------------

def uneven_phases(rng, n, ratio):
    """``n`` increasing angles over one turn whose gaps are log-uniform over ``[1, ratio]``."""
    gaps = np.exp(rng.uniform(0.0, math.log(ratio), n)) if ratio > 1 else np.ones(n)
    phi = np.concatenate([[0.0], np.cumsum(gaps[:-1])]) * (2 * math.pi / gaps.sum())
    return phi + rng.uniform(0, 2 * math.pi)


def random_radial_curve(rng, *, harmonics=None, size=None):
    """A random smooth star-shaped curve: 1-5 harmonics, total amplitude <= 0.5, random size
    (log-uniform 1e-3..1e3), centre and rotation."""
    k = int(rng.integers(1, 6)) if harmonics is None else harmonics
    amp = rng.dirichlet(np.ones(k)) * rng.uniform(0.05, 0.5) / np.sqrt(np.arange(1, k + 1))
    ph = rng.uniform(0, 2 * math.pi, k)
    size = 10 ** rng.uniform(-3, 3) if size is None else size
    return RadialCurve(amp * np.cos(ph), amp * np.sin(ph), size=size,
                       center=rng.uniform(-5, 5, 2) * size * 10 ** rng.uniform(-1, 2),
                       angle=rng.uniform(0, 2 * math.pi))


def edge_sampled(vertices, per_edge) -> np.ndarray:
    """A polygon sampled along its edges: ``per_edge[k]`` points on edge k, its vertex first."""
    v = np.asarray(vertices, dtype=float)
    per = np.broadcast_to(np.asarray(per_edge), (v.shape[0],))
    out = []
    for k in range(v.shape[0]):
        t = np.arange(per[k]) / per[k]
        out.append(v[k] + t[:, None] * (v[(k + 1) % v.shape[0]] - v[k]))
    return np.vstack(out)


def star_polygon(rng, n_vertices, *, r_low=0.25, r_high=1.0):
    """Vertices of a random star polygon: sorted random angles (gaps at least a fifth of the
    mean) and radii uniform in ``[r_low, r_high]`` (simple: star-shaped from the origin)."""
    gaps = rng.uniform(0.2, 1.8, n_vertices)
    ang = np.cumsum(gaps) * (2 * math.pi / gaps.sum())
    r = rng.uniform(r_low, r_high, n_vertices)
    return np.column_stack([r * np.cos(ang), r * np.sin(ang)])


def random_triangle(rng, min_angle_deg=15.0):
    """A random triangle with every angle at least ``min_angle_deg``."""
    while True:
        v = rng.normal(size=(3, 2))
        ang = []
        for k in range(3):
            a, b = v[(k + 1) % 3] - v[k], v[(k - 1) % 3] - v[k]
            ang.append(math.degrees(angle_between(a, b)))
        if min(ang) >= min_angle_deg:
            return v


def regular_polygon(n, phase=math.pi / 2):
    a = phase + 2 * math.pi * np.arange(n) / n
    return np.column_stack([np.cos(a), np.sin(a)])


def place(pts, rng=None, *, size=1.0, center=(0.0, 0.0), angle=0.0, reverse=False):
    """Points scaled, rotated, moved, and optionally reversed in order."""
    c, s = math.cos(angle), math.sin(angle)
    out = np.asarray(center) + size * np.asarray(pts) @ np.array([[c, -s], [s, c]]).T
    return out[::-1].copy() if reverse else out


def brute_self_intersects(poly) -> bool:
    """Whether a closed polygon's non-adjacent edges cross or touch (sweep over x, exact
    orientation tests; independent of fcgrasp's)."""
    p = _as_polygon(poly)
    n = p.shape[0]
    a, b = p, np.roll(p, -1, axis=0)
    xmin, xmax = np.minimum(a[:, 0], b[:, 0]), np.maximum(a[:, 0], b[:, 0])
    ymin, ymax = np.minimum(a[:, 1], b[:, 1]), np.maximum(a[:, 1], b[:, 1])
    order = np.argsort(xmin)
    xs = xmin[order]

    def orient(p0, p1, p2):
        return np.sign((p1[..., 0] - p0[..., 0]) * (p2[..., 1] - p0[..., 1])
                       - (p1[..., 1] - p0[..., 1]) * (p2[..., 0] - p0[..., 0]))

    for pos, i in enumerate(order):
        stop = np.searchsorted(xs, xmax[i], side="right")
        j = order[pos + 1:stop]
        j = j[(ymin[j] <= ymax[i]) & (ymax[j] >= ymin[i])]
        j = j[(j != (i + 1) % n) & (j != (i - 1) % n)]
        if j.size == 0:
            continue
        o1, o2 = orient(a[i], b[i], a[j]), orient(a[i], b[i], b[j])
        o3, o4 = orient(a[j], b[j], a[i]), orient(a[j], b[j], b[i])
        if np.any((o1 != o2) & (o3 != o4)) or np.any((o1 == 0) & (o2 == 0)
                                                      & (xmin[j] <= xmax[i])):
            return True
    return False


FUZZ_KINDS = ("smooth", "smooth_noisy", "jagged", "star_jitter", "triangle", "pentagon")


@dataclass(frozen=True)
class FuzzCase:
    """A fuzzed outline: ``points`` as a user gives them, and what the test knows about them:
    the exact ``curve`` and its sample parameters ``phi`` and ``noise`` (input units) for a
    smooth kind, the ``polygon`` (its true vertices) for a polygonal one."""

    kind: str
    points: np.ndarray
    mu: float
    curve: object = None
    phi: np.ndarray = None
    noise: float = 0.0
    polygon: np.ndarray = None

    @property
    def scale(self) -> float:
        return self.curve.scale if self.curve is not None else polygon_scale(self.polygon)

    def check(self, points, *, vertex_tol=None) -> OnInput:
        """The independent check of contacts ``points`` (2, 2) on this input (``vertex_tol``
        widens a polygon's corners: :func:`polygon_admissible_angle`)."""
        if self.curve is not None:
            return curve_grasp_holds(self.curve, self.points, self.phi, points, self.mu,
                                     noise=self.noise)
        return polygon_grasp_holds(self.points, points, self.mu,
                                   dist_tol=input_distance_tol(self.scale), vertex_tol=vertex_tol)


def smooth_case(rng, *, n, ratio=1.0, noise_r=0.0, mu=0.364, size=None, reverse=False,
                kind="smooth"):
    """A random radial curve sampled at ``n`` points (gap ratio up to ``ratio``), with normal
    noise ``noise_r`` times R."""
    curve = random_radial_curve(rng, size=size)
    phi = uneven_phases(rng, n, ratio)
    noise = noise_r * curve.scale
    pts = curve.sample(phi, noise, rng)
    if reverse:
        pts, phi = pts[::-1].copy(), phi[::-1].copy()
    return FuzzCase(kind, pts, float(mu), curve=curve, phi=phi, noise=noise)


def polygon_case(rng, kind, vertices, *, per_edge, mu=0.364, size=None, reverse=False):
    """A polygon sampled along its edges, placed at a random size, centre and rotation, its
    first point a random one."""
    size = 10 ** rng.uniform(-3, 3) if size is None else size
    v = place(vertices, size=size, center=rng.uniform(-5, 5, 2) * size * 10 ** rng.uniform(-1, 2),
              angle=rng.uniform(0, 2 * math.pi))
    pts = edge_sampled(v, per_edge)
    pts = np.roll(pts, -int(rng.integers(pts.shape[0])), axis=0)
    if reverse:
        pts = pts[::-1].copy()
    return FuzzCase(kind, pts, float(mu), polygon=v)


def fuzz_case(rng, kind, mu=None) -> FuzzCase:
    """One fuzzed outline of a kind of :data:`FUZZ_KINDS` (all its randomness from ``rng``)."""
    mu = float(10 ** rng.uniform(-0.7, 0.0)) if mu is None else mu  # 0.2 .. 1
    reverse = bool(rng.integers(2))
    if kind in ("smooth", "smooth_noisy"):
        n = int(round(10 ** rng.uniform(math.log10(30), math.log10(5000))))
        ratio = 1.0 if rng.random() < 0.4 else float(10 ** rng.uniform(0, math.log10(2000)))
        noise_r = 0.0 if kind == "smooth" else float(10 ** rng.uniform(-4, math.log10(3e-3)))
        return smooth_case(rng, n=n, ratio=ratio, noise_r=noise_r, mu=mu, reverse=reverse,
                           kind=kind)
    if kind == "jagged":
        v = star_polygon(rng, int(rng.integers(5, 41)))
    elif kind == "star_jitter":
        v = star_polygon(rng, int(rng.integers(5, 41)), r_low=0.85, r_high=1.0)
    elif kind == "triangle":
        v = random_triangle(rng)
    elif kind == "pentagon":
        v = regular_polygon(5)
    else:
        raise ValueError(kind)
    per = rng.integers(5, 61, v.shape[0]) if rng.random() < 0.5 else int(rng.integers(5, 61))
    return polygon_case(rng, kind, v, per_edge=per, mu=mu, reverse=reverse)
