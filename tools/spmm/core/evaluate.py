"""Reference evaluator of a packed material: the numpy twin of shaders/evaluate_spmm.glsl.

It mirrors the shader step by step on the packed (half-precision) values: a texel fetch (any
level of the prefiltered pyramid: the texels, lobes and lpca arrays are atlases, issue 13), the
texel's lobes (strongest first, at most the knobs' max_lobes) in their rotated frames, the
triangle lookup and nine weights per (light, view) pair (Silva et al. 2012, section 3.1), the
cluster's mean residual plus the texel's LPCA terms, then the clamp at zero and the zero below
either horizon. As in the shader, spmm_prepare_texel does what does not depend on the light
(spmm_prepare: of the level-0 texel under uv, the nearest filter), spmm_light adds one light
and shade_texel sums the lights (spmm.frag.glsl's). The GPU probes compare with this, so a test
can tell a shader error from a quantisation or a fitting error.
"""

from dataclasses import dataclass

import numpy as np

from spmm.core.interpolation import direction_weights
from spmm.core.lobes import FAMILIES, evaluate_lobe
from spmm.core.spmm_model import FAMILY_NAMES
from spmm.errors import SPMMError

RESIDUAL_MODES = ("none", "mean", "lpca")


@dataclass(frozen=True)
class Knobs:
    """Render-time quality (the material's properties in the viewer): lobes per texel at most,
    residual mode ("none", "mean", "lpca") and LPCA components used (≤ what is packed); and the
    live edits: RGB tint, roughness scale (edit_lobe_params), residual strength."""

    max_lobes: int = 16
    residual: str = "lpca"
    lpca_components: int = 64
    # Live edits at render time (Wu et al. 2011, section 6, edit lobe parameters):
    # value = max(0, tint · (lobes(edited) + residual_strength · residual)).
    tint: tuple = (1.0, 1.0, 1.0)
    roughness_scale: float = 1.0
    residual_strength: float = 1.0
    families: tuple | None = None  # the lobe families turned on (None: all); others give 0
    # Relief (issue 14): march steps (None: the material's manifest relief.steps; 0: no march)
    # and the horizon visibility (None: where the material has it).
    parallax_steps: int | None = None
    shadowing: bool | None = None


@dataclass
class EvaluationData:
    """What the shader sees: a packed material and the triangulations of its direction sets."""

    material: object  # spmm.core.packed_layout.PackedMaterial
    light_triangulation: object
    view_triangulation: object
    relief: object = None  # spmm.core.relief.Relief of the packed halves, or None
    relief_steps: int = 0  # the manifest's relief.steps and relief.refinements
    relief_refinements: int = 0
    relief_method: str = "rectified"  # the manifest's relief.method (docs/parallax.md)


@dataclass(frozen=True)
class Fragment:
    """What spmm_prepare_texel computes once per fragment, whatever the light (the shader's
    SPMMFragment): the atlas texel (y, x) and its level, its (level-local) cluster, the view
    direction wo, and wo's direction ids and weights in the view set (None when no residual is
    used)."""

    y: np.ndarray
    x: np.ndarray
    cluster: np.ndarray
    wo: np.ndarray
    view: tuple | None
    level: np.ndarray | int = 0


def texel_index(uv, size):
    """Nearest texel (row, column) of texture coordinates uv (…, 2) that repeat: u → x, v → y."""
    uv = np.asarray(uv, dtype=np.float64)
    height, width = size
    f = np.nan_to_num(uv - np.floor(uv), nan=0.0)
    x = np.clip((f[..., 0] * width).astype(np.int64), 0, width - 1)
    y = np.clip((f[..., 1] * height).astype(np.int64), 0, height - 1)
    return y, x


def nearest_texel(data, uv):
    """(atlas x, atlas y, level 0) int64 (…, 3): the level-0 texel under texture coordinates uv
    (…, 2), which repeat (the nearest filter)."""
    level0 = data.material.pyramid[0]
    y, x = texel_index(uv, (level0.height, level0.width))
    return np.stack([level0.x + x, level0.y + y, np.zeros_like(x)], axis=-1)


def evaluate_lobe_local(family, params, wi, wo):
    """ρ of a lobe of family index `family` for directions already in its frame (…, 3): the
    family dispatch of spmm.core.lobes.evaluate_lobe without the rotation (GLSL twin in
    shaders/evaluate_lobe_local.glsl). params (…, 3), in parameter_names order, padded."""
    spec = FAMILIES[FAMILY_NAMES[int(family)]]
    params = np.asarray(params, np.float64)
    return spec.function(wi, wo, *(params[..., i] for i in range(len(spec.parameter_names))))


