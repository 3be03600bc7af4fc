"""The pad fit as first written (numpy and a k-d tree's ball queries), kept as the
reference of the compiled :func:`fcgrasp._kernels.pads.pad_strips` behind
:func:`fcgrasp.gripper.fit.pad_fit`: an independent implementation of the same test.
The V-contact (a pad on a concave wall by its two edges) is written here with whole
arrays, its two-point push as a linear programme (scipy's HiGHS), not the kernel's
interval."""

import math

import numpy as np
from scipy.optimize import linprog


def push_margin(ql, nl, qr, nr, alpha):
    """The largest ``t`` with forces ``f_l, f_r`` at least ``t`` inside their friction cones
    (by each edge's half-plane) that sum to ``(1, 0)`` with no moment about the origin:
    an LP in ``(f_l, f_r, t)``; ``-inf`` when none exists."""
    rows, rhs = [], []
    for i, n in enumerate((nl, nr)):
        for sgn in (-1.0, 1.0):   # edge n turned by sgn * alpha; f on its inner side
            e = np.array([math.cos(sgn * alpha) * n[0] - math.sin(sgn * alpha) * n[1],
                          math.sin(sgn * alpha) * n[0] + math.cos(sgn * alpha) * n[1]])
            inner = -sgn * np.array([-e[1], e[0]])    # cross(e, f) * -sgn >= t
            row = np.zeros(5)
            row[2 * i:2 * i + 2] = -inner
            row[4] = 1.0
            rows.append(row)
            rhs.append(0.0)
    eq = np.array([[1, 0, 1, 0, 0], [0, 1, 0, 1, 0],
                   [-ql[1], ql[0], -qr[1], qr[0], 0]], dtype=float)
    res = linprog(np.array([0, 0, 0, 0, -1.0]), A_ub=np.array(rows), b_ub=np.array(rhs),
                  A_eq=eq, b_eq=np.array([1.0, 0.0, 0.0]), bounds=[(None, None)] * 4 + [(None, 1)],
                  method="highs")
    return -res.fun if res.status == 0 else -np.inf


def _wall_normal(samples, j, c, reach):
    """Unit normal at sample ``j`` by its neighbours ``reach`` away, ``(along, across)``,
    turned to ``. c >= 0``."""
    t = samples[(j + reach) % len(samples)] - samples[(j - reach) % len(samples)]
    n = np.array([-t[1], t[0]]) / np.hypot(*t)
    v = np.array([n @ c, n[1] * c[0] - n[0] * c[1]])
    return v if v[0] >= 0 else -v


def reference_v_contact(samples, p, c, *, jaw, back, tol, alpha):
    """``(fits, extent)`` of a pad meeting a concave wall by its two edges (the V-contact
    of :func:`fcgrasp.gripper.fit.pad_fit`), with whole arrays."""
    m = len(samples)
    h = 0.5 * jaw
    spacing = np.hypot(*np.diff(np.vstack([samples, samples[:1]]), axis=0).T).mean()
    rel = samples - p
    along = rel @ c
    across = rel[:, 1] * c[0] - rel[:, 0] * c[1]
    own = int(np.argmin(np.einsum("ij,ij->i", rel, rel)))
    steps = np.abs(np.arange(m) - own)
    face = np.minimum(steps, m - steps) * spacing <= jaw
    strip = np.abs(across) <= h
    sides = []
    for side in (across < 0, across > 0):
        idx = np.nonzero(strip & face & side)[0]
        if idx.size == 0:
            return False, 0.0
        # the most proud; of a level top, its outermost sample
        sides.append(idx[np.lexsort((np.abs(across[idx]), -along[idx]))[-1]])
    s_l, s_r = -along[sides[0]], -along[sides[1]]
    s = max(s_l, s_r)
    if s <= tol or min(s_l, s_r) < s - tol:
        return False, 0.0
    # met by the pad's edges: a neighbour of each side's most proud sample leaves the strip
    for j in sides:
        if not np.any(np.abs(across[[(j - 1) % m, (j + 1) % m]]) > h):
            return False, 0.0
    body = strip & (along >= -(s + back)) & (along <= -s + tol)
    if np.any(body & (~face | (along < -s - tol))):
        return False, 0.0
    reach = max(1, int(round(tol / spacing)))
    nl, nr = (_wall_normal(samples, j, c, reach) for j in sides)
    if nl[1] > -tol / h or nr[1] < tol / h:
        return False, 0.0
    q = [np.array([along[j], across[j]]) for j in sides]
    if push_margin(q[0], nl, q[1], nr, alpha) <= 0:
        return False, 0.0
    return True, float(np.ptp(np.append(across[body], 0.0)))


def _frames(points: np.ndarray):
    """Contacts ``(2B, 2)`` and their closing directions ``(2B, 2)`` of pairs ``(B, 2, 2)``."""
    p = np.asarray(points, dtype=float).reshape(-1, 2, 2)
    d = p[:, 1] - p[:, 0]
    c = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-300)[:, None]
    return p.reshape(-1, 2), np.stack([c, -c], axis=1).reshape(-1, 2)


