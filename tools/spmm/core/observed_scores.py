"""The fit report's "observed" figures of a model with relief (issue 14; docs/parallax.md).

A model with relief is fitted to the rectified (and deshadowed) BTF, so the report's levels score
it against that. What a user sees is the measured BTF: this scores the model as rendered (march
to the surface point, nearest texel there, times the visibility with shadowing) against the
original values at the fit's measured and held-out pairs, on a sample of texels, beside the raw
BTF's own 9-weight interpolation and the nearest pair from the fit directions at the same
held-out pairs. Held-out values use the model restricted to the fit directions, so its residual
tables are interpolated there as they would be at a direction never measured.
"""

from dataclasses import replace

import numpy as np

from spmm.core.holdout import holdout_mask
from spmm.core.relief import nearest_index, surface_points, texel_centres, visibility

SAMPLE_TEXELS = 2048
SAMPLE_PAIRS = 256


def restrict_directions(model, light_mask, view_mask):
    """The model with only the directions of the masks (its residual tables cut to them)."""
    return replace(
        model,
        light_dirs=model.light_dirs[light_mask],
        view_dirs=model.view_dirs[view_mask],
        residual_mean=model.residual_mean[:, light_mask][:, :, view_mask],
        lpca_basis=model.lpca_basis[:, :, light_mask][:, :, :, view_mask],
    )


def bilinear_stencil(uv, size):
    """(flat indices (4, N), weights (4, N)) of the bilinear blend between texel centres at uv
    (N, 2), wrapping (the filter bilinear's bilinear_texels at level 0)."""
    h, w = size
    gx = (np.asarray(uv[:, 0]) % 1.0) * w - 0.5
    gy = (np.asarray(uv[:, 1]) % 1.0) * h - 0.5
    x0, y0 = np.floor(gx), np.floor(gy)
    fx, fy = gx - x0, gy - y0
    x0, y0 = x0.astype(np.int64) % w, y0.astype(np.int64) % h
    x1, y1 = (x0 + 1) % w, (y0 + 1) % h
    index = np.stack([y0 * w + x0, y0 * w + x1, y1 * w + x0, y1 * w + x1])
    weight = np.stack([(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy])
    return index, weight


def rendered_values(model, relief, texels, size, wi, wo, filter="nearest"):
    """(T, N, 3) the model as rendered at the texel centres `texels` (T,) for pairs (N, 3)
    (relief method reprojection: spmm.core.reprojection.reprojected_values, nearest texel):
    each pixel marches to its surface point (relief None: stays), reads the nearest texel there
    (filter "bilinear": blends the four around it after shading, what the stochastic filter
    converges to up close) and, with shadowing, is multiplied by the visibility of wi at the
    nearest texel."""
    from spmm.core.model_at import evaluate_model, model_triangulations

    if relief is not None and relief.method == "reprojection":
        from spmm.core.reprojection import reprojected_values

        return reprojected_values(model, relief, texels, size, wi, wo)
    uv0 = texel_centres(size)[texels]
    tri = model_triangulations(model)
    out = np.empty((len(texels), len(wi), 3))
    for k in range(len(wi)):
        s = surface_points(relief, uv0, wo[k])
        t = nearest_index(s, size)
        a = np.broadcast_to(wi[k], (len(t), 3))
        b = np.broadcast_to(wo[k], (len(t), 3))
        if filter == "bilinear":
            index, weight = bilinear_stencil(s, size)
            value = sum(
                weight[j, :, None] * evaluate_model(model, index[j], a, b, triangulations=tri)
                for j in range(4)
            )
        else:
            value = evaluate_model(model, t, a, b, triangulations=tri)
        out[:, k] = value * visibility(relief, t, a)[:, None]
    return out


def _psnr(prediction, target, peak):
    from spmm.core.truth_scores import psnr, rmse

    return {"rmse": rmse(prediction, target), "psnr_db": psnr(prediction, target, peak)}


def observed_scores(btf, model, relief, options):
    """{"measured", "held_out", "held_out_raw_interpolation", "held_out_nearest_pair"} with
    {rmse, psnr_db} each, and the sample sizes."""
    from spmm.core.baselines import nearest_pair, raw_interpolation

    h, w = btf.size
    n_l, n_v = len(btf.light_dirs), len(btf.view_dirs)
    rng = np.random.default_rng(options.seed + 16)
    texels = np.sort(rng.choice(h * w, min(SAMPLE_TEXELS, h * w), replace=False))
    hold_l = holdout_mask(btf.light_dirs, options.holdout, options.seed)
    hold_v = holdout_mask(btf.view_dirs, options.holdout, options.seed + 1)
    held = (hold_l[:, None] | hold_v[None, :]).ravel()
    peak = float(np.max(btf.abrdf))
    flat = btf.abrdf.reshape(h * w, n_l * n_v, 3)
    out = {"texels": len(texels)}
    for name, mask, m in (
        ("measured", ~held, model),
        ("held_out", held, restrict_directions(model, ~hold_l, ~hold_v)),
    ):
        pairs = np.flatnonzero(mask)
        if len(pairs) == 0:
            continue
        if len(pairs) > SAMPLE_PAIRS:
            pairs = np.sort(rng.choice(pairs, SAMPLE_PAIRS, replace=False))
        wi, wo = btf.light_dirs[pairs // n_v], btf.view_dirs[pairs % n_v]
        target = np.asarray(flat[texels][:, pairs], np.float64)
        out[name] = _psnr(rendered_values(m, relief, texels, btf.size, wi, wo), target, peak)
        out[f"{name}_pairs"] = len(pairs)
        if name == "held_out":
            for label, fn in (
                ("held_out_raw_interpolation", raw_interpolation),
                ("held_out_nearest_pair", nearest_pair),
            ):
                value = fn(
                    btf.abrdf, btf.light_dirs, btf.view_dirs, wi, wo, texels, ~hold_l, ~hold_v
                )
                out[label] = _psnr(value, target, peak)
    return out
