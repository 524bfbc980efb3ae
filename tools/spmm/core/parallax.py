"""The parallax march: the numpy twin of shaders/parallax.glsl (issue 14).

A material with mesoscale height shows, at the reference-plane point uv0 a pixel looks at, the
surface point where the view ray first meets the height field (view-dependent displacement, Wang
et al. 2003; steep parallax with a binary refinement, Policarpo et al. 2005). The height field is
in level-0 texel widths, ≥ 0, periodic; the ray through uv0 is at

    uv(z) = uv0 + z · t,   t = (wo.x / wo.z / W, wo.y / wo.z / H)

at height z. The march (steps N, refinements R): N == 0, height_max <= 0 or wo.z <= 0 leave uv0
as it is; otherwise dz = height_max / N, and for k = 1 … N, z = height_max − k · dz stops at the
first z <= height_at(uv(z)) (k = N always stops: z is 0 there and heights are ≥ 0). The bracket
[lo, hi] = [z, z + dz] holds the crossing; R halvings keep the half whose lower end is at or
under the surface; the result is uv(0.5 (lo + hi)), not wrapped (the lookups wrap). Where the
crossing is single in the bracket, the result's height is within dz / 2^(R + 1) of the hit.

N and R are clamped to MAX_STEPS and MAX_REFINEMENTS, the shader's compile-time loop bounds.
All arithmetic is float32, operation by operation as the shader does it. Cost: N − 1 height
lookups at most for the steps (the last step needs none) plus R for the refinements, each four
texel fetches.
"""

import numpy as np

_F = np.float32
MAX_STEPS = 64  # SPMM_PARALLAX_MAX_STEPS of shaders/parallax.glsl
MAX_REFINEMENTS = 8  # SPMM_PARALLAX_MAX_REFINEMENTS


def _lookup(height, uv):
    """(value, spread) of height_at: spread is the largest difference between the four texels
    read, a bound on the lookup's change per texel the position moves (for is_robust)."""
    h = np.asarray(height, _F)
    if h.ndim != 2 or h.size == 0:
        raise ValueError(f"height: expected a non-empty (H, W) array, got shape {h.shape}")
    rows, cols = h.shape
    uv = np.asarray(uv, _F)
    size = np.array([cols, rows], _F)
    with np.errstate(invalid="ignore", over="ignore"):
        g = (uv - np.floor(uv)) * size - _F(0.5)
        g0 = np.floor(g)  # −1 … size − 1: fract(uv) <= 1 after rounding
        f = g - g0
    i0 = np.nan_to_num(g0, nan=0).astype(np.int64)
    n = np.array([cols, rows], np.int64)
    a = np.where(i0 < 0, i0 + n, i0)
    b = i0 + 1
    b = np.where(b >= n, b - n, b)
    h00 = h[a[..., 1], a[..., 0]]
    h01 = h[a[..., 1], b[..., 0]]
    h10 = h[b[..., 1], a[..., 0]]
    h11 = h[b[..., 1], b[..., 0]]
    fx, fy = f[..., 0], f[..., 1]
    # a + f (b − a): exact at f = 0 and for equal corners (a plateau reads its own height).
    top = h00 + fx * (h01 - h00)
    bottom = h10 + fx * (h11 - h10)
    corners = np.stack([h00, h01, h10, h11], axis=-1)
    return top + fy * (bottom - top), corners.max(axis=-1) - corners.min(axis=-1)


def height_at(height, uv):
    """The height field (H, W) at texture coordinates uv (…, 2), float32 (…): bilinear between
    texel centres ((j + 0.5) / W, (i + 0.5) / H), wrapped (the material tiles)."""
    return _lookup(height, uv)[0]


def height_spread(height, uv):
    """The largest difference (…) between the four texels height_at reads at uv (…, 2): a
    bound on how much the lookup changes per texel the position moves, along either axis."""
    return _lookup(height, uv)[1]


def _direction(height, wo):
    """t (…, 2): the ray's uv change per texel width of height, for views with wo.z > 0."""
    rows, cols = np.shape(height)
    wo = np.asarray(wo, _F)
    up = wo[..., 2] > 0
    z = np.where(up, wo[..., 2], _F(1))
    t = np.stack([wo[..., 0] / z / _F(cols), wo[..., 1] / z / _F(rows)], axis=-1)
    return np.where(up[..., None], t, _F(0)), up


