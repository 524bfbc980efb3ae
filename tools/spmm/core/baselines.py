"""The simplest predictions of a BTF between its measured directions, for the fit report's truth
column (issue 14): what a model must beat to be worth more than the table it replaces.

- raw_interpolation: the raw table interpolated with the renderer's 3 light × 3 view weights
  (spmm.core.triangulation.triangulate + spmm.core.interpolation.direction_weights, the same
  triangulation and hull policy as the shader and spmm.core.fit_spmm.interpolation_matrix);
- nearest_pair: the value at the nearest measured light and the nearest measured view.

Both can use only a subset of the measured directions (the fit directions of a held-out split)
and read an ABRDF (H, W, L, V, 3), a memory map too, a chunk of texels at a time and only the
(light, view) pairs the prediction needs.
"""

import numpy as np

from spmm.core.interpolation import direction_weights
from spmm.core.triangulation import triangulate

READ_ELEMENTS = 1 << 22  # values (texel × pair) read at once: 4 M × 3 float32 = 48 MB


def _fit_ids(dirs, fit):
    dirs = np.asarray(dirs, np.float64)
    return np.arange(len(dirs)) if fit is None else np.flatnonzero(np.asarray(fit, bool))


# A direction within this (per component, unit vectors) of a fit direction is that direction.
SAME_DIRECTION = 1e-12


def direction_ids(dirs, w, fit=None):
    """Ids (N, 3) into dirs and weights (N, 3) of unit directions w (N, 3), interpolated from the
    directions dirs[fit] (all when fit is None). At a fit direction itself the weights are
    (1, 0, 0) exactly, where the barycentric solve leaves rounding of ~1e-16, so that the table
    is returned unchanged where it was measured."""
    dirs = np.asarray(dirs, np.float64)
    w = np.asarray(w, np.float64)
    keep = _fit_ids(dirs, fit)
    ids, weights = direction_weights(w, triangulate(dirs[keep]))
    nearest = np.argmax(w @ dirs[keep].T, axis=1)
    same = np.max(np.abs(w - dirs[keep][nearest]), axis=1) <= SAME_DIRECTION
    ids[same] = nearest[same, None]
    weights[same] = [1.0, 0.0, 0.0]
    return keep[ids], weights


def interpolation_pairs(light_dirs, view_dirs, wi, wo, light_fit=None, view_fit=None):
    """Flat pair ids l·V + v (N, 9) and weights (N, 9) of the 9-weight interpolation at (wi, wo)."""
    ids_l, w_l = direction_ids(light_dirs, wi, light_fit)
    ids_v, w_v = direction_ids(view_dirs, wo, view_fit)
    n_v = len(view_dirs)
    ids = (ids_l[:, :, None] * n_v + ids_v[:, None, :]).reshape(len(ids_l), 9)
    return ids, (w_l[:, :, None] * w_v[:, None, :]).reshape(len(ids_l), 9)


def nearest_ids(dirs, w, fit=None):
    """Index (N,) into dirs of the direction of dirs[fit] with the largest dot product with w."""
    dirs = np.asarray(dirs, np.float64)
    keep = _fit_ids(dirs, fit)
    return keep[np.argmax(np.asarray(w, np.float64) @ dirs[keep].T, axis=1)]


def nearest_pairs(light_dirs, view_dirs, wi, wo, light_fit=None, view_fit=None):
    """Flat pair ids (N, 1) and weights (N, 1) of the nearest measured pair: weight 1, or 0 where
    either direction is at or below the horizon (a BTF value is 0 there)."""
    wi, wo = np.asarray(wi, np.float64), np.asarray(wo, np.float64)
    light = nearest_ids(light_dirs, wi, light_fit)
    ids = light * len(view_dirs) + nearest_ids(view_dirs, wo, view_fit)
    weights = ((wi[:, 2] > 0) & (wo[:, 2] > 0)).astype(np.float64)
    return ids[:, None], weights[:, None]


def combine(block, ids, weights):
    """Σ_k weights[n, k] · block[t, ids[n, k]] (T, N, 3) of values block (T, P, 3) in memory.

    Zero weights are skipped: at a pair whose light (or view) is a measured direction only 3 of
    the 9 weights are non-zero (direction_ids gives it (1, 0, 0)), and most held-out pairs of
    the fit report are such pairs, so this reads about a third of the values."""
    order = np.argsort(weights == 0, axis=1, kind="stable")  # non-zero weights first
    ids = np.take_along_axis(ids, order, axis=1)
    weights = np.take_along_axis(weights, order, axis=1)
    out = weights[None, :, 0, None] * block[:, ids[:, 0]]
    for k in range(1, ids.shape[1]):
        rows = np.flatnonzero(weights[:, k] != 0)
        if len(rows) == len(ids):
            out += weights[None, :, k, None] * block[:, ids[:, k]]
        elif len(rows):
            out[:, rows] += weights[None, rows, k, None] * block[:, ids[rows, k]]
    return out


def weighted_pairs(flat, texels, ids, weights):
    """Σ_k weights[n, k] · flat[t, ids[n, k]] (T, N, 3) for an ABRDF flat (H·W, L·V, 3), reading
    only the pairs in ids, a block of texels at a time."""
    texels = np.arange(flat.shape[0]) if texels is None else np.asarray(texels, np.int64)
    used, where = np.unique(ids, return_inverse=True)
    where = where.reshape(ids.shape)
    out = np.zeros((len(texels), len(ids), 3), np.float64)
    chunk = max(1, READ_ELEMENTS // max(len(used), 1))
    for s in range(0, len(texels), chunk):
        t = texels[s : s + chunk]
        block = np.asarray(flat[t[:, None], used[None, :]], np.float64)  # (t, U, 3)
        out[s : s + chunk] = combine(block, where, weights)
    return out


def _flat(abrdf):
    h, w, n_l, n_v, _ = abrdf.shape
    return abrdf.reshape(h * w, n_l * n_v, 3)  # a view, a memory map stays one


def raw_interpolation(
    abrdf, light_dirs, view_dirs, wi, wo, texels=None, light_fit=None, view_fit=None
):
    """(T, N, 3) the raw BTF abrdf (H, W, L, V, 3) interpolated at pairs (wi, wo) (N, 3) with the
    renderer's 9 weights, from the fit lights and views (boolean masks; all when None), for
    flat texel indices texels (all, row major, when None)."""
    ids, weights = interpolation_pairs(light_dirs, view_dirs, wi, wo, light_fit, view_fit)
    return weighted_pairs(_flat(abrdf), texels, ids, weights)


def nearest_pair(abrdf, light_dirs, view_dirs, wi, wo, texels=None, light_fit=None, view_fit=None):
    """(T, N, 3) the raw BTF's value at the nearest measured light and nearest measured view of
    each pair (largest dot product, among the fit directions), 0 below either horizon."""
    ids, weights = nearest_pairs(light_dirs, view_dirs, wi, wo, light_fit, view_fit)
    return weighted_pairs(_flat(abrdf), texels, ids, weights)
