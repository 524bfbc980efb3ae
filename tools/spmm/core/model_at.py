"""An SPMM (spmm.core.spmm_model.SPMMModel) evaluated at arbitrary (light, view) pairs, element by
element, in float64 from the fitted values: what the renderer shows at a novel direction, before
half-precision packing (spmm.core.evaluate.evaluate_spmm is the packed twin of the shader).

Per element (texel x, ω_i, ω_o): the texel's lobes Σ_j α_j ρ_j(ω_i, ω_o) analytically in their
rotated frames (Silva et al. 2012, eq. 1), then the cluster's mean residual and the first k LPCA
basis functions times the texel's coefficients, both tables interpolated with the 3 light × 3
view weights of the renderer (spmm.core.interpolation.direction_weights over the triangulations
of the model's direction sets, Silva et al. 2012, section 3.1); clamped at 0 and 0 below either
horizon, as rendered. Issue 14 scores models this way between the measured directions.
"""

import numpy as np

from spmm.core.interpolation import direction_weights
from spmm.core.lobes import FAMILIES, evaluate_lobe
from spmm.core.spmm_model import FAMILY_NAMES
from spmm.core.triangulation import triangulate
from spmm.errors import SPMMError

CHUNK = 1 << 16  # elements evaluated together: a few (chunk, 9, 3) float64 arrays, ~10 MB


def level_terms(model, level):
    """(residual used, LPCA components used) of a level: "lobes", "mean", "lpcaK", "full"."""
    k_max = model.lpca_components
    if level == "lobes":
        return False, 0
    if level == "mean":
        return True, 0
    if level == "full":
        return True, k_max
    if isinstance(level, str) and level.startswith("lpca") and level[4:].isdigit():
        k = int(level[4:])
        if 1 <= k <= k_max:
            return True, k
    raise SPMMError(
        f"level {level!r}: expected lobes, mean, full or lpca1…lpca{k_max} (the model has "
        f"{k_max} LPCA components)"
    )


def lobes_at(model, texel, wi, wo):
    """Σ_j α_j ρ_j (N, 3) of each element's texel (flat indices (N,)) at (wi, wo) (N, 3)."""
    h, w = model.size
    lobes = model.texel_lobes.reshape(h * w, -1)[texel]
    weights = model.texel_weights.reshape(h * w, -1, 3)[texel].astype(np.float64)
    out = np.zeros((len(texel), 3))
    for m in range(lobes.shape[1]):
        j = lobes[:, m]
        family = np.where(j >= 0, model.lobe_family[np.maximum(j, 0)], -1)
        for f in np.unique(family[family >= 0]):
            rows = np.flatnonzero(family == f)
            name = FAMILY_NAMES[f]
            n = len(FAMILIES[name].parameter_names)
            lobe = j[rows]
            params = tuple(model.lobe_params[lobe, i] for i in range(n))
            rho = evaluate_lobe(
                name, params, model.lobe_normal[lobe], model.lobe_twist[lobe], wi[rows], wo[rows]
            )
            out[rows] += weights[rows, m] * rho[:, None]
    return out


def residual_at(model, texel, light, view, k):
    """Mean residual plus k LPCA terms (N, 3), interpolated with the 9 weights of the light's and
    the view's (ids, weights) (direction_weights)."""
    cluster = model.cluster.ravel()[texel]
    coeff = model.lpca_coeff.reshape(len(model.cluster.ravel()), -1)[texel, :k].astype(np.float64)
    (ids_l, w_l), (ids_v, w_v) = light, view
    out = np.zeros((len(texel), 3))
    for a in range(3):
        for b in range(3):
            weight = (w_l[:, a] * w_v[:, b])[:, None]
            value = model.residual_mean[cluster, ids_l[:, a], ids_v[:, b]].astype(np.float64)
            for c in range(k):
                basis = model.lpca_basis[cluster, c, ids_l[:, a], ids_v[:, b]]
                value += coeff[:, c, None] * basis
            out += weight * value
    return out


def evaluate_model(model, texel, wi, wo, level="full", triangulations=None):
    """(N, 3) the model at elements (flat texel index texel (N,), row major; unit light wi (N, 3),
    unit view wo (N, 3), material frame) at `level`: "lobes", "mean" (+ mean residual), "lpcaK"
    (+ K LPCA terms) or "full". Clamped at 0; 0 at or below either horizon. triangulations:
    (light, view) Triangulations of model.light_dirs / view_dirs, to reuse between calls."""
    residual, k = level_terms(model, level)
    texel = np.asarray(texel, np.int64).ravel()
    wi = np.asarray(wi, np.float64).reshape(-1, 3)
    wo = np.asarray(wo, np.float64).reshape(-1, 3)
    if not len(texel) == len(wi) == len(wo):
        raise SPMMError(
            f"evaluate_model: texel, wi and wo need one row per element, got {len(texel)}, "
            f"{len(wi)} and {len(wo)}"
        )
    h, w = model.size
    if len(texel) and (texel.min() < 0 or texel.max() >= h * w):
        raise SPMMError(f"evaluate_model: texel indices must lie in 0…{h * w - 1}")
    if residual and triangulations is None:
        triangulations = model_triangulations(model)
    out = np.zeros((len(texel), 3))
    for s in range(0, len(texel), CHUNK):
        part = slice(s, s + CHUNK)
        t, a, b = texel[part], wi[part], wo[part]
        value = lobes_at(model, t, a, b)
        if residual:
            light = weights_of(a, triangulations[0])
            view = weights_of(b, triangulations[1])
            value += residual_at(model, t, light, view, k)
        visible = (a[:, 2] > 0) & (b[:, 2] > 0)
        out[part] = np.where(visible[:, None], np.maximum(value, 0.0), 0.0)
    return out


def weights_of(w, tri):
    """direction_weights of directions w (N, 3), computed once per distinct direction: a chunk
    holds few (the pairs repeat over texels) and the triangle search is the costly part."""
    unique, inverse = np.unique(w, axis=0, return_inverse=True)
    ids, weights = direction_weights(unique, tri)
    inverse = inverse.ravel()
    return ids[inverse], weights[inverse]


def model_triangulations(model):
    """(light, view) triangulations of the model's measured direction sets."""
    return triangulate(model.light_dirs), triangulate(model.view_dirs)
