"""Force-closure errors, quality and their Jacobians (Sections III-IV, Appendix).

For contacts ``p1 = p(s1)``, ``p2 = p(s2)`` with unit inward normals ``n1, n2``:

* ``theta_i`` (eq. (5)-(6)) is the angle between the joining line and the
  inward normal at contact ``i``; the grasp is force closure when
  ``max(theta1, theta2) <= alpha = atan(mu)``, with quality
  ``m = (alpha - max theta) / alpha`` (Section IV).
* The control laws use *signed* angles ``phi_i`` (``theta_i = |phi_i|``) from
  ``atan2``: ``phi1`` is the angle from ``n1`` to ``l12 = (p2 - p1)/|p2 - p1|``
  and ``phi2`` the angle from ``n2`` to ``l21 = -l12``. Since
  ``theta dtheta = phi dphi``, ``V = (phi1**2 + phi2**2)/2`` is the paper's
  ``V_theta`` and its gradient ``J^T phi`` equals ``A1^T e1 + A2^T e2`` of
  eq. (8) -- but stays exact at the goal, where the Appendix's
  ``k = -1/sqrt(1 - x**2)`` is singular (``0 * inf``).

The compiled form is :mod:`fcgrasp._kernels.pair`; conventions:
``docs/conventions.md``.

With ``d = |p2 - p1|``, ``lp = l12`` rotated by +90 degrees and signed
curvature ``kappa`` (``dn/ds = -kappa tau``), the Jacobian of
``phi = (phi1, phi2)`` with respect to ``(s1, s2)`` is::

    J = [[-lp.tau1/d - kappa1,  lp.tau2/d         ],
         [-lp.tau1/d,           lp.tau2/d - kappa2]]
"""

from __future__ import annotations

import math

import numpy as np

from .. import checks
from .._kernels.pair import pair_states

__all__ = ["friction_half_angle", "contact_errors", "signed_errors", "quality", "quality_of",
           "is_force_closure", "error_jacobian", "appendix_jacobians",
           "lyapunov_gradient"]


def friction_half_angle(mu) -> float:
    """Half-angle ``alpha = atan(mu)`` of the friction cone, in radians.

    Raises
    ------
    ValueError
        If ``mu`` is not a positive finite number.
    """
    return math.atan(checks.positive(mu, "mu"))


