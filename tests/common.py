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
