"""The horizon map of a height field (issue 14, "mesoscale shadowing"; horizon maps after Max
1988, "Horizon mapping: shadows for bump-mapped surfaces"). The visibility of a light against it
is spmm.core.horizon_visibility.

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
