"""Rectification (issue 14): each view's images resampled at the parallax-shifted positions, so
that a texel holds its own surface point's reflectance in every view.

The observed BTF at reference-plane point uv0 shows the surface point s that the view ray hits,
s = uv0 + height(s) · t(wo) with t(wo) = (wo.x / wo.z, wo.y / wo.z) texels per texel of height
(docs/parallax.md). Rectified: R(s, wi, wo) = B(s − height(s) · t(wo), wi, wo), bilinear between
texel centres with wrap (the material tiles), the lookup of the conventions' height_at.
"""

import numpy as np

from spmm.core.btf import BTF
from spmm.errors import SPMMError


def view_shift(wo):
    """t(wo) = (wo.x / wo.z, wo.y / wo.z): the parallax shift in texels (columns, rows) per texel
    of height; (0, 0) for directions at or below the horizon (wo.z <= 0), which are not shifted."""
    x, y, z = (float(c) for c in np.asarray(wo, dtype=np.float64).reshape(3))
    if z <= 0.0:
        return 0.0, 0.0
    return x / z, y / z


def shift_field(height, wo):
    """(rows, columns) (H, W) float64: where R(s, ·, wo) is read in B, in texel-index
    coordinates (texel (i, j)'s centre is (i, j)): (i − h·t_y, j − h·t_x)."""
    h = np.asarray(height, dtype=np.float64)
    tx, ty = view_shift(wo)
    rows, cols = np.indices(h.shape, dtype=np.float64)
    return rows - h * ty, cols - h * tx


def bilinear_stencil(rows, cols, shape):
    """Flat indices (4 arrays) and weights (fx, fy) of a bilinear lookup with wrap at texel-index
    positions (rows, cols) of an (H, W) grid: the conventions' height_at, in index units."""
    height, width = shape
    y0f = np.floor(rows)
    x0f = np.floor(cols)
    fy = rows - y0f
    fx = cols - x0f
    y0 = np.mod(y0f.astype(np.int64), height)
    x0 = np.mod(x0f.astype(np.int64), width)
    y1 = np.where(y0 + 1 == height, 0, y0 + 1)
    x1 = np.where(x0 + 1 == width, 0, x0 + 1)
    index = (y0 * width + x0, y0 * width + x1, y1 * width + x0, y1 * width + x1)
    return index, fx, fy


def sample_wrap(image, rows, cols):
    """image (H, W, …) sampled bilinearly with wrap at texel-index positions rows, cols (any
    equal shapes); the result has shape rows.shape + image.shape[2:] in image's dtype.

    A lookup at a whole-texel position returns that texel exactly (the weight of the other
    texel is exactly 0), so whole-texel shifts reproduce np.roll bit for bit."""
    image = np.asarray(image)
    index, fx, fy = bilinear_stencil(rows, cols, image.shape[:2])
    flat = image.reshape((image.shape[0] * image.shape[1], *image.shape[2:]))
    trailing = (1,) * (image.ndim - 2)  # weights broadcast over the trailing axes
    dtype = image.dtype if image.dtype.kind == "f" else np.float64
    fx = fx.astype(dtype).reshape(fx.shape + trailing)
    fy = fy.astype(dtype).reshape(fy.shape + trailing)
    a, b, c, d = (np.take(flat, i, axis=0) for i in index)
    # a + fx·(b − a), in place (the BTF's views are large): exact a where fx = 0
    b -= a
    b *= fx
    b += a
    d -= c
    d *= fx
    d += c
    d -= b
    d *= fy
    d += b
    return d


def check_height(height, size, where="rectify"):
    """height as a finite (H, W) float64 array matching the BTF's texel size."""
    h = np.asarray(height)
    if h.dtype.kind != "f":
        raise SPMMError(f"{where}: height has dtype {h.dtype}; expected floating-point values")
    if h.shape != tuple(size):
        raise SPMMError(
            f"{where}: height has shape {h.shape}, expected {tuple(size)} (the BTF's H, W)"
        )
    if not np.all(np.isfinite(h)):
        raise SPMMError(f"{where}: height has non-finite values; expected finite texel widths")
    return h.astype(np.float64, copy=False)


def rectify(btf, height, out=None):
    """The rectified BTF (same shape, float32, or written into `out`): every view's images
    resampled at s − height(s)·t(wo), view by view so a memory-mapped BTF is read one view at a
    time. Views with wo.z <= 0 are copied unchanged; height 0 gives an identical array.
    meta gains "rectified": True."""
    abrdf = btf.abrdf
    if abrdf.ndim != 5 or abrdf.shape[-1] != 3:
        raise SPMMError(f"rectify: abrdf has shape {abrdf.shape}, expected (H, W, L, V, 3)")
    rows_n, cols_n, _n_l, n_v, _ = abrdf.shape
    views = np.asarray(btf.view_dirs, dtype=np.float64)
    if views.shape != (n_v, 3):
        raise SPMMError(f"rectify: view_dirs has shape {views.shape}, expected ({n_v}, 3)")
    h = check_height(height, (rows_n, cols_n))
    if out is None:
        out = np.empty(abrdf.shape, np.float32)
    elif tuple(out.shape) != abrdf.shape:
        raise SPMMError(f"rectify: out has shape {tuple(out.shape)}, expected {abrdf.shape}")
    for v in range(n_v):
        block = np.asarray(abrdf[:, :, :, v, :], dtype=np.float32)  # (H, W, L, 3)
        if views[v, 2] <= 0.0 or not np.any(h):
            out[:, :, :, v, :] = block
            continue
        rows, cols = shift_field(h, views[v])
        out[:, :, :, v, :] = sample_wrap(block, rows, cols)
    return BTF(out, btf.light_dirs, btf.view_dirs, {**btf.meta, "rectified": True})
