"""Issue 11: every grasp reported as force closure holds on the input itself.

Judged by the test's own geometry (``common.polygon_grasp_holds``,
``common.curve_grasp_holds``: brute-force point-to-segment distances, the input
polygon's edge normals with the whole normal cone at a corner, and for smooth
curves the exact curve's normals), never by :mod:`fcgrasp.synthesis.verify`.
A result that is not force closure must say why (a status and a reason).
"""

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fcgrasp import Contour, brute_force, synthesize
from common import (FUZZ_KINDS, FuzzCase, RadialCurve, brute_self_intersects, edge_sampled,
                    fuzz_case, polygon_case, random_triangle, regular_polygon, smooth_case,
                    star_polygon)

# A failing @given test makes hypothesis's pytest plugin import libcst (to print a patch),
# whose import warns (DeprecationWarning, mypy_extensions.TypedDict): under
# filterwarnings = error that turns the failure report into an INTERNALERROR. Import it once
# here with the warning ignored, so a falsifying example is reported as such.
with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    try:
        import libcst  # noqa: F401
    except ImportError:
        pass

#: Statuses a result that is not a grasp may carry (docs/conventions.md, Grasp.status).
NOT_A_GRASP = {"no_force_closure", "fails_on_input", "violated", "stalled", "max_iter",
               "collapsed"}

FUZZ = settings(max_examples=60, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow])

# The library's corner bug (see the report of issue 11): near a polygon's corner, the
# outline's "own" normal is a line fitted over at least two mean sample spacings, which
# straddles the corner and blends the two edges; a contact on a flat edge a fraction of a
# spacing from the corner passes with a normal up to tens of degrees off the edge's.
CORNER_BUG = ("fcgrasp.geometry.outline.Outline.normals: the normal window (>= 2 mean "
              "spacings, Outline.window) straddles a polygon corner, so a contact on a flat "
              "edge near a corner is judged by a blend of both edges' normals")


def _synth(case: FuzzCase, **kw):
    """Fit and synthesize; ``None`` when the input is refused (and the refusal is justified)."""
    try:
        contour = Contour.from_points(case.points)
    except ValueError as e:
        msg = str(e)
        assert msg.startswith("xy:"), msg
        assert "intersects itself" in msg and brute_self_intersects(case.points), \
            f"a simple outline was refused: {msg}"
        return None
    return synthesize(contour, mu=case.mu, **kw)


def _assert_holds_or_says_why(case: FuzzCase, g):
    if g is None:
        return
    if g.force_closure:
        # a grasp short of the target quality may have "stalled" (no further progress)
        assert g.status in {"converged", "stalled", "max_iter"} and g.quality >= 0.0
        assert g.input_theta is not None and g.input_theta.max() <= g.alpha + 1e-12
        check = case.check(g.points)
        assert check.holds, (f"{case.kind}: reported force closure does not hold on the input: "
                             f"{check.describe()}; fraction {g.fractions}")
    else:
        assert g.status in NOT_A_GRASP, g.status
        assert isinstance(g.reason, str) and g.reason.strip(), "a failure without a reason"


# ------------------------------------------------------------------ property tests

@st.composite
def smooth_cases(draw):
    seed = draw(st.integers(0, 2**32 - 1))
    n = draw(st.one_of(st.integers(30, 300), st.integers(300, 5000)))
    ratio = draw(st.one_of(st.just(1.0), st.floats(1.0, 2000.0)))
    noise_r = draw(st.one_of(st.just(0.0), st.floats(1e-5, 3e-3)))
    mu = draw(st.floats(0.2, 1.0))
    size = 10.0 ** draw(st.floats(-3.0, 3.0))
    reverse = draw(st.booleans())
    return smooth_case(np.random.default_rng(seed), n=n, ratio=ratio, noise_r=noise_r, mu=mu,
                       size=size, reverse=reverse,
                       kind="smooth_noisy" if noise_r else "smooth")


