"""Reprojection: parallax-compensated interpolation between the measured views that resamples
the measured data only once (issue 14; docs/parallax.md, "Reprojection").

A pixel at uv0 seen from wo shows the surface point s = parallax_uv(uv0, wo) at height h(s). The
renderer interpolates between the 3 measured view directions v_b around wo; in each measured
view's images the same surface point appears at p_b = s − h(s) · t(v_b) (the rectification's
shift, spmm.core.rectify), not at uv0. Reading view b's value at p_b rather than at uv0 follows
the surface point across the views, as view-dependent texture mapping does (Debevec et al.
1996), and at a measured view (wo = v_b) p_b is uv0 itself: the measured value comes back
unchanged. Unlike a rectified table read at the marched point, no resampled copy is resampled
again (FACTS.md, "Parallax and resampling": the double resampling eats most of the gain).

For an SPMM fitted to the BTF as measured (no rectification), each view vertex b takes the
texel under p_b: its lobes at (wi, wo) and its residual interpolated over the 3 light vertices
at view v_b, blended with the view weights:
Σ_b (w_b / Σw) lobes(t_b; wi, wo) + Σ_b w_b Σ_a w_a r(t_b; l_a, v_b)
(Σw < 1 only outside the measured hull, where the residual fades toward the horizon).
"""

import numpy as np

from spmm.core.relief import nearest_index, surface_points

# Views at or below this z are not shifted (t(v) = 0), as rectify does for wo.z ≤ 0.
MIN_VIEW_Z = 0.0


def vertex_point(s, hs, v, size):
    """p_b (…, 2) float32: where the surface point s (…, 2) at height hs (…,) appears in the images
    of measured view v (…, 3): s − hs · (v.x / v.z / W, v.y / v.z / H), no shift for v.z ≤ 0.
    size = (H, W) of the height field."""
    h, w = size
    s = np.asarray(s, np.float32)
    hs = np.asarray(hs, np.float32)
    v = np.asarray(v, np.float32)
    z = v[..., 2]
    safe = np.where(z > 0, z, np.float32(1))
    tx = np.where(z > 0, v[..., 0] / safe / np.float32(w), np.float32(0))
    ty = np.where(z > 0, v[..., 1] / safe / np.float32(h), np.float32(0))
    return np.stack([s[..., 0] - hs * tx, s[..., 1] - hs * ty], axis=-1)


def view_point(points, ids):
    """(…, 3) float32 the measured view directions `ids` (…,) of view_points' table `points`."""
    return np.asarray(points, np.float32)[np.asarray(ids)]


def view_points(triangulation):
    """(N, 3) float32 unit view directions from a triangulation's projected points (x, y), z from
    x² + y² + z² = 1: what the viewer's spmmViewPoints texture holds (float32 x, y)."""
    xy = np.asarray(triangulation.points, np.float32)
    z = np.sqrt(np.maximum(np.float32(1) - np.sum(xy * xy, axis=-1), np.float32(0)))
    return np.concatenate([xy, z[:, None]], axis=-1)


def height_at_points(relief, uv):
    """h (N,) of the relief at uv (N, 2): the march's bilinear lookup (spmm.core.parallax)."""
    from spmm.core.parallax import height_at

    return np.asarray(height_at(relief.height, uv), np.float64)


def vertex_points(relief, uv0, wo, vertex_dirs, steps, refinements):
    """(N, 3, 2) uv of the surface point each pixel uv0 (N, 2) shows from wo (3,), as seen in the
    images of each measured view vertex_dirs (3, 3): p_b = s − h(s) · t(v_b)."""
    s = surface_points(relief, uv0, wo, steps, refinements)
    hs = height_at_points(relief, s)
    h, w = relief.height.shape
    out = np.empty((len(uv0), len(vertex_dirs), 2))
    for b, v in enumerate(vertex_dirs):
        t = np.zeros(2) if v[2] <= MIN_VIEW_Z else np.array([v[0] / v[2] / w, v[1] / v[2] / h])
        out[:, b] = s - hs[:, None] * t
    return out


def reprojected_values(
    model, relief, texels, size, wi, wo, steps=8, refinements=4, filter="nearest"
):
    """(T, N, 3) the SPMM `model` (fitted to the BTF as measured) rendered with reprojection at
    the texel centres `texels` (T,) for pairs wi, wo (N, 3), nearest texel per view vertex
    (filter "bilinear": the four texels around p_b blended after shading, what the stochastic
    filter converges to up close). relief None: the model as today (every p_b = uv0)."""
    from spmm.core.model_at import lobes_at, model_triangulations, residual_at, weights_of
    from spmm.core.observed_scores import bilinear_stencil
    from spmm.core.relief import texel_centres

    tri = model_triangulations(model)
    uv0 = texel_centres(size)[texels]
    k = model.lpca_components
    out = np.zeros((len(texels), len(wi), 3))
    for n in range(len(wi)):
        a = np.broadcast_to(wi[n], (len(texels), 3))
        b = np.broadcast_to(wo[n], (len(texels), 3))
        light = weights_of(a, tri[0])
        view_ids, view_w = weights_of(b, tri[1])
        dirs = model.view_dirs[view_ids[0]]
        points = (
            np.repeat(uv0[:, None], 3, axis=1)
            if relief is None
            else vertex_points(relief, uv0, wo[n], dirs, steps, refinements)
        )
        value = np.zeros((len(texels), 3))
        # Outside the measured hull the view weights are attenuated toward the horizon (their
        # sum falls below 1, spmm.core.interpolation): that scales the residual, as today; the
        # lobes are analytic there and keep their full weight, blended by the normalised ones.
        total = view_w[0].sum()
        for v in range(3):
            if view_w[0, v] == 0:
                continue
            only = np.zeros_like(view_w)
            only[:, v] = 1.0
            if filter == "bilinear":
                index, weight = bilinear_stencil(points[:, v], size)
                stencil = [(index[j], weight[j]) for j in range(4)]
            else:
                stencil = [(nearest_index(points[:, v], size), 1.0)]
            for t, f in stencil:
                f = np.asarray(f)[..., None] if np.ndim(f) else f
                residual = residual_at(model, t, light, (view_ids, only), k)
                value += f * view_w[:, v, None] * residual
                value += f * (view_w[:, v, None] / total) * lobes_at(model, t, a, b)
        visible = (wi[n, 2] > 0) & (wo[n, 2] > 0)
        out[:, n] = np.maximum(value, 0.0) if visible else 0.0
    return out
