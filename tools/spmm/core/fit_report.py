"""The fit report: RMSE and PSNR overall and per cluster, at the measured (fit) and the
held-out directions, for lobes only, lobes + mean residual, and + k LPCA components for each k,
with the byte size each level would pack to.

Held out: the lobes are analytic and are evaluated at the held-out directions directly; the
residual tables (mean and LPCA basis) are interpolated there from the fit directions with the
renderer's triangulation (spmm.core.fit_spmm.interpolation_matrix), as at any novel direction.
PSNR uses the BTF's largest value as the peak. Reconstructions are clamped at 0, as rendered.

The truth column (issue 14): at the same held-out pairs, the raw BTF's own 9-weight
interpolation from the fit directions (the a_l, a_v of interpolation_matrix applied to the data)
and its value at the nearest fit pair (spmm.core.baselines), so that each level's held-out PSNR
reads against what interpolating the table it replaces would give ("gain_over_raw_db").
"""

import numpy as np

from spmm.core.baselines import combine, interpolation_pairs, nearest_pairs
from spmm.core.spmm_model import FAMILY_NAMES, lobe_sum, lobe_table
from spmm.io.progress import progress_bar

HALF = 2  # bytes per packed float: the GPU format stores halfs (Silva et al. 2012, section 3)


def level_names(model):
    return ["lobes", "mean", *[f"lpca{k}" for k in range(1, model.lpca_components + 1)]]


def packed_bytes(model, level):
    """Bytes the level would pack to: per texel a cluster id (1 B), a lobe count (1 B) and per
    lobe an index (2 B) and RGB weights (3 halfs); per lobe of the table its family (1 B),
    parameters, normal (2 halfs) and twist (1 half); then residual tables in RGB halfs."""
    h, w = model.size
    m = model.texel_lobes.shape[-1]
    n_l, n_v = len(model.light_dirs), len(model.view_dirs)
    size = h * w * (2 + m * (2 + 3 * HALF))
    size += len(model.lobe_family) * (1 + (3 + 3) * HALF)
    if level == "lobes":
        return size
    size += model.cluster_count * n_l * n_v * 3 * HALF
    k = 0 if level == "mean" else int(level[4:])
    size += model.cluster_count * k * n_l * n_v * 3 * HALF + h * w * k * HALF
    return int(size)


def _stats(sq_sum, count, peak):
    rmse = float(np.sqrt(sq_sum / max(count, 1)))
    psnr = float("inf") if rmse == 0 else float(20 * np.log10(peak / rmse))
    return {"rmse": rmse, "psnr_db": psnr}


BASELINES = ("raw_interpolation", "nearest_pair")