# Parameter edits per family name (see edit_lobe_params), one entry a parameter in
# parameter_names order: "slope" parameters scale by s, "exponent" parameters by 1/s², each
# clamped to its bounds; None is left as it is. Families not listed have nothing to edit.
_EDITS = {
    "oren_nayar": ("slope",),
    "blinn_phong": ("exponent",),
    "ward": ("slope", "slope"),
    "cook_torrance": ("slope", None),
    "lafortune": (None, None, "exponent"),
    "ashikhmin_shirley": ("exponent", "exponent", None),
}


def edit_lobe_params(family, params, s):
    """Parameters (…, 3) of lobes of family index `family` under a roughness scale s (GLSL twin
    shaders/edit_lobe_params.glsl): slopes × s, cosine-power exponents ÷ s², clamped to the
    family's bounds (spmm.core.lobes.FAMILIES); s = 1 changes nothing."""
    params = np.array(params, np.float64)
    name = FAMILY_NAMES[int(family)]
    spec = FAMILIES[name]
    for i, kind in enumerate(_EDITS.get(name, ())):
        if kind is None:
            continue
        factor = s if kind == "slope" else 1.0 / (s * s)
        params[..., i] = np.clip(params[..., i] * factor, spec.lower[i], spec.upper[i])
    return params


def lobe_sum_packed(data, fragment, wi, knobs=Knobs()):
    """Σ_j α_j ρ_j(ω_i, ω_o) (…, 3) over each fragment texel's first min(m_x, knobs.max_lobes)
    lobes, with the knobs' roughness scale and families, for light directions wi (…, 3)."""
    material = data.material
    y, x, wo = fragment.y, fragment.x, fragment.wo
    out = np.zeros((*np.shape(wi)[:-1], 3))
    count = material.texels[y, x, 1].astype(np.int64)
    weights = material.lobe_weights()
    indices = material.lobe_indices()
    for j in range(min(material.max_lobes, knobs.max_lobes)):
        active = j < count
        if not active.any():
            continue
        family, params, normal, twist = material.table_entry(indices[j, y, x])
        for f, name in enumerate(FAMILY_NAMES):
            mask = active & (family == f)
            if not mask.any() or (knobs.families is not None and name not in knobs.families):
                continue
            n = len(FAMILIES[name].parameter_names)
            if knobs.roughness_scale != 1.0:
                params = params.copy()
                params[mask] = edit_lobe_params(f, params[mask], knobs.roughness_scale)
            rho = evaluate_lobe(
                name,
                tuple(params[mask][:, i] for i in range(n)),
                normal[mask],
                twist[mask],
                wi[mask],
                wo[mask],
            )
            out[mask] += weights[j, y, x][mask] * rho[:, None]
    return out


def residual_packed(data, fragment, light, knobs=Knobs()):
    """Mean residual plus k LPCA terms (…, 3), interpolated with the 3 × 3 weights of the light's
    direction ids and weights `light` (direction_weights) and the fragment's view ones; 0 when
    the fragment has no view weights (no residual used)."""
    material = data.material
    out = np.zeros((*np.shape(fragment.wo)[:-1], 3))
    if fragment.view is None:
        return out
    k = 0
    if knobs.residual == "lpca":
        k = min(knobs.lpca_components, material.lpca_components)
    ids_l, w_l = light
    ids_v, w_v = fragment.view
    # The fragment's level: its clusters' layers start at its residual layer, 1 + K_l apart, and
    # its LPCA terms stop at K_l (docs/format.md, manifest field levels).
    levels = material.pyramid
    level = np.broadcast_to(np.asarray(fragment.level, np.int64), np.shape(fragment.cluster))
    first = np.array([lv.residual_layer for lv in levels], np.int64)[level]
    k_level = np.array([lv.lpca_components for lv in levels], np.int64)[level]
    base = first + fragment.cluster * (1 + k_level)
    used = np.minimum(k, k_level)
    coeff = material.lpca_coefficients()[fragment.y, fragment.x]
    table = material.residual.astype(np.float64)
    for a in range(3):
        for b in range(3):
            weight = (w_l[..., a] * w_v[..., b])[..., None]
            sample = table[base, ids_l[..., a], ids_v[..., b]]
            for c in range(k):
                term = used > c
                layer = np.where(term, base + 1 + c, base)  # a layer that exists; masked below
                value = coeff[..., c, None] * table[layer, ids_l[..., a], ids_v[..., b]]
                sample = sample + np.where(term[..., None], value, 0.0)
            out += weight * sample
    return out


def _check_knobs(knobs):
    if knobs.residual not in RESIDUAL_MODES:
        raise SPMMError(f"residual mode {knobs.residual!r}: expected none, mean or lpca")


