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
from fcgrasp.synthesis.verify import polygon_grasp
from common import (FUZZ_KINDS, FuzzCase, RadialCurve, brute_self_intersects, edge_sampled,
                    fuzz_case, polygon_case, polygon_edge_normals, random_triangle,
                    regular_polygon, smooth_case, star_polygon)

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


@pytest.mark.parametrize("mu", [0.2, 0.364])
def test_triangle_of_180_points_gets_a_grasp(mu):
    """The fit of a 60-degree corner stays 3.5e-3 R inside it; the search on the polygon
    itself finds the vertex-to-opposite-edge grasp: its contacts are the apex and the foot
    of the altitude (computed here), the chord along the altitude, quality 1."""
    case = _triangle_case(mu)
    g = _synth(case)
    assert g.force_closure and case.check(g.points).holds
    v = case.polygon
    feet = []
    for k in range(3):  # the apex k and the foot of its altitude on the opposite side
        a, b = v[(k + 1) % 3], v[(k + 2) % 3]
        t = np.dot(v[k] - a, b - a) / np.dot(b - a, b - a)
        feet.append({tuple(np.round(v[k], 9)), tuple(np.round(a + t * (b - a), 9))})
    assert {tuple(np.round(p, 9)) for p in g.points} in feet
    assert g.quality == pytest.approx(1.0, abs=1e-12)
    assert g.quality >= brute_force(g.contour, mu=mu, samples=1024).quality - 1e-9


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


# ------------------------------------------------------------------ the exact polygon search

def _brute_polygon_optimum(v, mu, per_edge=200):
    """The best ``max theta`` over all pairs of points of a polygon sampled densely along its
    edges (its vertices among them), each judged by the test's own admissible normals (an
    edge's normal; at a vertex, the arc of its two edges' normals): independent of fcgrasp."""
    pts = edge_sampled(v, per_edge)
    n = polygon_edge_normals(v)
    k = v.shape[0]
    # per sample: the arc of admissible normals (angles), a point for an edge interior
    idx = np.repeat(np.arange(k), per_edge)
    at_vertex = np.tile(np.arange(per_edge) == 0, k)
    ang = np.arctan2(n[:, 1], n[:, 0])
    lo = ang[idx].copy()
    width = np.zeros(pts.shape[0])
    prev = ang[(idx - 1) % k]
    turn = (ang[idx] - prev + np.pi) % (2 * np.pi) - np.pi
    lo[at_vertex] = np.where(turn >= 0, prev, ang[idx])[at_vertex]
    width[at_vertex] = np.abs(turn)[at_vertex]
    d = pts[None, :, :] - pts[:, None, :]  # chord i -> j
    phi = np.arctan2(d[..., 1], d[..., 0])

    def to_arc(a, lo, width):
        r = (a - lo) % (2 * np.pi)
        return np.where(r <= width, 0.0, np.minimum(r - width, 2 * np.pi - r))

    t1 = to_arc(phi, lo[:, None], width[:, None])
    t2 = to_arc(phi + np.pi, lo[None, :], width[None, :])
    worst = np.maximum(t1, t2)
    worst[np.linalg.norm(d, axis=2) < 1e-9] = np.inf
    return float(worst.min())


def _polygon_contour(v, per_edge=20):
    return Contour.from_points(edge_sampled(v, per_edge))


@pytest.mark.parametrize("seed", range(6))
def test_polygon_search_is_the_dense_brute_force_optimum(seed):
    rng = np.random.default_rng(seed)
    v = star_polygon(rng, int(rng.integers(4, 12))) if seed % 2 else random_triangle(rng)
    mu = 0.1 if seed < 3 else 0.05  # small cones: the optimum is a hard, exact corner case
    contour = _polygon_contour(v)
    alpha = math.atan(mu)
    exact = polygon_grasp(contour, alpha=math.pi / 2, min_opening=1e-3 * contour.scale)
    assert exact is not None
    best = _brute_polygon_optimum(v, mu)
    # exact is a true optimum (never worse than any sampled pair, up to rounding); the
    # samples come within their spacing's angle of it
    assert exact.theta.max() <= best + 1e-9
    assert exact.theta.max() >= best - 2e-2
    # the test's own check agrees on the reported pair and its errors
    case = FuzzCase("polygon", edge_sampled(v, 20), float(math.tan(max(exact.theta.max(),
                                                                      1e-12) + 1e-9)),
                    polygon=v)
    assert case.check(exact.points).holds
    g = synthesize(contour, mu=mu)
    if best <= alpha - 2e-2:
        assert g.force_closure and case.check(g.points).holds
        assert g.quality == pytest.approx((alpha - exact.theta.max()) / alpha, abs=1e-12)
    assert g.force_closure == (exact.theta.max() <= alpha)


