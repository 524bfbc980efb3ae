"""A synthetic BTF with known parallax (issue 14 tests): a smooth periodic albedo A on a smooth
periodic height field h (texel widths), seen from the 81 Bonn views under a few lights.

The pixel at reference-plane point uv0 of view wo shows the first surface point its ray meets
coming down from above the relief: s = uv0 + z·t(wo), t = (wo.x/wo.z, wo.y/wo.z), z = h(s). The
ray is marched down in steps of at most 1/16 texel horizontally and the hit refined by 40
bisections, on the analytic h, so grazing views show the true occlusion. The value is
A(s)·cos θ_l·ALBEDO_TINT (Lambertian, no shadows): the light changes the scale, not the pattern.
"""

import math

import numpy as np

from spmm.core.btf import BTF
from spmm.core.directions import ubo2003_directions

TAU = 2.0 * math.pi
ALBEDO_TINT = np.array([1.0, 0.8, 0.6], np.float32)
LIGHT_INDICES = (0, 3, 10, 25)  # four Bonn lights: θ = 0°, 15°, 30°, 45°


def albedo(x, y, n):
    """A smooth periodic pattern (period n texels), values in about 0.05 … 0.95."""
    u, v = TAU * x / n, TAU * y / n
    return (
        0.5
        + 0.2 * np.sin(3 * u + 0.3) * np.cos(2 * v)
        + 0.15 * np.cos(5 * v - 1.0 + np.sin(u))
        + 0.1 * np.sin(4 * u + 5 * v)
    )


def height(x, y, n, relief):
    """A smooth periodic height field, 0 … about relief texels."""
    u, v = TAU * x / n, TAU * y / n
    return relief * (0.5 + 0.3 * np.sin(u) * np.cos(v + 0.5) + 0.2 * np.cos(2 * u - v))


def first_hit(x0, y0, tx, ty, n, relief):
    """(x, y) of the surface point each ray through (x0, y0) meets first, coming down."""
    top = relief * 1.0001  # above the highest point (the height is below relief)
    steps = max(8, math.ceil(top * math.hypot(tx, ty) * 16))
    dz = top / steps
    z_hit = np.zeros_like(x0)
    found = np.zeros(x0.shape, bool)
    for k in range(1, steps + 1):
        z = top - k * dz
        below = ~found & (z <= height(x0 + z * tx, y0 + z * ty, n, relief))
        z_hit[below] = z
        found |= below
    lo, hi = z_hit, np.minimum(z_hit + dz, top)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        inside = mid <= height(x0 + mid * tx, y0 + mid * ty, n, relief)
        lo, hi = np.where(inside, mid, lo), np.where(inside, hi, mid)
    z = 0.5 * (lo + hi)
    return x0 + z * tx, y0 + z * ty


def synthetic_btf(n=32, relief=3.0):
    """(BTF (n, n, 4, 81, 3) float32, true height (n, n) at texel centres with minimum ~0,
    albedo (n, n) at texel centres). Texel (i, j) has its centre at (x, y) = (j, i) texels."""
    views = ubo2003_directions()
    lights = views[list(LIGHT_INDICES)]
    i, j = np.indices((n, n), dtype=np.float64)
    abrdf = np.zeros((n, n, len(lights), len(views), 3), np.float32)
    for v, wo in enumerate(views):
        x, y = first_hit(j, i, wo[0] / wo[2], wo[1] / wo[2], n, relief)
        a = albedo(x, y, n)
        abrdf[:, :, :, v, :] = (
            a[:, :, None, None] * lights[:, 2][None, None, :, None]
        ) * ALBEDO_TINT
    truth = height(j, i, n, relief)
    return BTF(abrdf, lights, views, {"source": "synthetic parallax"}), truth, albedo(j, i, n)