def spmm_prepare_texel(data, texel, wo, knobs=Knobs()):
    """The Fragment of atlas texels texel (…, 3) = (x, y, level) (select_texel, nearest_texel)
    seen from unit directions wo (…, 3), material frame: what does not depend on the light
    (Silva et al. 2012, section 3.1)."""
    _check_knobs(knobs)
    wo = np.asarray(wo, dtype=np.float64)
    texel = np.asarray(texel, np.int64)
    levels = len(data.material.pyramid)
    bad = texel.shape[-1:] != (3,)
    if not bad and texel.size:
        bad = texel[..., 2].min() < 0 or texel[..., 2].max() >= levels
    if bad:
        raise SPMMError(f"texel: expected (…, 3) (x, y, level) with levels 0…{levels - 1}")
    x, y, level = texel[..., 0], texel[..., 1], texel[..., 2]
    cluster = data.material.texels[y, x, 0].astype(np.int64)
    view = None
    if knobs.residual != "none" and data.material.residual is not None:
        view = direction_weights(wo, data.view_triangulation)
    return Fragment(y=y, x=x, cluster=cluster, wo=wo, view=view, level=level)


def spmm_prepare(data, uv, wo, knobs=Knobs()):
    """The Fragment of texture coordinates uv (…, 2) seen from unit directions wo (…, 3), material
    frame, with the nearest filter: spmm_prepare_texel(nearest_texel(uv), wo)."""
    return spmm_prepare_texel(data, nearest_texel(data, uv), wo, knobs)


def spmm_light(data, fragment, wi, knobs=Knobs()):
    """Reflected radiance (…, 3) of a Fragment for unit irradiance from unit directions wi (…, 3),
    material frame: the lobes plus the residual strength times the residual, times the tint,
    clamped at 0 (the residual may be negative, radiance may not); 0 when either direction is at
    or below the horizon."""
    _check_knobs(knobs)
    wi = np.asarray(wi, dtype=np.float64)
    value = lobe_sum_packed(data, fragment, wi, knobs)
    light = None
    if fragment.view is not None:
        light = direction_weights(wi, data.light_triangulation)
    value += knobs.residual_strength * residual_packed(data, fragment, light, knobs)
    value *= np.asarray(knobs.tint, np.float64)
    visible = (wi[..., 2] > 0) & (fragment.wo[..., 2] > 0)
    return np.where(visible[..., None], np.maximum(value, 0.0), 0.0)


def shade_texel(data, texel, wo, lights, horizon=None, knobs=Knobs()):
    """Radiance (…, 3) of atlas texels texel (…, 3) = (x, y, level) seen from unit directions wo
    (…, 3), material frame, under every light of `lights`, a sequence of (unit direction wi (…, 3)
    in the material frame, RGB colour (3,)): the sum of spmm_light · colour over the lights, with
    the light-independent work done once (the shader's shade_texel, whose lights are three's
    directional lights turned into the material frame by toLocal, each times its shadow map's
    visibility, then the environment's lights of issue 15: give those as more (wi, colour)
    pairs, a shadowed one with its colour times the visibility). horizon: None, or the (…, 8)
    horizon angles of the pixel's surface point, and then each light's value is multiplied by its
    horizon_visibility at the material's softness (SPMM_SHADOWING; issue 14). The filter
    `bilinear` blends four of these with bilinear_texels' weights (spmm.core.texel_select)."""
    from spmm.core.horizon_visibility import horizon_visibility

    fragment = spmm_prepare_texel(data, texel, wo, knobs)
    radiance = np.zeros((*fragment.wo.shape[:-1], 3))
    for wi, colour in lights:
        value = spmm_light(data, fragment, wi, knobs)
        if horizon is not None:
            value = value * horizon_visibility(horizon, wi, data.relief.softness)[..., None]
        radiance = radiance + value * np.asarray(colour, np.float64)
    return radiance


def relief_uv(data, uv, wo, knobs=Knobs()):
    """The uv every filter reads at (spmm.frag.glsl's main): uv itself, or with relief the
    surface point of the parallax march (spmm.core.parallax.parallax_uv at the knob's steps,
    the manifest's refinements, on the packed half heights; issue 14)."""
    from spmm.core.parallax import parallax_uv

    steps = data.relief_steps if knobs.parallax_steps is None else knobs.parallax_steps
    if data.relief is None or steps <= 0:
        return np.asarray(uv, np.float64)
    uv = np.asarray(uv, np.float64)
    wo = np.broadcast_to(np.asarray(wo, np.float64), (*uv.shape[:-1], 3))
    marched = parallax_uv(
        data.relief.height, uv, wo, data.relief.height_max, steps, data.relief_refinements
    )
    return np.asarray(marched, np.float64)