def _march(height, uv, wo, height_max, steps, refinements, tolerance=0.0):
    """(lo, hi, t, active, margin): the bracket after the march and the refinements, float32
    (…), the ray direction, where the march ran, and the smallest |z − height − tolerance
    term| over the compares made, in texel widths of height, with each compare's tolerance
    tolerance · (1 + |z| + 2 · spread · (1 + |uv0| + |uv(z)|) · size) (for is_robust)."""
    uv = np.asarray(uv, _F)
    t, up = _direction(height, wo)
    shape = np.broadcast_shapes(uv.shape[:-1], t.shape[:-1])
    uv = np.broadcast_to(uv, (*shape, 2))
    t = np.broadcast_to(t, (*shape, 2))
    up = np.broadcast_to(up, shape)
    n = min(int(steps), MAX_STEPS)
    r = min(int(refinements), MAX_REFINEMENTS)
    hm = _F(height_max)
    rows, cols = np.shape(height)
    scale = _F(max(rows, cols))
    active = up & bool(n > 0) & bool(hm > 0)
    margin = np.full(shape, np.inf, _F)
    extent = np.abs(uv).max(axis=-1)
    lo = np.zeros(shape, _F)
    if not active.any():
        return lo, lo.copy(), t, active, margin

    def under(z, mask):
        """z <= height_at(uv(z)) where mask, and the compare's margin folded in."""
        p = uv + z[..., None] * t
        h, spread = _lookup(height, p)
        ok = z <= h
        reach = _F(2) * spread * (_F(1) + extent + np.abs(p).max(axis=-1)) * scale
        slack = _F(tolerance) * (_F(1) + np.abs(z) + reach)
        m = np.abs(z - h) - slack
        margin[mask] = np.minimum(margin[mask], m[mask])
        return ok

    dz = hm / _F(max(n, 1))
    going = active.copy()
    for k in range(1, n + 1):
        z = np.full(shape, hm - _F(k) * dz, _F)
        lo = np.where(going, z, lo)
        if k == n:
            break  # z = 0 here: heights are ≥ 0, so no lookup
        hit = under(z, going)
        going &= ~hit
        if not going.any():
            break
    hi = lo + dz
    for _ in range(r):
        mid = _F(0.5) * (lo + hi)
        below = under(mid, active)
        lo = np.where(active & below, mid, lo)
        hi = np.where(active & ~below, mid, hi)
    return lo, hi, t, active, margin


def parallax_bracket(height, uv, wo, height_max, steps, refinements):
    """(lo, hi) float32 (…): the heights (texel widths) that bracket the ray's hit after the
    march and the refinements (both 0 where the march does not run)."""
    lo, hi, _, _, _ = _march(height, uv, wo, height_max, steps, refinements)
    return lo, hi


def parallax_uv(height, uv, wo, height_max, steps, refinements):
    """The uv (…, 2) float32 of the surface point that a pixel at reference-plane texture
    coordinates uv (…, 2) shows from view direction wo (…, 3) (unit, material frame): the march
    of the module docstring over the height field height (H, W) (level-0 texel widths) with
    bound height_max, steps and refinements (ints). Not wrapped."""
    lo, hi, t, active, _ = _march(height, uv, wo, height_max, steps, refinements)
    uv = np.broadcast_to(np.asarray(uv, _F), t.shape)
    z = _F(0.5) * (lo + hi)
    return np.where(active[..., None], uv + z[..., None] * t, uv)


def is_robust(height, uv, wo, height_max, steps, refinements, position_delta=2.0**-21):
    """True (…) where every compare z <= height_at(uv(z)) that the march makes is decided with
    room to spare: |z − height| above position_delta · (1 + |z| + 2 · spread · (1 + |uv0| +
    |uv(z)|) · size) texel widths (|·| the larger component), spread being the largest
    difference of the four texels read (what the lookup can change per texel the position
    moves) and size the larger side. position_delta (2⁻²¹, 4 to 8 ulps) covers float32
    rounding that differs between the GPU and numpy: the divisions in t and dz, fused
    multiply-adds in uv(z), in z = height_max − k · dz and in the bilinear blend. There no
    compare can flip, the GPU's bracket is numpy's and only the final uv(z) differs, by
    rounding. Where the march does not run, always robust."""
    _, _, _, active, margin = _march(
        height, uv, wo, height_max, steps, refinements, tolerance=position_delta
    )
    return ~active | (margin > 0)
