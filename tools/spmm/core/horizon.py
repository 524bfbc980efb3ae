"""The horizon map of a height field and the smooth visibility it gives a light (issue 14,
"mesoscale shadowing"; horizon maps after Max 1988, "Horizon mapping: shadows for bump-mapped
surfaces").

Sector j looks along azimuth φ_j = 2πj/8 (from +u toward +v). Its value is the elevation of the
highest point seen along that azimuth, α_j = atan(max(0, max over d = 1 … D of
(height_at(s + d·e_j) − height(s)) / d)), e_j one texel width in uv, D = max_distance texels.
Heights are in texel widths, so the ratio is the tangent of the elevation.
"""

import math

import numpy as np

from spmm.errors import SPMMError

SECTORS = 8  # the packed format holds 8 sectors (two RGBA textures, docs/parallax.md)
MAX_DEFAULT_DISTANCE = 64  # texels searched per sector unless max_distance says otherwise


def sector_step(j, sectors):
    """(dx, dy): one texel step along sector j's azimuth, in texel-index units (columns, rows).
    Components that are cos/sin of a multiple of π/2 are exact (0, ±1), so axis-aligned sectors
    read whole texels rather than a 10⁻¹⁶ blend of a neighbour."""
    phi = 2.0 * math.pi * j / sectors
    dx, dy = math.cos(phi), math.sin(phi)
    return (0.0 if abs(dx) < 1e-12 else dx), (0.0 if abs(dy) < 1e-12 else dy)


def shifted(height, dx, dy):
    """height_at(s + (dx, dy) texels) for every texel s at once: a constant shift, so the
    bilinear lookup (wrap) is a blend of four whole-texel rolls of the grid."""
    x0, y0 = math.floor(dx), math.floor(dy)
    fx, fy = dx - x0, dy - y0
    rows = np.roll(height, -y0, axis=0)
    rows1 = np.roll(rows, -1, axis=0)
    top = np.roll(rows, -x0, axis=1)
    top1 = np.roll(top, -1, axis=1)
    bottom = np.roll(rows1, -x0, axis=1)
    bottom1 = np.roll(bottom, -1, axis=1)
    upper = top + fx * (top1 - top)
    lower = bottom + fx * (bottom1 - bottom)
    return upper + fy * (lower - upper)


def horizon_map(height, sectors=SECTORS, max_distance=None):
    """(H, W, sectors) float32 horizon elevation angles in radians, in [0, π/2), of a periodic
    height field (H, W) in texel widths. max_distance: D, the farthest step (texels), default
    min(64, max(W, H)). Vectorised over texels: one four-roll blend per (sector, step)."""
    h = np.asarray(height)
    if h.ndim != 2 or h.size == 0:
        raise SPMMError(f"horizon_map: height has shape {h.shape}, expected (H, W) with H, W >= 1")
    if h.dtype.kind != "f":
        raise SPMMError(f"horizon_map: height has dtype {h.dtype}; expected floating-point values")
    h = h.astype(np.float64)
    if not np.all(np.isfinite(h)):
        raise SPMMError("horizon_map: height has non-finite values; expected finite texel widths")
    if isinstance(sectors, bool) or not isinstance(sectors, int | np.integer) or sectors < 1:
        raise SPMMError(f"horizon_map: sectors must be an integer >= 1, got {sectors!r}")
    rows, cols = h.shape
    if max_distance is None:
        max_distance = min(MAX_DEFAULT_DISTANCE, max(rows, cols))
    if isinstance(max_distance, bool) or not isinstance(max_distance, int | np.integer):
        raise SPMMError(f"horizon_map: max_distance must be an integer, got {max_distance!r}")
    if max_distance < 1:
        raise SPMMError(f"horizon_map: max_distance must be >= 1 texel, got {max_distance}")
    out = np.empty((rows, cols, int(sectors)), np.float32)
    for j in range(int(sectors)):
        dx, dy = sector_step(j, int(sectors))
        best = np.zeros_like(h)  # max(0, …): a horizon below the tangent plane counts as flat
        for d in range(1, int(max_distance) + 1):
            np.maximum(best, (shifted(h, d * dx, d * dy) - h) / d, out=best)
        out[:, :, j] = np.arctan(best)
    return out


def horizon_visibility(alpha, wi, softness):
    """Smooth visibility (…) of light direction wi (…, 3) above horizon angles alpha (…, 8):
    0 below the macro horizon (wi.z <= 0); else the horizon angle α interpolated between the two
    sectors around the light's azimuth, compared with the light's elevation β through a
    smoothstep of half-width max(softness, 10⁻⁴) radians. float32 arithmetic, as the GPU does.

    Twin of the GLSL horizon_visibility (conventions of issue 14)."""
    f32 = np.float32
    alpha = np.asarray(alpha, dtype=f32)
    wi = np.asarray(wi, dtype=f32)
    if alpha.shape[-1] != SECTORS:
        raise SPMMError(f"horizon_visibility: alpha has shape {alpha.shape}, expected (…, 8)")
    if wi.shape[-1] != 3:
        raise SPMMError(f"horizon_visibility: wi has shape {wi.shape}, expected (…, 3)")
    two_pi = f32(2.0 * math.pi)
    phi = np.arctan2(wi[..., 1], wi[..., 0]).astype(f32)
    phi = np.where(phi < 0, phi + two_pi, phi).astype(f32)
    f = (phi / (two_pi / f32(SECTORS))).astype(f32)
    base = np.floor(f)
    a = (f - base).astype(f32)
    j0 = np.mod(base.astype(np.int64), SECTORS)
    j1 = np.mod(j0 + 1, SECTORS)
    a0 = np.take_along_axis(alpha, j0[..., None], axis=-1)[..., 0]
    a1 = np.take_along_axis(alpha, j1[..., None], axis=-1)[..., 0]
    horizon = ((f32(1) - a) * a0 + a * a1).astype(f32)
    length_xy = np.sqrt(wi[..., 0] * wi[..., 0] + wi[..., 1] * wi[..., 1]).astype(f32)
    beta = np.arctan2(wi[..., 2], length_xy).astype(f32)
    s = np.maximum(f32(softness), f32(1e-4))
    t = np.clip((beta - horizon + s) / (f32(2) * s), f32(0), f32(1)).astype(f32)
    v = (t * t * (f32(3) - f32(2) * t)).astype(f32)
    return np.where(wi[..., 2] <= 0, f32(0), v).astype(f32)
