"""Mesoscale shadowing from a horizon map: the numpy twin of shaders/horizon_visibility.glsl.

A horizon map (spmm.core.horizon.horizon_map; issue 14, after Max 1988, "Horizon mapping")
holds per texel the elevation angle α_j of the horizon in 8 azimuth sectors, φ_j = 2πj/8 from
+x (u) toward +y (v). A light direction wi (unit, material frame) is visible where its
elevation β = atan2(wi.z, |wi.xy|) clears the horizon in its azimuth, α interpolated linearly
between the two sectors around φ = atan2(wi.y, wi.x) in [0, 2π) (sector 7 blends into sector 0
across the seam at 2π). A smoothstep of half-width s = max(softness, 1e-4) radians around
β = α softens the edge (an area light, and a term the fit can differentiate):

    t = clamp((β − α + s) / (2 s), 0, 1),   V = t² (3 − 2t)

so V = 1 at β ≥ α + s, 0 at β ≤ α − s and 1/2 at β = α; V = 0 below the horizon (wi.z <= 0).
float32 throughout, as the shader.
"""

import numpy as np

_F = np.float32
SECTORS = 8
SECTOR_WIDTH = _F(2 * np.pi / SECTORS)  # radians
TWO_PI = _F(2 * np.pi)
MIN_SOFTNESS = 1e-4  # radians: a hard edge that stays continuous (SPMM_HORIZON_MIN_SOFTNESS)


def horizon_visibility(alpha, wi, softness, min_softness=MIN_SOFTNESS):
    """Visibility in [0, 1] float32 (…) of light direction wi (…, 3) over horizon angles alpha
    (…, 8) (radians, sector j at azimuth 2πj/8), with edge half-width softness (radians, scalar
    or broadcast over …), at least min_softness (the shader's SPMM_HORIZON_MIN_SOFTNESS)."""
    alpha = np.asarray(alpha, _F)
    wi = np.asarray(wi, _F)
    if alpha.shape[-1:] != (SECTORS,):
        raise ValueError(f"alpha: expected (…, {SECTORS}) horizon angles, got shape {alpha.shape}")
    if wi.shape[-1:] != (3,):
        raise ValueError(f"wi: expected (…, 3) directions, got shape {wi.shape}")
    shape = np.broadcast_shapes(alpha.shape[:-1], wi.shape[:-1])
    alpha = np.broadcast_to(alpha, (*shape, SECTORS))
    wi = np.broadcast_to(wi, (*shape, 3))
    x, y, z = wi[..., 0], wi[..., 1], wi[..., 2]
    phi = np.arctan2(y, x)  # 0 at x = y = 0 (the shader tests for it: atan(0, 0) is undefined)
    phi = np.where(phi < 0, phi + TWO_PI, phi)
    f = phi / SECTOR_WIDTH
    whole = np.floor(f)
    j0 = whole.astype(np.int64) % SECTORS  # f = 8 where phi rounds to 2π: sector 0
    j1 = (j0 + 1) % SECTORS
    a = f - whole
    a0 = np.take_along_axis(alpha, j0[..., None], axis=-1)[..., 0]
    a1 = np.take_along_axis(alpha, j1[..., None], axis=-1)[..., 0]
    horizon = (_F(1) - a) * a0 + a * a1
    beta = np.arctan2(z, np.sqrt(x * x + y * y))
    s = np.maximum(np.asarray(softness, _F), _F(min_softness))
    t = np.clip((beta - horizon + s) / (_F(2) * s), _F(0), _F(1))
    v = t * t * (_F(3) - _F(2) * t)
    return np.where(z > 0, v, _F(0)).astype(_F)
