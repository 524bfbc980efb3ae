"""Whether a material's relief pays for itself (issue 14, "model only what a scene requires").

Before the fit, the height field is estimated and the BTF rectified; then three predictors are
scored at the fit's own held-out pairs (spmm.core.holdout, the same seeds as fit_spmm), on a
sample of texels, against the measured values:

- flat: the raw table interpolated from the fit directions with the renderer's 9 weights (what
  the residual tables of an SPMM without relief do between the samples);
- parallax: the pixel marches to its surface point (spmm.core.relief.surface_points) and reads the
  rectified table there (nearest texel), interpolated the same way;
- parallax + shadowing: the same on the deshadowed table, times the horizon visibility of the
  held-out light, for each candidate softness.

Table interpolation is what carries an SPMM between the samples (its lobes are smooth), so these
are a cheap stand-in for fitting every variant (which would triple the fit time). A variant is
kept when it beats the simpler one by at least MIN_GAIN_DB; the scores and the reasons go into the
fit report and the manifest.
"""

import time

import numpy as np

from spmm.core.holdout import holdout_mask
from spmm.core.relief import (
    SHADOW_FLOOR,
    Relief,
    deshadow,
    light_visibility,
    nearest_index,
    surface_points,
    texel_centres,
    visibility,
)
from spmm.core.truth_scores import psnr as _psnr
from spmm.errors import SPMMError

MIN_GAIN_DB = 0.25  # a variant must beat the simpler one by this much at held-out pairs
SOFTNESS_CANDIDATES = (0.05, 0.1, 0.2)  # radians: the visibility's half width
SAMPLE_TEXELS = 4096
SAMPLE_PAIRS = 384
MODES = ("auto", "on", "off")


def _weights(dirs, fit_mask, rows):
    """Interpolation weights of directions `rows` from the fit directions: (ids (N, 3), w (N, 3))
    into the full direction list (spmm.core.fit_spmm.interpolation_matrix's weights)."""
    from spmm.core.interpolation import direction_weights
    from spmm.core.triangulation import triangulate

    fit = np.flatnonzero(fit_mask)
    ids, w = direction_weights(dirs[rows], triangulate(dirs[fit]))
    return fit[ids], w


def _interpolate(table, texels, light, view):
    """Σ over the 3 × 3 weights of table[texel, light id, view id] (T, 3) for one pair."""
    (li, lw), (vi, vw) = light, view
    out = np.zeros((len(texels), 3))
    for a in range(3):
        for b in range(3):
            weight = lw[a] * vw[b]
            if weight != 0.0:
                out += weight * table[texels, li[a], vi[b]]
    return out


def _reprojected(raw, relief, s, btf, light, view):
    """Reprojection of the raw table (spmm.core.reprojection): each view vertex b read at the
    nearest texel of p_b = s − h(s)·t(v_b), the light vertices interpolated there."""
    from spmm.core.parallax import height_at
    from spmm.core.reprojection import vertex_point

    hs = np.asarray(height_at(relief.height, s), np.float32)
    (li, lw), (vi, vw) = light, view
    out = np.zeros((len(s), 3))
    for b in range(3):
        if vw[b] == 0.0:
            continue
        p = vertex_point(s, hs, btf.view_dirs[vi[b]], relief.height.shape)
        t = nearest_index(np.asarray(p, np.float64), btf.size)
        for a in range(3):
            if lw[a] != 0.0:
                out += lw[a] * vw[b] * raw[t, li[a], vi[b]]
    return out


def held_out_pairs(btf, holdout, seed, count=SAMPLE_PAIRS):
    """(light index, view index) arrays of up to `count` held-out pairs (light or view held out),
    with the fit masks (fit_spmm's split)."""
    hold_l = holdout_mask(btf.light_dirs, holdout, seed)
    hold_v = holdout_mask(btf.view_dirs, holdout, seed + 1)
    held = np.flatnonzero((hold_l[:, None] | hold_v[None, :]).ravel())
    rng = np.random.default_rng(seed + 14)
    if len(held) > count:
        held = np.sort(rng.choice(held, count, replace=False))
    n_v = len(btf.view_dirs)
    return held // n_v, held % n_v, ~hold_l, ~hold_v


def proxy_scores(btf, rectified, relief, holdout, seed, softness=SOFTNESS_CANDIDATES):
    """{"flat", "reprojection", "parallax", "shadowing" {softness: dB}} held-out PSNR of the
    predictors; without a rectified BTF (None: a forced reprojection) no "parallax" and no
    "shadowing"."""
    h, w = btf.size
    n = h * w
    rng = np.random.default_rng(seed + 15)
    texels = np.sort(rng.choice(n, min(SAMPLE_TEXELS, n), replace=False))
    li, vi, fit_l, fit_v = held_out_pairs(btf, holdout, seed)
    if len(li) == 0:
        return None
    raw = btf.abrdf.reshape(n, len(btf.light_dirs), len(btf.view_dirs), 3)
    rect = None if rectified is None else rectified.abrdf.reshape(raw.shape)
    light_w = _weights(btf.light_dirs, fit_l, li)
    view_w = _weights(btf.view_dirs, fit_v, vi)
    uv0 = texel_centres(btf.size)[texels]
    peak = float(np.max(btf.abrdf))
    targets, flat, par, reprojected = [], [], [], []
    shadow = {s: [] for s in softness}
    for k in range(len(li)):
        light = (light_w[0][k], light_w[1][k])
        view = (view_w[0][k], view_w[1][k])
        targets.append(np.asarray(raw[texels, li[k], vi[k]], np.float64))
        flat.append(_interpolate(raw, texels, light, view))
        s = surface_points(relief, uv0, btf.view_dirs[vi[k]])
        t = nearest_index(s, btf.size)
        if rect is not None:
            par.append(_interpolate(rect, t, light, view))
        reprojected.append(_reprojected(raw, relief, s, btf, light, view))
        if relief.horizon is not None:
            for soft in softness:
                shadow[soft].append((t, light, view, li[k]))
    target = np.stack(targets)
    scores = {
        "flat": _psnr(np.stack(flat), target, peak),
        "reprojection": _psnr(np.stack(reprojected), target, peak),
    }
    if rect is not None:
        scores["parallax"] = _psnr(np.stack(par), target, peak)
    if relief.horizon is not None:
        scores["shadowing"] = {}
        for soft in softness:
            r = Relief(relief.height, relief.horizon, soft)
            vis = np.maximum(light_visibility(r, btf.light_dirs), SHADOW_FLOOR)  # (n, L)
            preds = []
            for t, light, view, l_index in shadow[soft]:
                value = np.zeros((len(t), 3))
                for a in range(3):
                    for b in range(3):
                        weight = light[1][a] * view[1][b]
                        if weight != 0.0:
                            lid = light[0][a]
                            value += weight * rect[t, lid, view[0][b]] / vis[t, lid, None]
                v_held = visibility(r, t, np.broadcast_to(btf.light_dirs[l_index], (len(t), 3)))
                preds.append(value * v_held[:, None])
            scores["shadowing"][f"{soft:g}"] = _psnr(np.stack(preds), target, peak)
    return scores


