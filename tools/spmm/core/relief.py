"""Relief: the mesostructure an SPMM may carry beside its lobes (issue 14; docs/parallax.md).

A measured texel does not show one surface point: as the view tilts, the point it shows moves by
h · tan θ_v along the view azimuth (parallax), and as the light moves, shadows of the neighbours
sweep over it. Per-texel lobes and residual tables see both as high-frequency change between the
measured directions, and interpolate it like the raw table does. A Relief is the height field
estimated from the BTF (spmm.core.height_estimate), with which the fit works on the rectified BTF
(each view's images resampled at the surface points, spmm.core.rectify; after view-dependent
displacement mapping, Wang et al. 2003, and Ruiters and Klein 2009's heightfield + SVBRDF split),
and optionally the horizon map (spmm.core.horizon) whose smooth visibility of the light divides
the shadows out of what the lobes fit and puts them back at render time.

At render time (the shader's parallax_uv and horizon_visibility, twins in spmm.core.parallax and
spmm.core.horizon_visibility): the pixel at uv0 marches down the view ray to the surface point s,
the SPMM is evaluated at the texel of s and, with shadowing, multiplied by V(s, wi).
"""

from dataclasses import dataclass

import numpy as np

DEFAULT_STEPS = 8  # parallax march steps (the viewer's parallaxSteps default)
DEFAULT_REFINEMENTS = 4  # binary refinements after the linear march
SHADOW_FLOOR = 0.2  # the visibility a deshadowed target is divided by at most (1 / 0.2 = 5×)


@dataclass(frozen=True)
class Relief:
    """The height field (H, W) float32 in level-0 texel widths, ≥ 0; the horizon angles
    (H, W, 8) float32 radians, or None without shadowing; the visibility's softness (radians);
    the method: "rectified" (the SPMM fits the rectified BTF, read at the marched point) or
    "reprojection" (the SPMM fits the BTF as measured, each view vertex read where the surface
    point appears in that view's images)."""

    height: np.ndarray
    horizon: np.ndarray | None = None
    softness: float = 0.1
    method: str = "rectified"  # or "reprojection" (spmm.core.reprojection; no horizon)

    @property
    def height_max(self):
        return float(self.height.max()) if self.height.size else 0.0

    @property
    def shadowing(self):
        return self.horizon is not None


def texel_centres(size):
    """uv (H·W, 2) of the texel centres, row major (row = v, column = u)."""
    h, w = size
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    return np.stack([np.tile(u, h), np.repeat(v, w)], axis=-1)


def nearest_index(uv, size):
    """Flat row-major index of the texel under uv (…, 2) (repeating), as the nearest filter."""
    h, w = size
    f = np.asarray(uv, np.float64) % 1.0
    x = np.clip((f[..., 0] * w).astype(np.int64), 0, w - 1)
    y = np.clip((f[..., 1] * h).astype(np.int64), 0, h - 1)
    return y * w + x


def surface_points(relief, uv0, wo, steps=DEFAULT_STEPS, refinements=DEFAULT_REFINEMENTS):
    """uv (…, 2) of the surface points the pixels at uv0 (…, 2) show from wo (…, 3): the parallax
    march of the shader (spmm.core.parallax.parallax_uv), in float64 out (float32 inside)."""
    from spmm.core.parallax import parallax_uv

    if relief is None or steps == 0:
        return np.asarray(uv0, np.float64)
    uv0 = np.asarray(uv0, np.float64)
    wo = np.broadcast_to(np.asarray(wo, np.float64), (*uv0.shape[:-1], 3))
    return np.asarray(
        parallax_uv(relief.height, uv0, wo, relief.height_max, steps, refinements), np.float64
    )


def visibility(relief, texel, wi):
    """V (…,) of the light wi (…, 3) at flat texel indices texel (…,): 1 without shadowing."""
    from spmm.core.horizon_visibility import horizon_visibility

    wi = np.asarray(wi, np.float64)
    if relief is None or relief.horizon is None:
        return np.ones(wi.shape[:-1])
    alpha = relief.horizon.reshape(-1, relief.horizon.shape[-1])[np.asarray(texel)]
    return np.asarray(horizon_visibility(alpha, wi, relief.softness), np.float64)


def light_visibility(relief, light_dirs):
    """(H·W, L) visibility of every measured light at every texel centre."""
    t = np.arange(relief.height.size)
    return np.stack([visibility(relief, t, np.broadcast_to(d, (t.size, 3))) for d in light_dirs], 1)


def deshadow(btf, relief, floor=SHADOW_FLOOR):
    """The BTF divided by each light's visibility (at most by 1 / floor), so that the lobes fit
    the unshadowed reflectance; a BTF of the same shape, float32."""
    from spmm.core.btf import BTF

    h, w = btf.size
    vis = np.maximum(light_visibility(relief, btf.light_dirs), floor).reshape(h, w, -1)
    out = np.asarray(btf.abrdf, np.float32) / vis[:, :, :, None, None].astype(np.float32)
    return BTF(out, btf.light_dirs, btf.view_dirs, {**btf.meta, "deshadowed": True})