def held_out_baselines(btf, context, held_pairs):
    """{baseline: (pair ids (P, k), weights (P, k) float32)} at the held-out pairs (flat l·V + v),
    from the fit directions only: the 9-weight interpolation and the nearest fit pair."""
    n_v = len(btf.view_dirs)
    wi, wo = btf.light_dirs[held_pairs // n_v], btf.view_dirs[held_pairs % n_v]
    fit_l, fit_v = ~context["hold_light"], ~context["hold_view"]
    out = {}
    for name, build in zip(BASELINES, (interpolation_pairs, nearest_pairs), strict=True):
        ids, weights = build(btf.light_dirs, btf.view_dirs, wi, wo, fit_l, fit_v)
        out[name] = (ids, weights.astype(np.float32))
    return out


def fit_report(btf, model, context, options, chunk=256):
    """The report dict, and per-texel / per-direction error arrays for the plots."""
    from spmm.core.fit_spmm import interpolation_matrix

    h, w = model.size
    n_l, n_v = len(model.light_dirs), len(model.view_dirs)
    # A texel source (spmm.core.texel_source.SourceBTF, `spmm fit --memory`) is read chunk by
    # chunk as the array is.
    texels = getattr(btf, "texels", None)
    flat = texels if texels is not None else btf.abrdf.reshape(h * w, n_l * n_v, 3)
    fit = np.zeros(n_l * n_v, bool)
    fit[context["fit_pairs"]] = True
    held = ~fit
    a_l = interpolation_matrix(model.light_dirs, ~context["hold_light"])
    a_v = interpolation_matrix(model.view_dirs, ~context["hold_view"])
    # The streamed fit contracts the three operands pairwise (at 151 × 151 directions the single
    # contraction alone takes minutes); the in-memory fit keeps its one-step sum, and its bytes.
    pairwise = texels is not None
    interp_mean = np.einsum("al,clvk,bv->cabk", a_l, model.residual_mean, a_v, optimize=pairwise)
    interp_basis = np.einsum("al,cjlvk,bv->cjabk", a_l, model.lpca_basis, a_v, optimize=pairwise)
    table = lobe_table(model).reshape(len(model.lobe_family), -1)
    levels = level_names(model)
    c_count, k_count = model.cluster_count, model.lpca_components
    # Per variant the pairs it is scored on and the residual tables there, float32: the errors
    # are sums of squares of values ≤ a few units, far inside float32's precision needs.
    variants = {}
    for variant, mean, basis, mask in (
        ("fit", model.residual_mean, model.lpca_basis, fit),
        ("held", interp_mean, interp_basis, held),
    ):
        pairs = np.flatnonzero(mask)
        if len(pairs):
            variants[variant] = (
                pairs,
                mean.reshape(c_count, n_l * n_v, 3)[:, pairs].astype(np.float32),
                basis.reshape(c_count, k_count, n_l * n_v, 3)[:, :, pairs].astype(np.float32),
            )
    held_pairs = np.flatnonzero(held)
    baselines = held_out_baselines(btf, context, held_pairs) if len(held_pairs) else {}
    baseline_sums = dict.fromkeys(baselines, 0.0)
    peak = 0.0
    sums = {lv: {"fit": np.zeros(c_count), "held": np.zeros(c_count)} for lv in levels}
    texel_error = np.zeros(h * w)
    pair_error = np.zeros(n_l * n_v)
    labels = model.cluster.ravel()
    coeff_all = model.lpca_coeff.reshape(h * w, -1).astype(np.float32)
    # A bar over the texels: at UBO2014 scale (400², 151 × 151, `--memory`) this pass decodes
    # every texel's values once and took 1167 s (docs/fit.md, "Memory at catalogue scale").
    with progress_bar(h * w, "report", options.progress, unit="texel") as bar:
        for start in range(0, h * w, chunk):
            t = np.arange(start, min(start + chunk, h * w))
            data = np.asarray(flat[t], np.float32)
            peak = max(peak, float(data.max()))
            c = labels[t]
            value = lobe_sum(model, t, table, np.float32)
            for name, (ids, weights) in baselines.items():
                error = combine(data, ids, weights) - data[:, held_pairs]
                baseline_sums[name] += float(np.square(error).sum(dtype=np.float64))
            for variant, (pairs, mean, basis) in variants.items():
                target = data[:, pairs]
                current = value[:, pairs]
                for level in levels:
                    if level == "mean":
                        current = current + mean[c]
                    elif level.startswith("lpca"):
                        k = int(level[4:]) - 1
                        current += coeff_all[t, k, None, None] * basis[c, k]
                    sq = np.square(np.maximum(current, 0) - target).sum(axis=2, dtype=np.float64)
                    per_texel = sq.sum(axis=1)
                    np.add.at(sums[level][variant], c, per_texel)
                    if variant == "fit" and level == levels[-1]:
                        texel_error[t] = np.sqrt(per_texel / (3 * len(pairs)))
                        pair_error[pairs] += sq.sum(axis=0)
            bar.update(len(t))
    counts = {
        "fit": np.bincount(labels, minlength=model.cluster_count) * fit.sum() * 3,
        "held": np.bincount(labels, minlength=model.cluster_count) * held.sum() * 3,
    }
    report = {
        "texels": {"width": w, "height": h},
        "directions": {
            "lights": n_l,
            "views": n_v,
            "held_out_lights": int(context["hold_light"].sum()),
            "held_out_views": int(context["hold_view"].sum()),
            "fit_pairs": int(fit.sum()),
            "held_out_pairs": int(held.sum()),
        },
        "clusters": model.cluster_count,
        "options": {
            "max_lobes": options.max_lobes,
            "lpca": options.lpca,
            "families": list(options.families),
            "seed": options.seed,
            "representatives": options.representatives,
            "holdout": options.holdout,
        },
        "peak": peak,
        "levels": {},
        "lobes": {
            "table_size": len(model.lobe_family),
            "count_histogram": np.bincount(
                model.lobe_count().ravel(), minlength=options.max_lobes + 1
            ).tolist(),
            "family_usage": family_usage(model),
        },
        "timings_s": dict(options.timings),
    }
    for level in levels:
        entry = {"bytes": packed_bytes(model, level)}
        for variant in ("fit", "held"):
            if counts[variant].sum() == 0:
                continue
            entry["measured" if variant == "fit" else "held_out"] = {
                **_stats(sums[level][variant].sum(), counts[variant].sum(), peak),
                "per_cluster": [
                    _stats(s, n, peak)
                    for s, n in zip(sums[level][variant], counts[variant], strict=True)
                ],
            }
        report["levels"][level] = entry
    if baselines:
        n = len(labels) * len(held_pairs) * 3
        report["held_out_baselines"] = {k: _stats(v, n, peak) for k, v in baseline_sums.items()}
        raw = report["held_out_baselines"]["raw_interpolation"]["psnr_db"]
        for entry in report["levels"].values():
            gain = entry["held_out"]["psnr_db"] - raw
            # Both exact (inf dB) has no gain to state: None, written as null.
            entry["held_out"]["gain_over_raw_db"] = None if np.isnan(gain) else float(gain)
    per_pair = np.sqrt(pair_error / max(h * w * 3, 1)).reshape(n_l, n_v)
    per_pair[~fit.reshape(n_l, n_v)] = np.nan
    return report, texel_error.reshape(h, w), per_pair


def family_usage(model):
    """{family: number of (texel, lobe) uses}."""
    used = model.texel_lobes[model.texel_lobes >= 0]
    fams = model.lobe_family[used]
    return {FAMILY_NAMES[f]: int(np.count_nonzero(fams == f)) for f in np.unique(fams)}
