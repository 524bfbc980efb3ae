"""spmm.core.parallax and spmm.core.horizon_visibility, the twins of shaders/parallax.glsl and
shaders/horizon_visibility.glsl (issue 14): the special cases, analytic answers and bounds.

The march's bound: where the ray meets the height field once inside the bracket the steps find
(a ramp: exactly once), R halvings leave a bracket of dz / 2^R around the hit, so the result's
height is within dz / 2^(R + 1) of it, plus float32 rounding (FLOAT_SLACK texel widths).
"""

import itertools
import re
from pathlib import Path

import numpy as np
import pytest

from spmm.core.horizon_visibility import MIN_SOFTNESS, horizon_visibility
from spmm.core.parallax import (
    MAX_REFINEMENTS,
    MAX_STEPS,
    height_at,
    is_robust,
    parallax_bracket,
    parallax_uv,
)

REPO = Path(__file__).resolve().parents[2]
FLOAT_SLACK = 2e-5  # texel widths: float32 rounding of heights up to ~4 (a few ulps, and lerps)
_F = np.float32


def smooth_field(rows, cols, amplitude, seed, waves=6):
    """A periodic, smooth, non-negative height field (H, W) with max `amplitude`: a few random
    sinusoids of whole periods, shifted and scaled."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:rows, 0:cols] + 0.5
    h = np.zeros((rows, cols))
    for _ in range(waves):
        kx, ky = rng.integers(-3, 4, 2)
        h += rng.uniform(0.2, 1) * np.cos(
            2 * np.pi * (kx * x / cols + ky * y / rows) + rng.uniform(0, 7)
        )
    h -= h.min()
    return (h * amplitude / h.max()).astype(_F)


def view(theta_deg, phi_deg):
    t, p = np.radians(theta_deg), np.radians(phi_deg)
    return np.stack(
        np.broadcast_arrays(np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)), -1
    ).astype(_F)


def height_at_f64(height, uv):
    """The conventions' bilinear lookup, written independently in float64."""
    rows, cols = height.shape
    gx = np.mod(uv[..., 0], 1.0) * cols - 0.5
    gy = np.mod(uv[..., 1], 1.0) * rows - 0.5
    x0, y0 = np.floor(gx), np.floor(gy)
    fx, fy = gx - x0, gy - y0
    x0, y0 = x0.astype(int) % cols, y0.astype(int) % rows
    x1, y1 = (x0 + 1) % cols, (y0 + 1) % rows
    h = height.astype(np.float64)
    top = h[y0, x0] * (1 - fx) + h[y0, x1] * fx
    bottom = h[y1, x0] * (1 - fx) + h[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


# --- height_at -------------------------------------------------------------------------------


def test_height_at_reads_texel_centres_and_blends_between_them_with_wrap():
    h = smooth_field(20, 48, 3.0, seed=1)
    i, j = np.mgrid[0:20, 0:48]
    centres = np.stack([(j + 0.5) / 48, (i + 0.5) / 20], -1).astype(_F)
    np.testing.assert_array_equal(height_at(h, centres), h)
    rng = np.random.default_rng(2)
    uv = rng.uniform(-3, 4, (5000, 2)).astype(_F)
    np.testing.assert_allclose(height_at(h, uv), height_at_f64(h, uv.astype(np.float64)), atol=2e-5)
    # The edges of the tile: uv 0, 1, just below 0, negative, beyond 1 read across the seam.
    edges = np.array([[0, 0], [1, 1], [-1e-9, 0.3], [-0.25, 1.75], [2, -3]], _F)
    np.testing.assert_allclose(
        height_at(h, edges), height_at_f64(h, edges.astype(np.float64)), atol=2e-5
    )
    np.testing.assert_array_equal(height_at(h, edges[:2]), [height_at(h, edges[:1])[0]] * 2)


def test_a_plateau_reads_its_own_height_exactly():
    c = _F(2.71875)
    h = np.full((16, 24), c, _F)
    uv = np.random.default_rng(3).uniform(-5, 5, (1000, 2)).astype(_F)
    assert np.all(height_at(h, uv) == c)


# --- the special cases ------------------------------------------------------------------------


def test_zero_height_zero_steps_and_views_from_below_leave_uv_as_it_is():
    rng = np.random.default_rng(4)
    uv = rng.uniform(-1, 2, (500, 2)).astype(_F)
    wo = view(rng.uniform(0, 80, 500), rng.uniform(0, 360, 500))
    zero = np.zeros((32, 32), _F)
    np.testing.assert_array_equal(parallax_uv(zero, uv, wo, zero.max(), 32, 4), uv)
    h = smooth_field(32, 32, 4.0, seed=5)
    np.testing.assert_array_equal(parallax_uv(h, uv, wo, h.max(), 0, 4), uv)
    np.testing.assert_array_equal(parallax_uv(h, uv, wo, 0.0, 32, 4), uv)
    below = wo * np.array([1, 1, -1], _F)
    np.testing.assert_array_equal(parallax_uv(h, uv, below, h.max(), 32, 4), uv)
    horizontal = wo * np.array([1, 1, 0], _F)
    np.testing.assert_array_equal(parallax_uv(h, uv, horizontal, h.max(), 32, 4), uv)
    # Not vacuous: the same views with the march on move uv.
    assert np.mean(np.any(parallax_uv(h, uv, wo, h.max(), 32, 4) != uv, axis=-1)) > 0.9


@pytest.mark.parametrize("steps", [1, 8, 32])
@pytest.mark.parametrize("refinements", [0, 4])
def test_a_plateau_at_the_bound_is_hit_at_its_height(steps, refinements):
    c = _F(3.25)
    h = np.full((20, 48), c, _F)
    rng = np.random.default_rng(6)
    uv = rng.uniform(-1, 2, (300, 2)).astype(_F)
    wo = view(rng.uniform(0, 85, 300), rng.uniform(0, 360, 300))
    lo, hi = parallax_bracket(h, uv, wo, c, steps, refinements)
    dz = c / steps
    # The first step is under the plateau; each halving keeps the lower half: hi stays at c.
    assert np.all(hi == c)
    np.testing.assert_allclose(hi - lo, dz / 2**refinements, rtol=1e-5)
    z = 0.5 * (lo + hi)
    assert np.all(np.abs(z - c) <= dz / 2 ** (refinements + 1) * (1 + 1e-5))
    t = np.stack([wo[:, 0] / wo[:, 2] / 48, wo[:, 1] / wo[:, 2] / 20], -1)
    np.testing.assert_allclose(
        parallax_uv(h, uv, wo, c, steps, refinements), uv + z[:, None] * t, rtol=1e-6, atol=1e-6
    )


def test_steps_and_refinements_are_clamped_to_the_shaders_loop_bounds():
    source = (REPO / "shaders" / "parallax.glsl").read_text()
    assert f"#define SPMM_PARALLAX_MAX_STEPS {MAX_STEPS}\n" in source
    assert f"#define SPMM_PARALLAX_MAX_REFINEMENTS {MAX_REFINEMENTS}\n" in source
    h = smooth_field(32, 32, 4.0, seed=7)
    uv = np.random.default_rng(8).uniform(0, 1, (200, 2)).astype(_F)
    wo = view(60, 30)
    np.testing.assert_array_equal(
        parallax_uv(h, uv, wo, h.max(), 1000, 100),
        parallax_uv(h, uv, wo, h.max(), MAX_STEPS, MAX_REFINEMENTS),
    )


# --- a ramp: the hit in closed form -----------------------------------------------------------

RAMP_W, RAMP_H, RAMP_BASE, RAMP_SLOPE = 64, 16, 0.5, 0.05  # texel widths, per texel


def ramp_case(n=2000, seed=9):
    """A ramp along x, h = base + slope · column, rays that stay on it (no wrap across the drop
    from the last column to the first), and the hit in closed form: on the ramp h(uv) = base +
    slope · gx with gx = u W − 0.5, so z = h(uv0 + z t) gives z = (base + slope (u0 W − 0.5)) /
    (1 − slope · tx · W)."""
    h = np.broadcast_to(RAMP_BASE + RAMP_SLOPE * np.arange(RAMP_W, dtype=_F), (RAMP_H, RAMP_W))
    h = np.ascontiguousarray(h, _F)
    rng = np.random.default_rng(seed)
    wo = view(rng.uniform(0, 70, n), rng.uniform(0, 360, n))  # tan θ <= 2.75: 11 texels at most
    gx0 = rng.uniform(16, 47, n)
    uv = np.stack([(gx0 + 0.5) / RAMP_W, rng.uniform(-2, 3, n)], -1).astype(_F)
    w = wo.astype(np.float64)
    tx = w[:, 0] / w[:, 2] / RAMP_W
    u0 = uv[:, 0].astype(np.float64)
    exact = (RAMP_BASE + RAMP_SLOPE * (u0 * RAMP_W - 0.5)) / (1 - RAMP_SLOPE * tx * RAMP_W)
    return h, uv, wo, exact


@pytest.mark.parametrize("steps", [1, 2, 8, 32, 64])
@pytest.mark.parametrize("refinements", [0, 1, 4, 8])
def test_on_a_ramp_the_hit_is_within_the_bound(steps, refinements):
    h, uv, wo, exact = ramp_case()
    hm = h.max()
    lo, hi = parallax_bracket(h, uv, wo, hm, steps, refinements)
    dz = hm / steps
    assert np.all(lo <= exact + FLOAT_SLACK) and np.all(exact <= hi + FLOAT_SLACK)
    z = 0.5 * (lo.astype(np.float64) + hi)
    error = np.abs(z - exact)
    bound = dz / 2 ** (refinements + 1) + FLOAT_SLACK
    assert error.max() <= bound, f"largest error {error.max():.3g}, bound {bound:.3g}"
    # Not vacuous: the bound is nearly reached (the hits fall anywhere in their brackets).
    assert error.max() > 0.5 * (bound - FLOAT_SLACK)


def test_on_a_ramp_the_error_shrinks_as_steps_and_refinements_grow():
    h, uv, wo, exact = ramp_case()
    hm = h.max()

    def worst(steps, refinements):
        lo, hi = parallax_bracket(h, uv, wo, hm, steps, refinements)
        return np.abs(0.5 * (lo.astype(np.float64) + hi) - exact).max()

    for steps in (1, 8, 32):
        errors = [worst(steps, r) for r in range(MAX_REFINEMENTS + 1)]
        assert all(b < a for a, b in itertools.pairwise(errors)), errors
    for refinements in (0, 4):
        errors = [worst(n, refinements) for n in (1, 2, 4, 8, 16, 32, 64)]
        assert all(b < a for a, b in itertools.pairwise(errors)), errors


def test_each_refinement_halves_the_bracket_inside_the_last():
    h = smooth_field(48, 32, 5.0, seed=10)
    rng = np.random.default_rng(11)
    uv = rng.uniform(-1, 2, (1000, 2)).astype(_F)
    wo = view(rng.uniform(0, 88, 1000), rng.uniform(0, 360, 1000))
    hm = h.max()
    lo, hi = parallax_bracket(h, uv, wo, hm, 16, 0)
    for r in range(1, MAX_REFINEMENTS + 1):
        lo2, hi2 = parallax_bracket(h, uv, wo, hm, 16, r)
        assert np.all((lo <= lo2) & (hi2 <= hi))
        np.testing.assert_allclose(hi2 - lo2, (hi - lo) / 2, rtol=1e-4, atol=1e-6)
        lo, hi = lo2, hi2


def test_the_hit_agrees_with_a_fine_float64_march_on_a_smooth_field():
    """A dense float64 scan finds the first crossing to 1e-6; the twin at 64 steps and 8
    refinements lands within its bound of it wherever its steps did not step over a thin
    crossing (a ridge thinner than dz), at least 95 % of the rays."""
    h = smooth_field(32, 32, 2.0, seed=12)
    rng = np.random.default_rng(13)
    n = 400
    uv = rng.uniform(0, 1, (n, 2)).astype(_F)
    wo = view(rng.uniform(0, 75, n), rng.uniform(0, 360, n))
    hm = float(h.max())
    t = np.stack([wo[:, 0] / wo[:, 2] / 32, wo[:, 1] / wo[:, 2] / 32], -1).astype(np.float64)
    zs = np.linspace(hm, 0, 20001)
    inside = zs[None, :] <= height_at_f64(h, uv[:, None, :] + zs[None, :, None] * t[:, None, :])
    k = np.argmax(inside, axis=1)
    lo, hi = zs[k], zs[k - 1]
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        under = mid <= height_at_f64(h, uv + mid[:, None] * t)
        lo, hi = np.where(under, mid, lo), np.where(under, hi, mid)
    reference = 0.5 * (lo + hi)
    a, b = parallax_bracket(h, uv, wo, hm, 64, 8)
    error = np.abs(0.5 * (a.astype(np.float64) + b) - reference)
    bound = hm / 64 / 2**9 + FLOAT_SLACK
    assert np.mean(error <= bound) >= 0.95, np.sort(error)[-10:]


# --- grazing views ----------------------------------------------------------------------------


def test_grazing_views_give_finite_points_on_the_ray():
    h = smooth_field(20, 48, 4.0, seed=14)
    rng = np.random.default_rng(15)
    n = 2000
    uv = rng.uniform(-1, 2, (n, 2)).astype(_F)
    wo = view(np.full(n, 89.9), rng.uniform(0, 360, n))
    hm = h.max()
    for steps, refinements in ((1, 0), (8, 4), (32, 4), (64, 8)):
        out = parallax_uv(h, uv, wo, hm, steps, refinements)
        assert np.all(np.isfinite(out))
        lo, hi = parallax_bracket(h, uv, wo, hm, steps, refinements)
        assert np.all((lo >= 0) & (hi <= hm * (1 + 1e-6)) & (lo < hi))
        t = np.stack([wo[:, 0] / wo[:, 2] / 48, wo[:, 1] / wo[:, 2] / 20], -1)
        z = 0.5 * (lo + hi)
        np.testing.assert_allclose(out, uv + z[:, None] * t, rtol=1e-5, atol=1e-5)
        # Not vacuous: at 89.9° the ray moves tens of tiles (tan 89.9° ≈ 573 texels a texel).
        assert np.abs(out - uv).max() > 10


# --- is_robust --------------------------------------------------------------------------------


def test_is_robust_holds_almost_everywhere_and_fails_at_a_tie():
    h = smooth_field(32, 32, 4.0, seed=16)
    rng = np.random.default_rng(17)
    uv = rng.uniform(-1, 2, (4000, 2)).astype(_F)
    wo = view(rng.uniform(0, 85, 4000), rng.uniform(0, 360, 4000))
    # A steep field (slopes up to ~2 texel widths a texel): fine brackets meet more near-ties.
    assert np.mean(is_robust(h, uv, wo, h.max(), 8, 4)) > 0.99
    assert np.mean(is_robust(h, uv, wo, h.max(), 32, 4)) > 0.98
    # A plateau at height 1 under a bound of 2 and 2 steps: the first step lands on it exactly.
    flat = np.ones((16, 16), _F)
    assert not np.any(is_robust(flat, uv, wo, 2.0, 2, 0))
    assert np.all(is_robust(flat, uv, wo, 2.0, 3, 0))  # 4/3 and 2/3: clear of it
    assert not np.any(is_robust(flat, uv, wo, 2.0, 3, 1))  # the halving lands on 1
    # Where the march does not run there is nothing to flip.
    assert np.all(is_robust(flat, uv, wo, 2.0, 0, 4))


# --- horizon_visibility -----------------------------------------------------------------------


def light(beta, phi):
    """Unit light directions of elevation beta and azimuth phi (radians)."""
    beta, phi = np.broadcast_arrays(beta, phi)
    c = np.cos(beta)
    return np.stack([c * np.cos(phi), c * np.sin(phi), np.sin(beta)], -1).astype(_F)


def visibility_f64(alpha, wi, softness):
    """The conventions' formula, written independently in float64."""
    alpha, wi = np.asarray(alpha, np.float64), np.asarray(wi, np.float64)
    phi = np.mod(np.arctan2(wi[..., 1], wi[..., 0]), 2 * np.pi)
    f = phi / (np.pi / 4)
    j0 = np.floor(f).astype(int) % 8
    a = f - np.floor(f)
    pick = lambda j: np.take_along_axis(alpha, j[..., None], -1)[..., 0]  # noqa: E731
    horizon = (1 - a) * pick(j0) + a * pick((j0 + 1) % 8)
    beta = np.arctan2(wi[..., 2], np.hypot(wi[..., 0], wi[..., 1]))
    s = max(softness, 1e-4)
    t = np.clip((beta - horizon + s) / (2 * s), 0, 1)
    return np.where(wi[..., 2] > 0, t * t * (3 - 2 * t), 0)


@pytest.mark.parametrize("softness", [0.0, 0.2])
def test_visibility_is_one_at_the_normal_and_zero_at_and_below_the_horizon(softness):
    rng = np.random.default_rng(18)
    alpha = rng.uniform(0, 1.2, (500, 8)).astype(_F)  # below π/2 − 0.2
    normal = np.array([0, 0, 1], _F)
    assert np.all(horizon_visibility(alpha, normal, softness) == 1)
    phi = rng.uniform(0, 2 * np.pi, 500)
    at_horizon = light(np.zeros(500), phi) * np.array([1, 1, 0], _F)
    below = light(-rng.uniform(0, 1.5, 500), phi)
    assert np.all(horizon_visibility(alpha, at_horizon, softness) == 0)
    assert np.all(horizon_visibility(alpha, below, softness) == 0)
    assert np.all(horizon_visibility(np.zeros((500, 8), _F), below, softness) == 0)


@pytest.mark.parametrize("softness", [0.0, 0.05, 0.2])
def test_visibility_is_one_half_on_the_horizon_and_saturates_beyond_softness(softness):
    rng = np.random.default_rng(19)
    alpha = rng.uniform(0.05, 1.2, (400, 8)).astype(_F)
    j = rng.integers(0, 8, 400)
    phi = j * np.pi / 4  # on the sector's own azimuth: α is α_j
    a = alpha[np.arange(400), j].astype(np.float64)
    s = max(softness, 1e-4)
    v = horizon_visibility(alpha, light(a, phi), softness)
    # β = α to float32 rounding of the direction (1e-7 rad), times the slope 1.5 / s.
    np.testing.assert_allclose(v, 0.5, atol=1.5 / s * 2e-7 + 1e-6)
    assert np.all(horizon_visibility(alpha, light(a + s + 1e-3, phi), softness) == 1)
    assert np.all(horizon_visibility(alpha, light(a - s - 1e-3, phi), softness) == 0)


def test_visibility_matches_the_formula_and_is_continuous_across_the_seam():
    rng = np.random.default_rng(20)
    alpha = rng.uniform(0, 1.3, (1, 8)).astype(_F)
    n = 200_001
    phi = np.linspace(-0.5, 2 * np.pi + 0.5, n)  # across 2π → 0 and every sector boundary
    beta = 0.7 + 0.3 * np.sin(3 * phi)
    wi = light(beta, phi)
    v = horizon_visibility(alpha, wi, 0.2)
    np.testing.assert_allclose(v, visibility_f64(alpha, wi, 0.2), atol=1e-5)
    # Lipschitz: |dV/dφ| <= 1.5 / s · (|dβ/dφ| + max |Δα| / (π/4)), per step of the scan.
    step = phi[1] - phi[0]
    lipschitz = (
        1.5 / 0.2 * (0.9 + np.abs(np.diff(np.r_[alpha[0], alpha[0, :1]])).max() / (np.pi / 4))
    )
    assert np.abs(np.diff(v)).max() <= lipschitz * step * 1.01 + 1e-6
    # At the seam itself: just below 2π and just above 0 read sector 0's horizon.
    eps = 1e-6
    seam = light(np.full(2, float(alpha[0, 0])), np.array([2 * np.pi - eps, eps]))
    np.testing.assert_allclose(horizon_visibility(alpha, seam, 0.2), 0.5, atol=1e-4)
    # Not vacuous: the scan sees light and shadow.
    assert v.min() < 0.05 and v.max() > 0.95


def test_the_narrowest_edge_is_the_shaders():
    source = (REPO / "shaders" / "horizon_visibility.glsl").read_text()
    define = re.search(r"^#define SPMM_HORIZON_MIN_SOFTNESS (\S+)$", source, re.M)
    assert define and float(define.group(1)) == MIN_SOFTNESS
    # softness 0 is that edge: V passes 1/2 within ±MIN_SOFTNESS of the horizon, continuously.
    alpha = np.full((1, 8), 0.5, _F)
    beta = 0.5 + np.linspace(-2, 2, 41) * MIN_SOFTNESS
    v = horizon_visibility(alpha, light(beta, np.zeros_like(beta)), 0.0)
    assert v[0] == 0 and v[-1] == 1 and 0.3 < v[20] < 0.7
    assert np.all(np.diff(v) >= 0) and np.abs(np.diff(v)).max() < 0.2


def test_visibility_refuses_the_wrong_shapes():
    with pytest.raises(ValueError, match="alpha: expected"):
        horizon_visibility(np.zeros((4, 6)), np.zeros((4, 3)), 0.1)
    with pytest.raises(ValueError, match="wi: expected"):
        horizon_visibility(np.zeros((4, 8)), np.zeros((4, 2)), 0.1)