def _as_pairs(s) -> tuple[np.ndarray, tuple]:
    arr = np.asarray(s, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise ValueError(f"s: wrong shape {arr.shape}, expected (..., 2)")
    if not np.isfinite(arr).all():
        raise ValueError("s: contains NaN or infinite values")
    return np.ascontiguousarray(arr.reshape(-1, 2)), arr.shape[:-1]


def _states(contour, s):
    pairs, shape = _as_pairs(s)
    return pair_states(pairs, contour.curve), shape


def signed_errors(contour, s) -> np.ndarray:
    """Signed angles ``(phi1, phi2)`` in radians, ``theta_i = |phi_i|``.

    Parameters
    ----------
    contour : Contour
    s : array_like of shape (..., 2)
        Arc lengths ``(s1, s2)`` of contact pairs.

    Returns
    -------
    ndarray of shape (..., 2)
    """
    st, shape = _states(contour, s)
    return st[:, :2].reshape(shape + (2,))


def contact_errors(contour, s) -> np.ndarray:
    """The force-closure errors ``(theta1, theta2)`` of eq. (5)-(6), radians.

    Parameters
    ----------
    contour : Contour
    s : array_like of shape (..., 2)

    Returns
    -------
    ndarray of shape (..., 2)
        In ``[0, pi]``.
    """
    return np.abs(signed_errors(contour, s))


def quality(theta, mu) -> np.ndarray:
    """Grasp quality ``m = (alpha - max(theta1, theta2)) / alpha`` (Section IV).

    Parameters
    ----------
    theta : array_like of shape (..., 2)
        Errors in radians.
    mu : float
        Friction coefficient.

    Returns
    -------
    ndarray of shape (...)
        ``m <= 1``; ``m >= 0`` exactly when the pair is force closure.
    """
    return quality_of(np.max(np.asarray(theta, dtype=float), axis=-1), friction_half_angle(mu))


def quality_of(theta_max, alpha):
    """``m = (alpha - theta_max) / alpha``: the one quality formula, from the largest
    error and the cone's half-angle (both radians; arrays broadcast)."""
    return (alpha - theta_max) / alpha


def is_force_closure(theta, mu) -> np.ndarray:
    """Whether each contact lies in the other's friction cone: ``max theta <= alpha``.

    Parameters
    ----------
    theta : array_like of shape (..., 2)
    mu : float

    Returns
    -------
    ndarray of bool, shape (...)
    """
    alpha = friction_half_angle(mu)
    return np.max(np.asarray(theta, dtype=float), axis=-1) <= alpha


def error_jacobian(contour, s) -> np.ndarray:
    """Jacobian ``J = d(phi1, phi2)/d(s1, s2)`` of the signed errors.

    Parameters
    ----------
    contour : Contour
    s : array_like of shape (..., 2)

    Returns
    -------
    ndarray of shape (..., 2, 2)
        ``J[..., i, j] = d phi_i / d s_j``.
    """
    st, shape = _states(contour, s)
    return st[:, 2:6].reshape(shape + (2, 2))


def lyapunov_gradient(contour, s) -> np.ndarray:
    """Gradient of ``V_theta = (theta1**2 + theta2**2)/2`` with respect to ``(s1, s2)``.

    This is ``A1^T e1 + A2^T e2`` of eq. (8), computed as ``J^T phi``, which is
    finite and exact at ``theta = 0``.

    Parameters
    ----------
    contour : Contour
    s : array_like of shape (..., 2)

    Returns
    -------
    ndarray of shape (..., 2)
    """
    st, shape = _states(contour, s)
    phi = st[:, :2]
    jac = st[:, 2:6].reshape(-1, 2, 2)
    return np.einsum("bij,bi->bj", jac, phi).reshape(shape + (2,))


def appendix_jacobians(contour, s) -> tuple[np.ndarray, np.ndarray]:
    """``A1`` and ``A2`` exactly as written in the Appendix, eq. (29)-(35).

    Singular at ``theta_i = 0`` and ``pi`` (``k_i`` is infinite); kept as the
    reference the compiled law is tested against.

    Parameters
    ----------
    contour : Contour
    s : array_like of shape (..., 2)

    Returns
    -------
    A1, A2 : ndarray of shape (..., 2)
        ``theta1_dot = A1 u`` and ``theta2_dot = A2 u`` with ``u = (s1_dot, s2_dot)``.
    """
    pairs, shape = _as_pairs(s)
    f1 = contour.evaluate(pairs[:, 0])
    f2 = contour.evaluate(pairs[:, 1])
    p1, p2 = f1.points, f2.points
    tau1, tau2 = f1.tangents, f2.tangents  # tau = dp/ds, unit for arc length
    n1, n2 = f1.normals, f2.normals
    dn1, dn2 = f1.normal_derivative, f2.normal_derivative
    eye = np.eye(2)

    def proj(v):
        return eye[None] - v[:, :, None] * v[:, None, :]

    diff = p2 - p1
    dist = np.linalg.norm(diff, axis=1)
    l12 = diff / dist[:, None]
    l21 = -l12
    m_l12 = proj(l12) / dist[:, None, None]  # eq. (31)
    m_l21 = proj(l21) / dist[:, None, None]  # eq. (35)
    norm_n1 = np.linalg.norm(n1, axis=1)
    norm_n2 = np.linalg.norm(n2, axis=1)
    m_n1 = proj(n1) / norm_n1[:, None, None]
    m_n2 = proj(n2) / norm_n2[:, None, None]

    def quad(a, m, b):
        return np.einsum("bi,bij,bj->b", a, m, b)

    with np.errstate(divide="ignore", invalid="ignore"):  # singular at theta = 0, pi
        k1 = -1.0 / np.sqrt(1.0 - np.sum(l12 * n1, axis=1) ** 2)  # eq. (29)
        k2 = -1.0 / np.sqrt(1.0 - np.sum(l21 * n2, axis=1) ** 2)  # eq. (34)
        a1 = np.column_stack([k1 * quad(l12, m_n1, dn1) - k1 * quad(n1, m_l12, tau1),
                              k1 * quad(n1, m_l12, tau2)])  # eq. (32)
        a2 = np.column_stack([k2 * quad(n2, m_l21, tau1),
                              k2 * quad(l21, m_n2, dn2) - k2 * quad(n2, m_l21, tau2)])  # eq. (33)
    return a1.reshape(shape + (2,)), a2.reshape(shape + (2,))