@st.composite
def polygon_cases(draw):
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    kind = draw(st.sampled_from(["jagged", "star_jitter", "triangle", "pentagon"]))
    if kind == "jagged":
        v = star_polygon(rng, draw(st.integers(5, 40)))
    elif kind == "star_jitter":
        v = star_polygon(rng, draw(st.integers(5, 40)), r_low=0.85)
    elif kind == "triangle":
        v = random_triangle(rng)
    else:
        v = regular_polygon(5)
    lo = draw(st.integers(5, 60))
    hi = draw(st.integers(lo, 60))
    per = rng.integers(lo, hi + 1, v.shape[0])
    return polygon_case(rng, kind, v, per_edge=per, mu=draw(st.floats(0.2, 1.0)),
                        size=10.0 ** draw(st.floats(-3.0, 3.0)), reverse=draw(st.booleans()))


@FUZZ
@given(smooth_cases())
def test_smooth_outlines_every_grasp_holds_on_the_input_and_the_exact_curve(case):
    _assert_holds_or_says_why(case, _synth(case))


@FUZZ
@given(polygon_cases())
def test_polygon_outlines_failures_say_why(case):
    g = _synth(case)
    if g is not None and not g.force_closure:
        _assert_holds_or_says_why(case, g)


def test_polygon_outlines_every_grasp_holds_on_the_polygon():
    # a fixed-seed sweep rather than @given: a known failure is not worth shrinking
    rng = np.random.default_rng(11)
    bad = []
    for i in range(48):
        case = fuzz_case(rng, ("jagged", "star_jitter", "triangle", "pentagon")[i % 4])
        g = _synth(case)
        if g is not None and g.force_closure and not case.check(g.points).holds:
            bad.append(f"{i} {case.kind}: {case.check(g.points).describe()}")
    assert not bad, "\n".join(bad)


# ------------------------------------------------------------------ the cases

def test_ringing_fit_of_uneven_samples_holds_on_the_exact_curve():
    """229 samples of a smooth radial curve, longest segment ~2000x the shortest."""
    curve = RadialCurve([0.15, 0.0, 0.08], [0.0, 0.1, 0.0], size=1.0)
    rng = np.random.default_rng(5)
    gaps = np.exp(rng.uniform(0.0, math.log(1250.0), 229))
    gaps[0], gaps[1] = 1.0, 1250.0
    phi = np.concatenate([[0.0], np.cumsum(gaps[:-1])]) * (2 * math.pi / gaps.sum())
    pts = curve.sample(phi)
    seg = np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1)
    assert 1500 < seg.max() / seg.min() < 2500
    case = FuzzCase("smooth", pts, 0.364, curve=curve, phi=phi)
    g = _synth(case)
    _assert_holds_or_says_why(case, g)
    # the fit does not ring between the far-apart samples: within 5e-3 R of the polygon
    assert g.contour.fit_max <= 5e-3 * curve.scale


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_noisy_limacon_is_not_overfitted(seed):
    """r = 2 + 0.5 cos(phi), 400 samples, normal noise 2e-3 R."""
    curve = RadialCurve([0.25], [0.0], size=2.0)
    phi = 2 * math.pi * np.arange(400) / 400
    noise = 2e-3 * curve.scale
    case = FuzzCase("smooth_noisy", curve.sample(phi, noise, np.random.default_rng(seed)), 0.364,
                    curve=curve, phi=phi, noise=noise)
    g = _synth(case)
    assert g.contour.harmonics <= 16, "the fit follows the noise"
    _assert_holds_or_says_why(case, g)
    assert g.force_closure
    ph, _ = curve.nearest(g.points)
    err = np.degrees(np.arccos(np.clip(np.sum(curve.normal(ph) * g.normals, axis=1), -1, 1)))
    assert err.max() < 2.0, f"reported normals {err} deg from the exact ones"
    # ... and everywhere along the fit, not only at the contacts
    f = g.contour.evaluate(np.linspace(0.0, g.contour.length, 720, endpoint=False))
    ph, _ = curve.nearest(f.points)
    err = np.degrees(np.arccos(np.clip(np.sum(curve.normal(ph) * f.normals, axis=1), -1, 1)))
    assert err.max() < 3.0


def _jagged_case(seed, mu=0.364):
    v = star_polygon(np.random.default_rng(seed), 14)
    return FuzzCase("jagged", edge_sampled(v, 20), mu, polygon=v)


@pytest.mark.parametrize("seed", [
    5,
    3,
])
def test_jagged_polygon_holds_or_says_why(seed):
    case = _jagged_case(seed)
    _assert_holds_or_says_why(case, _synth(case))