def relief_visibility(data, uv, wi, knobs=Knobs()):
    """(…,) the horizon visibility of wi at the level-0 texel under the (marched) uv, 1 where
    the material has no shadowing or the knob turns it off (the shader's SPMM_SHADOWING)."""
    from spmm.core.horizon_visibility import horizon_visibility

    wi = np.asarray(wi, np.float64)
    relief = data.relief
    on = knobs.shadowing is not False and relief is not None and relief.horizon is not None
    steps = data.relief_steps if knobs.parallax_steps is None else knobs.parallax_steps
    if not on or steps <= 0:  # shadowing needs the march (it is compiled with parallax only)
        return np.ones(np.broadcast_shapes(np.shape(uv)[:-1], wi.shape[:-1]))
    y, x = texel_index(uv, relief.height.shape)
    return np.asarray(horizon_visibility(relief.horizon[y, x], wi, relief.softness), np.float64)


def reprojecting(data, knobs=Knobs()):
    """True where the shader compiles SPMM_PARALLAX 2: relief method reprojection, steps > 0."""
    steps = data.relief_steps if knobs.parallax_steps is None else knobs.parallax_steps
    return data.relief is not None and data.relief_method == "reprojection" and steps > 0


def shade_vertex(data, texel, wo, lights, ids, weights, knobs=Knobs()):
    """shade_texel (without shadowing) with the Fragment's view weights replaced by `weights`
    (…, 3) at view ids `ids` (…, 3): one view vertex of the reprojection (reprojected_shade)."""
    from dataclasses import replace

    fragment = replace(spmm_prepare_texel(data, texel, wo, knobs), view=(ids, weights))
    radiance = np.zeros((*fragment.wo.shape[:-1], 3))
    for wi, colour in lights:
        value = spmm_light(data, fragment, wi, knobs)
        radiance = radiance + value * np.asarray(colour, np.float64)
    return radiance


def reprojected_shade(data, choose, uv, wo, lights, knobs=Knobs()):
    """Radiance (…, 3) of relief method reprojection (docs/parallax.md, "Reprojection"; the
    shader's SPMM_PARALLAX 2 path): the march to the surface point s, then per view vertex b of
    wo the texel the filter chooses (choose(p) → [(texel (…, 3), weight (…,))]) at p_b, where s
    appears in view b's images (spmm.core.reprojection.vertex_point), shaded with its residual at
    view vertex b alone (weight: the vertices' total), blended by w_b / total. lights as
    shade_texel's."""
    from spmm.core.parallax import height_at
    from spmm.core.reprojection import vertex_point, view_point, view_points

    wo = np.asarray(wo, np.float64)
    s = relief_uv(data, uv, wo, knobs)
    hs = np.asarray(height_at(data.relief.height, s), np.float32)
    ids, weights = direction_weights(wo, data.view_triangulation)
    total = weights.sum(axis=-1)
    dirs = view_points(data.view_triangulation)
    radiance = np.zeros((*wo.shape[:-1], 3))
    for b in range(3):
        w_b = weights[..., b]
        if not np.any(w_b > 0):
            continue
        p = vertex_point(s, hs, view_point(dirs, ids[..., b]), data.relief.height.shape)
        only = np.zeros_like(weights)
        only[..., b] = total
        blend = np.where(w_b > 0, w_b / np.where(total > 0, total, 1.0), 0.0)[..., None]
        for texel, weight in choose(np.asarray(p, np.float64)):
            value = shade_vertex(data, texel, wo, lights, ids, only, knobs)
            radiance = radiance + blend * np.asarray(weight)[..., None] * value
    return radiance


def evaluate_spmm(data, uv, wi, wo, knobs=Knobs()):
    """Reflected radiance for unit irradiance (…, 3) at texture coordinates uv (…, 2):
    spmm_light(spmm_prepare(uv', wo), wi) · V at the marched uv' (relief_uv, relief_visibility;
    uv' = uv without relief).

    wi, wo: unit light and view directions (…, 3) in the material frame, pointing away from the
    surface. Clamped at 0; 0 when either direction is at or below the horizon.
    """
    if reprojecting(data, knobs):
        one = np.ones(np.shape(uv)[:-1])
        return reprojected_shade(
            data, lambda p: [(nearest_texel(data, p), one)], uv, wo, [(wi, (1, 1, 1))], knobs
        )
    uv = relief_uv(data, uv, wo, knobs)
    value = spmm_light(data, spmm_prepare(data, uv, wo, knobs), wi, knobs)
    return value * relief_visibility(data, uv, wi, knobs)[..., None]