def test_polygon_search_on_a_rectangle_takes_the_middle_of_the_long_sides():
    v = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 1.0], [0.0, 1.0]])
    g = synthesize(_polygon_contour(v), mu=0.2)
    assert g.force_closure and g.quality == pytest.approx(1.0, abs=1e-12)
    # quality 1 also from corner to corner across the width, or vertex to side; the sides
    # win (no contact at a corner), and the middle of the parallel chords
    assert sorted(map(tuple, np.round(g.points, 12))) == [(2.0, 0.0), (2.0, 1.0)]
    np.testing.assert_allclose(np.abs(g.normals[:, 1]), [1.0, 1.0], atol=1e-12)
    assert g.iterations == 0 and g.n_starts == 0 and "input polygon" in g.reason
    # the reported s are the fit's nearest points to the contacts
    np.testing.assert_allclose(g.contour.point(g.s), g.points, atol=5e-2)
    assert np.all((g.s >= 0) & (g.s < g.contour.length))


def test_polygon_search_uses_a_concave_corner_and_a_wedge():
    # a thin wedge (10 degrees): quality 1 from a corner to the side it faces (the tip to
    # the far side, a far corner to the opposite long side) beats the two far corners
    # across (quality 1, two corners); among those, the smallest opening (1.74, not 10)
    tip = np.array([[0.0, 0.0], [10.0, -0.875], [10.0, 0.875]])
    g = synthesize(_polygon_contour(tip, 40), mu=0.2)
    case = FuzzCase("polygon", edge_sampled(tip, 40), 0.2, polygon=tip)
    assert g.force_closure and case.check(g.points).holds
    assert g.quality == pytest.approx(1.0, abs=1e-12) and "one at a corner" in g.reason
    assert g.opening == pytest.approx(1.75 * math.cos(math.atan(0.0875)), rel=1e-9)
    # an L-shape: its concave corner presses on both edges
    ell = np.array([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]], float)
    for mu in (0.05, 0.2, 0.6):
        g = synthesize(_polygon_contour(ell), mu=mu)
        case = FuzzCase("polygon", edge_sampled(ell, 20), mu, polygon=ell)
        assert g.force_closure and case.check(g.points).holds
        best = _brute_polygon_optimum(ell, mu, 60)
        assert g.quality >= (math.atan(mu) - best) / math.atan(mu) - 1e-9


def test_polygon_search_only_for_straight_sides_and_the_default_search():
    curve = RadialCurve([0.2], [0.0], size=1.0)
    smooth = Contour.from_points(curve.sample(2 * math.pi * np.arange(300) / 300))
    assert smooth.outline.corners() is None  # every sample turns: not a polygon
    assert polygon_grasp(smooth, alpha=0.3, min_opening=0.0) is None
    v = regular_polygon(5)
    c = _polygon_contour(v)
    assert c.outline.corners().shape == (5, 2)
    noisy = Contour.from_points(edge_sampled(v, 20)
                                + np.random.default_rng(0).normal(0, 1e-3, (100, 2)))
    assert noisy.outline.corners() is None  # a noisy outline: its sides are not straight
    # explicit starts or a constraint: the control law on the fit, as before
    assert synthesize(c, mu=0.3, starts=8).n_starts == 8
    assert synthesize(c, mu=0.3, max_opening=10.0).n_starts > 0
    assert synthesize(c, mu=0.3).n_starts == 0