def _triangle_case(mu):
    v = regular_polygon(3)
    return FuzzCase("triangle", edge_sampled(v, 60), mu, polygon=v)


@pytest.mark.parametrize("mu", [0.2, 0.364])
def test_triangle_of_180_points_holds_or_says_why(mu):
    case = _triangle_case(mu)
    _assert_holds_or_says_why(case, _synth(case))


@pytest.mark.xfail(strict=True, reason="the fit of a 60-degree corner stays 3.5e-3 R inside it, "
                   "beyond the contact limit of 3 fit tolerances (1.5e-3 R): every grasp of "
                   "the fit fails on the input (status fails_on_input) while the polygon has "
                   "the vertex-to-opposite-edge grasp of quality 1")
@pytest.mark.parametrize("mu", [0.2, 0.364])
def test_triangle_of_180_points_gets_a_grasp(mu):
    case = _triangle_case(mu)
    g = _synth(case)
    assert g.force_closure and case.check(g.points).holds


def _pentagon_case(mu):
    v = regular_polygon(5)
    return FuzzCase("pentagon", edge_sampled(v, 36), mu, polygon=v)


def test_pentagon_at_mu_0364_holds_or_says_why():
    case = _pentagon_case(0.364)
    _assert_holds_or_says_why(case, _synth(case))


def test_pentagon_at_mu_02_holds_or_says_why():
    case = _pentagon_case(0.2)
    _assert_holds_or_says_why(case, _synth(case))


# ------------------------------------------------------------------ the check itself

def test_independent_check_accepts_a_known_grasp_and_refuses_known_failures():
    square = edge_sampled(np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float), 10)
    case = FuzzCase("polygon", square, 0.2, polygon=square)
    assert case.check(np.array([[0.0, 1.0], [2.0, 1.0]])).holds  # mid-sides, antipodal
    assert case.check(np.array([[2.0, 1.0], [0.0, 1.0]])).holds  # either order
    rev = FuzzCase("polygon", square[::-1], 0.2, polygon=square)
    assert rev.check(np.array([[0.0, 1.0], [2.0, 1.0]])).holds  # either orientation
    tilted = np.array([[0.0, 0.7], [2.0, 1.3]])  # 16.7 deg off the sides' normals
    assert not case.check(tilted).holds
    assert FuzzCase("polygon", square, 0.364, polygon=square).check(tilted).holds
    assert not case.check(np.array([[0.0, 1.0], [1.9, 1.0]])).holds  # off the polygon
    # a corner: any normal of its cone (the diagonal) ...
    assert case.check(np.array([[0.0, 0.0], [2.0, 2.0]])).holds
    # ... but not a point of a flat side near it (0.05 from the corner, R = 1.27)
    assert not case.check(np.array([[0.05, 0.0], [2.0, 1.95]])).holds
    # an exact circle: the exact normals
    circle = RadialCurve([], [], size=3.0)
    phi = 2 * math.pi * np.arange(200) / 200
    c = FuzzCase("smooth", circle.sample(phi), 0.2, curve=circle, phi=phi)
    assert c.check(circle.point(np.array([0.3, 0.3 + math.pi]))).holds
    assert not c.check(circle.point(np.array([0.3, 0.3 + math.pi - 0.5]))).holds


# ------------------------------------------------------------------ found by bench_fuzz

def _bench_case(i, seed=20240611):
    """Outline ``i`` of ``benchmarks/bench_fuzz.py`` (its default seed)."""
    return fuzz_case(np.random.default_rng([seed, i]), FUZZ_KINDS[i % len(FUZZ_KINDS)])


def test_few_clean_samples_contacts_stay_on_the_input():
    case = _bench_case(9072)
    assert case.kind == "smooth" and case.noise == 0.0 and case.points.shape[0] == 56
    _assert_holds_or_says_why(case, _synth(case))


def test_multi_start_is_at_least_brute_force_on_a_smooth_outline():
    case = _bench_case(24)
    contour = Contour.from_points(case.points)
    g = synthesize(contour, mu=case.mu)
    b = brute_force(contour, mu=case.mu, samples=1024)
    assert g.force_closure and g.quality >= b.quality - 1e-6
