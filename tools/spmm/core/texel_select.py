"""Which texel of which pyramid level a sample reads: the numpy twin of shaders/texel_select.glsl.

Stochastic texture filtering (Pharr, Wronski, Salvi, Fajardo, "Filtering After Shading With
Stochastic Texture Filtering", I3D 2024; issue 13): instead of blending the SPMM's parameters,
which the lobes and the residual are nonlinear in, each sample picks ONE texel at random with
the filter's weights and shades it; the mean over samples (and frames) is the filtered shading.

From the pixel's uv derivatives, in level-0 texels (a = dx · size, b = dy · size):
- the major axis is the longer of a and b, the minor axis length max(shorter, major / 8)
  (maxAnisotropy of schemas/constants.json, sampling); the level of detail is log2(minor) plus
  the lod bias, clamped to [0, L − 1];
- trilinear: level floor(lod), or the next with probability fract(lod) (xi.w);
- anisotropic: the sample moves along the major axis by (xi.z − 0.5) · major, a box over the
  footprint's length;
- bilinear at the chosen level: p = uv · size − 0.5, texel floor(p + xi.xy) (floor(p) + 1 with
  probability fract(p) per axis: the bilinear weights), wrapped modulo the level's size (uv
  repeats).
Derivatives of zero give level 0; infinite ones (or lengths that overflow) the coarsest level,
without jitter; NaN anywhere in them level 0 without jitter; a NaN or infinite uv texel (0, 0)
of level 0. The math is float32 throughout, operation by operation as the shader does it.

bilinear_texels is the filter `bilinear` (SPMM_FILTER 2), the exact blend that the stochastic
filter's draws at magnification average to: the four level-0 texels around uv and their weights,
each texel shaded and the results blended (4 texel evaluations a sample; a reference).
"""

from dataclasses import dataclass

import numpy as np

from spmm.constants import CONSTANTS

MAX_ANISOTROPY = CONSTANTS["sampling"]["maxAnisotropy"]  # major / minor at most (dimensionless)
_F = np.float32


@dataclass(frozen=True)
class SelectionData:
    """What select_texel reads (the shader's spmmLevelRect and spmmLodBias): the pyramid's
    levels (spmm.core.packed_layout.PackedLevel, level 0 first) and the lod bias (levels)."""

    levels: tuple
    lod_bias: float = 0.0

    @classmethod
    def of(cls, material, lod_bias=0.0):
        """The SelectionData of a PackedMaterial (its pyramid: one level when it has none)."""
        return cls(tuple(material.pyramid), lod_bias)


def _rects(data):
    return np.array([(lv.x, lv.y, lv.width, lv.height) for lv in data.levels], np.int64)


def _broadcast(uv, dx, dy, xi):
    uv, dx, dy, xi = (np.asarray(v, _F) for v in (uv, dx, dy, xi))
    shape = np.broadcast_shapes(uv.shape[:-1], dx.shape[:-1], dy.shape[:-1], xi.shape[:-1])
    return (
        np.broadcast_to(uv, (*shape, 2)),
        np.broadcast_to(dx, (*shape, 2)),
        np.broadcast_to(dy, (*shape, 2)),
        np.broadcast_to(xi, (*shape, 4)),
    )


def not_finite(v):
    """True where v (…) is an infinity or a NaN: its exponent bits all set, as the shader reads
    them (a compiler may fold isnan and x != x away under fast math)."""
    bits = np.asarray(v, _F).view(np.uint32)
    return (bits & np.uint32(0x7F800000)) == np.uint32(0x7F800000)


def is_nan(v):
    """True where v (…) is a NaN: exponent bits all set and mantissa bits too."""
    bits = np.asarray(v, _F).view(np.uint32)
    return not_finite(v) & ((bits & np.uint32(0x007FFFFF)) != 0)


def _length(v):
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])


