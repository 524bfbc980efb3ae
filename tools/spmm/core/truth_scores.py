"""Accuracy against the exact values between the measured directions (issue 14's truth column).

A procedural preset (spmm.core.procedural) can be rendered at any (light, view) pair, so a model
fitted to its measured samples, and the simplest baselines (spmm.core.baselines), can be scored
where no sample was taken: at the categories of spmm.core.novel_pairs. PSNR uses the peak the fit
report uses, the BTF's largest measured value.
"""

import dataclasses

import numpy as np

from spmm.errors import SPMMError


def rmse(values, exact):
    d = np.asarray(values, np.float64) - np.asarray(exact, np.float64)
    return float(np.sqrt(np.mean(d * d))) if d.size else float("nan")


def psnr(values, exact, peak):
    """20 log10(peak / RMSE) in dB over every element; inf when they are equal."""
    e = rmse(values, exact)
    return float("inf") if e == 0 else float(20 * np.log10(peak / e))


def novel_scores(exact_fn, predictors, pairs, peak):
    """PSNR of each predictor against the exact values, per category of pairs:
    {"peak": peak, "categories": {category: {"pairs": N, "scores": {name: {rmse, psnr_db}}}}}.

    exact_fn(wi, wo) → (T, N, 3) exact values; predictors: {name: fn(wi, wo) → (T, N, 3)};
    pairs: {category: (wi (N, 3), wo (N, 3))} (spmm.core.novel_pairs.novel_pairs); peak: the
    BTF's largest measured value. A category without pairs is left out.
    """
    out = {"peak": float(peak), "categories": {}}
    for category, (wi, wo) in pairs.items():
        if len(wi) == 0:
            continue
        exact = np.asarray(exact_fn(wi, wo), np.float64)
        scores = {}
        for name, fn in predictors.items():
            value = np.asarray(fn(wi, wo), np.float64)
            if value.shape != exact.shape:
                raise SPMMError(
                    f"novel_scores: predictor {name!r} gave shape {value.shape} at {category}, "
                    f"the exact values have {exact.shape}"
                )
            e = rmse(value, exact)
            scores[name] = {"rmse": e, "psnr_db": psnr(value, exact, peak)}
        out["categories"][category] = {"pairs": len(wi), "scores": scores}
    return out


def procedural_exact(meta):
    """fn(wi (N, 3), wo (N, 3)) → (H·W, N, 3) float64: the exact values of the procedural BTF
    that `meta` describes (spmm.core.procedural.render.meta: generator "procedural", preset,
    size, seed) at every texel (row major) for each pair.

    Pairs are grouped by view, as render_preset_view renders one view for many lights: the scene
    (material grid and one shadow map per distinct light) is built once per call, then each view
    is marched once and shaded for its own lights only, which is what render_preset_view does
    for those lights (the shadow map of a light does not depend on the others).
    """
    from spmm.core.procedural.render import check_preset, unit_directions, view_block
    from spmm.core.procedural.scene import scene_for

    if not isinstance(meta, dict) or meta.get("generator") != "procedural":
        got = meta.get("generator") if isinstance(meta, dict) else type(meta).__name__
        raise SPMMError(
            f"meta: field generator is {got!r}; exact values exist only for procedural presets"
        )
    for field in ("preset", "size"):
        if field not in meta:
            raise SPMMError(f"meta: procedural BTF without field {field!r}")
    name = meta["preset"]
    try:
        size = check_preset(name, meta["size"])
    except ValueError as e:
        raise SPMMError(f"meta: {e}") from None
    seed = meta.get("seed")
    seed = 0 if seed is None else seed

    def exact(wi, wo):
        wi = unit_directions(wi, "wi")
        wo = unit_directions(wo, "wo")
        if len(wi) != len(wo):
            raise SPMMError(f"procedural_exact: {len(wi)} lights for {len(wo)} views")
        out = np.zeros((size * size, len(wi), 3))
        if not len(wi):
            return out
        lights, light_of = np.unique(wi, axis=0, return_inverse=True)
        views, view_of = np.unique(wo, axis=0, return_inverse=True)
        light_of, view_of = light_of.ravel(), view_of.ravel()
        scene = scene_for(name, size, seed, lights)
        for v, view in enumerate(views):
            rows = np.flatnonzero(view_of == v)
            own = np.unique(light_of[rows])
            sub = dataclasses.replace(scene, lights=lights[own], visibility=scene.visibility[own])
            block = view_block(sub, view).reshape(size * size, len(own), 3)
            out[:, rows] = block[:, np.searchsorted(own, light_of[rows])]
        return out

    return exact