def _tree(samples):
    from scipy.spatial import cKDTree

    return cKDTree(samples)


def _near(tree, centres, radius):
    """Pairs ``(contact, sample)`` with the sample within ``radius`` of the contact's centre.

    Returns
    -------
    k, m : ndarray of int
        Contact and sample indices of every near pair, grouped by contact.
    """
    lists = tree.query_ball_point(centres, r=radius)
    counts = np.fromiter((len(x) for x in lists), dtype=np.int64, count=len(lists))
    m = np.fromiter((i for x in lists for i in x), dtype=np.int64, count=int(counts.sum()))
    return np.repeat(np.arange(len(lists)), counts), m


def _group_max(values, k, n, empty=0.0):
    out = np.full(n, empty)
    np.maximum.at(out, k, values)
    return out


def _extent(across, patch, k, n):
    """Extent of ``across`` over the patch samples of each contact (the contact itself at 0)."""
    lo = np.zeros(n)
    hi = np.zeros(n)
    np.minimum.at(lo, k[patch], across[patch])
    np.maximum.at(hi, k[patch], across[patch])
    return hi - lo


def reference_pad_fit(samples, points, *, jaw: float, clearance: float, jaw_depth: float, tol: float,
            alpha: float | None = None):
    """Whether flat pads fit at contact pairs, and their contact lengths.

    A pad fits when nothing of the object stands proud of its contact inside
    the jaw's strip by more than ``tol``; or, with ``alpha``, when what it
    touches first is on the same face (within one pad width of the contact
    along the boundary) and the face from the contact to it is tilted against
    the pad by less than the friction angle: the pad then closes on it a
    little beside the contact and the grasp holds there. The rims of a notch
    deeper than ``tan(alpha)`` times its half-width, and another part of the
    object, do not pass.

    Parameters
    ----------
    samples : ndarray of shape (M, 2)
        The object's boundary, in order (:func:`boundary_samples`).
    points : ndarray of shape (B, 2, 2)
        Contact pairs.
    jaw, clearance, jaw_depth : float
        The gripper (:class:`~fcgrasp.gripper.Gripper`).
    tol : float
        Contact tolerance.
    alpha : float, optional
        Friction-cone half-angle, radians.

    Returns
    -------
    fits : ndarray of bool, shape (B, 2)
    protrusion : ndarray of shape (B, 2)
        How far the object stands proud of the contact inside the jaw's strip
        (0 when nothing does).
    length : ndarray of shape (B, 2)
        Contact length.
    """
    p, c = _frames(points)
    n = p.shape[0]
    reach = float(np.hypot(0.5 * jaw, clearance + jaw_depth + tol))
    tree = _tree(samples)
    k, m = _near(tree, p, reach)
    rel = samples[m] - p[k]
    along = np.einsum("ij,ij->i", rel, c[k])      # > 0: into the object, towards the other
    across = rel[:, 1] * c[k, 0] - rel[:, 0] * c[k, 1]
    strip = np.abs(across) <= 0.5 * jaw
    body = strip & (along >= -(clearance + jaw_depth))
    proud = np.where(body, -along, -np.inf)
    protrusion = _group_max(proud, k, n, empty=0.0).clip(min=0.0)
    fits = protrusion <= tol
    length = _extent(across, strip & (np.abs(along) <= tol), k, n)
    if alpha is not None and not fits.all():
        # what each pad touches first: the most proud sample of its strip
        order = np.lexsort((-proud, k))
        first = np.ones(order.size, dtype=bool)
        first[1:] = k[order][1:] != k[order][:-1]
        row = np.full(n, -1)
        row[k[order][first]] = order[first]
        own = tree.query(p)[1]
        bad = np.nonzero(~fits & (row >= 0))[0]
        r = row[bad]
        # the face from the contact to it, against the pad's face: tilted by less than the
        # friction angle, and the same face (within one pad width along the boundary); the
        # jaw's body, from where the pad lands, clear of what lies beyond its reach
        tilt = np.arctan2(protrusion[bad], np.abs(across[r]))
        steps = np.abs(m[r] - own[bad])
        steps = np.minimum(steps, samples.shape[0] - steps)
        seg = np.hypot(*np.diff(np.vstack([samples, samples[:1]]), axis=0).T)
        tilted = (tilt <= alpha) & (steps * seg.mean() <= jaw)
        back = clearance + jaw_depth
        for i, b in enumerate(bad):
            v, extent = reference_v_contact(samples, p[b], c[b], jaw=jaw, back=back, tol=tol,
                                            alpha=alpha)
            if v:
                fits[b], length[b] = True, extent
                continue
            rel_b = samples - p[b]
            al = rel_b @ c[b]
            ac = rel_b[:, 1] * c[b, 0] - rel_b[:, 0] * c[b, 1]
            beyond = (np.abs(ac) <= 0.5 * jaw) & (al < -back) & (al >= -(protrusion[b] + back))
            fits[b] = tilted[i] and not beyond.any()
    shape = np.shape(points)[:-2] + (2,)
    return fits.reshape(shape), protrusion.reshape(shape), length.reshape(shape)