METHODS = ("auto", "rectified", "reprojection")


def choose_relief(
    btf, holdout, seed, parallax="auto", shadowing="auto", progress=None, method="auto"
):
    """(Relief or None, the BTF to fit, the decision dict for the report and the manifest).

    parallax, shadowing: "auto" (the held-out scores decide), "on" (kept whatever the scores,
    if the views register) or "off". method: "rectified", "reprojection" or "auto" (the better
    at the held-out pairs). Shadowing needs the rectified method (its deshadowed fit)."""
    from spmm.core.height_estimate import estimate_height
    from spmm.core.horizon import horizon_map
    from spmm.core.rectify import rectify

    for name, mode in (("--parallax", parallax), ("--shadowing", shadowing)):
        if mode not in MODES:
            raise SPMMError(f"{name}: {mode!r}; expected auto, on or off")
    if method not in METHODS:
        raise SPMMError(f"--relief-method: {method!r}; expected auto, rectified or reprojection")
    decision = {"parallax": False, "shadowing": False, "modes": [parallax, shadowing]}
    if parallax == "off":
        decision["reason"] = "--parallax off"
        return None, btf, decision
    start = time.perf_counter()
    estimate = estimate_height(btf, progress=progress)
    decision["height"] = {
        "registered": bool(estimate.registered),
        "reason": estimate.reason,
        "height_max_texels": float(estimate.height.max()),
        "error_flat": float(estimate.error_flat),
        "error_registered": float(estimate.error_registered),
        "iterations": int(estimate.iterations),
        "seconds": float(estimate.seconds),
    }
    if not estimate.registered or float(estimate.height.max()) <= 0:
        decision["reason"] = f"height 0: {estimate.reason}"
        decision["seconds"] = time.perf_counter() - start
        return None, btf, decision
    # A forced reprojection fits the BTF as measured: no rectified copy, no horizon to score.
    forced = method == "reprojection"
    horizon = horizon_map(estimate.height) if shadowing != "off" and not forced else None
    relief = Relief(np.asarray(estimate.height, np.float32), horizon)
    rectified = None if forced else rectify(btf, relief.height)
    scores = proxy_scores(btf, rectified, relief, holdout, seed)
    decision["held_out_proxy_psnr_db"] = scores
    if method == "auto" and shadowing == "on":
        method = "rectified"  # shadowing is fitted with the rectified method only
    if method == "auto":
        better = scores is not None and scores["reprojection"] >= scores["parallax"]
        method = "reprojection" if better or scores is None else "rectified"
    decision["method"] = method
    best = (
        scores[{"rectified": "parallax", "reprojection": "reprojection"}[method]] if scores else 0
    )
    keep_parallax = parallax == "on" or (
        scores is not None and best >= scores["flat"] + MIN_GAIN_DB
    )
    if not keep_parallax:
        decision["reason"] = (
            f"parallax does not pay: held-out {best:.2f} dB ({method}) against "
            f"{scores['flat']:.2f} dB flat"
            if scores
            else "no held-out pairs to decide on (--holdout 0); use --parallax on"
        )
        decision["seconds"] = time.perf_counter() - start
        return None, btf, decision
    decision["parallax"] = True
    if method == "reprojection":  # the BTF as measured; no horizon (docs/parallax.md)
        decision["reason"] = "kept: parallax (reprojection)"
        decision["seconds"] = time.perf_counter() - start
        return Relief(relief.height, method="reprojection"), btf, decision
    fit_btf, chosen = rectified, Relief(relief.height)
    if horizon is not None:
        best = max(scores["shadowing"], key=scores["shadowing"].get) if scores else "0.1"
        gain = scores["shadowing"][best] - scores["parallax"] if scores else 0.0
        if shadowing == "on" or gain >= MIN_GAIN_DB:
            chosen = Relief(relief.height, horizon, float(best))
            fit_btf = deshadow(rectified, chosen)
            decision["shadowing"] = True
            decision["softness"] = float(best)
        else:
            decision["shadowing_reason"] = (
                f"shadowing does not pay: +{gain:.2f} dB held-out (needs {MIN_GAIN_DB})"
            )
    decision["reason"] = (
        "kept: "
        + ", ".join(name for name in ("parallax", "shadowing") if decision[name])
        + " (rectified)"
    )
    decision["seconds"] = time.perf_counter() - start
    return chosen, fit_btf, decision