def _select(data, uv, dx, dy, xi, lod_nudge=0.0, position_nudge=0.0):
    """select_texel, with the continuous level of detail moved by lod_nudge and the sample
    position by position_nudge · (1 + |p|) level texels: for is_robust."""
    rects = _rects(data)
    top = len(rects) - 1
    uv, dx, dy, xi = _broadcast(uv, dx, dy, xi)
    size0 = rects[0, 2:].astype(_F)
    with np.errstate(all="ignore"):
        a = dx * size0
        b = dy * size0
        bad_uv = np.any(not_finite(uv), axis=-1)
        nan = np.any(is_nan(a), axis=-1) | np.any(is_nan(b), axis=-1)
        la, lb = _length(a), _length(b)
        major_len = np.maximum(la, lb)
        major = np.where((la >= lb)[..., None], a, b)
        minor_len = np.maximum(np.minimum(la, lb), major_len / _F(MAX_ANISOTROPY))
        coarsest = ~nan & not_finite(major_len)  # infinite derivatives, or lengths that overflow
        ok = ~nan & ~coarsest
        offset = np.where(ok[..., None], (xi[..., 2:3] - _F(0.5)) * major, _F(0))
        positive = ok & (minor_len > 0)
        lod = np.where(
            positive,
            np.log2(np.where(positive, minor_len, _F(1))) + _F(data.lod_bias) + _F(lod_nudge),
            _F(0),
        )
        lod = np.where(coarsest, _F(top), lod)
        lod = np.clip(lod, _F(0), _F(top))
        whole = np.floor(lod)
        level = whole.astype(np.int64) + (xi[..., 3] < lod - whole)
        level = np.where(bad_uv, 0, np.minimum(level, top))
        rect = rects[level]
        size = rect[..., 2:].astype(_F)
        centre = (uv - np.floor(uv)) * size0
        p = (centre + offset) * (size / size0) - _F(0.5)
        p = p + _F(position_nudge) * (_F(1) + np.abs(p))
        q = np.floor(p + xi[..., :2])
        # Wrap (uv repeats). q is a whole number: q − size · floor(q / size) is exact below 2^24,
        # and the fix-ups undo a quotient that a GPU's division rounded across a whole number.
        w = q - size * np.floor(q / size)
        w = np.where(w >= size, w - size, w)
        w = np.where(w < 0, w + size, w)
        w = np.where(np.isfinite(w), w, _F(0))
        t = np.clip(w, 0, size - 1).astype(np.int64)
    t = np.where(bad_uv[..., None], 0, t)
    return np.stack([rect[..., 0] + t[..., 0], rect[..., 1] + t[..., 1], level], axis=-1)


def select_texel(data, uv, dx, dy, xi):
    """(atlas x, atlas y, level) int64 (…, 3) of the texel a sample reads, for texture coordinates
    uv (…, 2), their screen derivatives dx, dy (…, 2) and four uniform numbers xi (…, 4) in
    [0, 1) (spmm.core.random.spmm_random); data: a SelectionData."""
    return _select(data, uv, dx, dy, xi)


def is_robust(data, uv, dx, dy, xi, lod_delta=1e-4, position_delta=1e-5):
    """True (…) where select_texel's choice stays the same with the level of detail moved by
    ±lod_delta and the sample position by ±position_delta · (1 + |p|) level texels: where float32
    rounding that differs between the GPU and numpy (log2, length, fused multiply-adds) cannot
    change the texel."""
    centre = _select(data, uv, dx, dy, xi)
    out = np.ones(centre.shape[:-1], bool)
    nudges = ((-lod_delta, 0), (lod_delta, 0), (0, -position_delta), (0, position_delta))
    for lod, position in nudges:
        out &= np.all(_select(data, uv, dx, dy, xi, lod, position) == centre, axis=-1)
    return out


def bilinear_texels(data, uv):
    """The four level-0 texels around texture coordinates uv (…, 2), centres at (i + 0.5) / size,
    wrapped (uv repeats), and their bilinear weights: (texels int64 (…, 4, 3) of (atlas x, atlas y,
    level 0), weights float32 (…, 4)), in the order (x0, y0), (x1, y0), (x0, y1), (x1, y1). The
    filter `bilinear` shades all four and blends them (filtering after shading exactly, 4 texel
    evaluations a sample: the close-up reference of issue 13). A NaN or infinite uv gives texel
    (0, 0) with weight 1 (select_texel's choice), the three after it with weight 0."""
    rect = _rects(data)[0]
    n = rect[2:]
    size = n.astype(_F)
    uv = np.asarray(uv, _F)
    with np.errstate(all="ignore"):
        bad = np.any(not_finite(uv), axis=-1)
        centre = np.where(bad[..., None], _F(0.5), (uv - np.floor(uv)) * size)
        p = centre - _F(0.5)
        low = np.floor(p)  # −1 … size − 1: fract(uv) ≤ 1 after rounding
        f = p - low  # the weights of the next column and row
    i0 = low.astype(np.int64)
    a = np.where(i0 < 0, i0 + n, i0)
    b = i0 + 1
    b = np.where(b >= n, b - n, b)
    xs = np.stack([a[..., 0], b[..., 0], a[..., 0], b[..., 0]], axis=-1)
    ys = np.stack([a[..., 1], a[..., 1], b[..., 1], b[..., 1]], axis=-1)
    texels = np.stack([rect[0] + xs, rect[1] + ys, np.zeros_like(xs)], axis=-1)
    gx, gy, fx, fy = _F(1) - f[..., 0], _F(1) - f[..., 1], f[..., 0], f[..., 1]
    weights = np.stack([gx * gy, fx * gy, gx * fy, fx * fy], axis=-1)
    return texels, weights
