"""Between the measured directions (issue 14): the SPMM with and without relief against exact
values at novel (light, view) pairs, beside the raw BTF's own 9-weight interpolation and the
nearest measured pair, in the same run.

For every material (the four procedural presets and the independently made basket weave,
bench/between/basket_weave.py) at every size: the BTF over the Bonn 81 × 81 directions; two fits
with the project's defaults at level 0 (`--levels 1`: the pyramid does not change level 0):
"today" (no relief, as before issue 14) and "relief" (height field estimated from the views,
rectified BTF, parallax forced on, shadowing as the fit's held-out scores decide); then PSNR
(peak: the BTF's largest value, as the fit report) at every texel centre for 200 novel interior
pairs (θ ≤ 75°), 50 beyond 75°, 30 near mirror (spmm.core.novel_pairs), and 200 measured pairs,
against the procedural renderer's exact values. Plus packed bytes and fit times.

Usage: .venv/bin/python bench/between/between_bench.py [--sizes 64,128] [--materials a,b]
       [--out bench/results/between] [--quick]
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from basket_weave import NAME as BASKET  # noqa: E402
from basket_weave import build as basket_build  # noqa: E402

from spmm.core.baselines import nearest_pair, raw_interpolation  # noqa: E402
from spmm.core.btf import BTF  # noqa: E402
from spmm.core.directions import ubo2003_directions  # noqa: E402
from spmm.core.fit_report import level_names, packed_bytes  # noqa: E402
from spmm.core.fit_spmm import FitOptions  # noqa: E402
from spmm.core.novel_pairs import novel_pairs  # noqa: E402
from spmm.core.observed_scores import rendered_values  # noqa: E402
from spmm.core.procedural import PRESETS, render_preset  # noqa: E402
from spmm.core.procedural.presets import register_builder  # noqa: E402
from spmm.core.pyramid import fit_pyramid  # noqa: E402
from spmm.core.relief_choice import choose_relief  # noqa: E402
from spmm.core.truth_scores import procedural_exact, psnr  # noqa: E402

MEASURED_PAIRS = 200


def render_btf(name, size):
    dirs = ubo2003_directions()
    abrdf, meta = render_preset(name, size, dirs, dirs, seed=0)
    return BTF(abrdf, dirs, dirs, meta)


def fit(btf, quick, relief_mode):
    """(model, relief, decision, seconds): a level-0 fit with the defaults (quick: smaller)."""
    options = FitOptions(progress=False)
    if quick:
        options = FitOptions(clusters=4, lpca=2, max_lobes=2, progress=False)
    start = time.perf_counter()
    relief, fit_btf, decision = None, btf, {"parallax": False}
    if relief_mode:
        relief, fit_btf, decision = choose_relief(btf, options.holdout, options.seed, "on", "auto")
    fitted = fit_pyramid(fit_btf, options, levels=1)
    return fitted[0].model, relief, decision, time.perf_counter() - start


def pair_sets(btf, seed):
    sets = novel_pairs(seed=seed)
    n = len(btf.light_dirs) * len(btf.view_dirs)
    pairs = np.random.default_rng(seed).choice(n, MEASURED_PAIRS, replace=False)
    nv = len(btf.view_dirs)
    sets = {"measured": (btf.light_dirs[pairs // nv], btf.view_dirs[pairs % nv]), **sets}
    return sets


def true_height(btf):
    """The procedural material's own height at the texel centres, in texel widths, min 0: the
    oracle that separates the height estimate's error from the design's limit."""
    from spmm.core.procedural.ray_march import texel_points
    from spmm.core.procedural.scene import build_scene

    meta = btf.meta
    scene = build_scene(meta["preset"], meta["size"], meta["seed"], btf.light_dirs[:1], False)
    x, y = texel_points(meta["size"])
    h = scene.height_at(x, y).reshape(btf.size) * meta["size"]
    return (h - h.min()).astype(np.float32)


def table_values(table, relief, size, light_dirs, view_dirs, wi, wo, shadow_vis=None):
    """(T, N, 3) a (rectified) table read as an SPMM's residual would be: march (relief None:
    stay), nearest texel, the renderer's 9-weight interpolation over all measured directions;
    with shadow_vis (T, L) the table is divided by it (at most 1/floor) and the visibility of
    the pair's light multiplies the result."""
    from spmm.core.baselines import interpolation_pairs
    from spmm.core.relief import SHADOW_FLOOR, nearest_index, surface_points, texel_centres
    from spmm.core.relief import visibility as relief_visibility

    n = size[0] * size[1]
    flat = table.reshape(n, len(light_dirs) * len(view_dirs), 3)
    ids, weights = interpolation_pairs(light_dirs, view_dirs, wi, wo)
    uv0 = texel_centres(size)
    out = np.empty((n, len(wi), 3))
    for k in range(len(wi)):
        t = nearest_index(surface_points(relief, uv0, wo[k]), size)
        value = np.zeros((n, 3))
        for j in range(ids.shape[1]):
            if weights[k, j] == 0:
                continue
            entry = flat[t, ids[k, j]].astype(np.float64)
            if shadow_vis is not None:
                light = ids[k, j] // len(view_dirs)
                entry = entry / np.maximum(shadow_vis[t, light], SHADOW_FLOOR)[:, None]
            value += weights[k, j] * entry
        if shadow_vis is not None:
            value *= relief_visibility(relief, t, np.broadcast_to(wi[k], (n, 3)))[:, None]
        out[:, k] = value
    return out


def table_reprojected(btf, relief, wi, wo):
    """(T, N, 3) parallax-compensated interpolation of the raw table, resampled once: the pixel
    marches to its surface point s (view wo), and each of the 3 measured view vertices b of wo
    reads the raw BTF bilinearly where s appears in that view's images, s − h(s)·t(v_b), with the
    renderer's 9 weights. At a measured view this reads the pixel's own value (exact up to the
    march); no rectified copy is resampled again (FACTS.md, "Parallax and resampling")."""
    from spmm.core.baselines import direction_ids
    from spmm.core.observed_scores import bilinear_stencil
    from spmm.core.relief import surface_points, texel_centres

    h, w = btf.size
    n_v = len(btf.view_dirs)
    flat = btf.abrdf.reshape(h * w, len(btf.light_dirs) * n_v, 3)
    lid, lw = direction_ids(btf.light_dirs, wi)
    vid, vw = direction_ids(btf.view_dirs, wo)
    uv0 = texel_centres(btf.size)
    height = relief.height.reshape(-1)
    out = np.zeros((h * w, len(wi), 3))
    for k in range(len(wi)):
        s = surface_points(relief, uv0, wo[k])
        f = s % 1.0
        # the surface point's height: bilinear in the height field at s (the march's own lookup)
        hi, hw = bilinear_stencil(f, btf.size)
        hs = sum(hw[j] * height[hi[j]] for j in range(4))
        for b in range(3):
            if vw[k, b] == 0:
                continue
            v = btf.view_dirs[vid[k, b]]
            t = np.array([v[0] / v[2] / w, v[1] / v[2] / h]) if v[2] > 0 else np.zeros(2)
            index, weight = bilinear_stencil(s - hs[:, None] * t, btf.size)
            for a in range(3):
                if lw[k, a] == 0:
                    continue
                pair = lid[k, a] * n_v + vid[k, b]
                sample = sum(weight[j, :, None] * flat[index[j], pair] for j in range(4))
                out[:, k] += lw[k, a] * vw[k, b] * sample
    return out


def table_predictors(btf, estimated):
    """{name: fn(wi, wo)}: the rectified tables of the estimated and the true height, and the
    true height with its horizon visibility, read between the samples (no fit)."""
    from spmm.core.horizon import horizon_map
    from spmm.core.rectify import rectify
    from spmm.core.relief import Relief, light_visibility

    out = {}
    truth = Relief(true_height(btf))
    for name, relief in (("table_parallax_estimated", estimated), ("table_parallax_true", truth)):
        if relief is None:
            continue
        rect = rectify(btf, relief.height).abrdf
        out[name] = (rect, Relief(relief.height), None)
    shadowed = Relief(truth.height, horizon_map(truth.height), 0.1)
    out["table_parallax_shadow_true"] = (
        out["table_parallax_true"][0],
        shadowed,
        light_visibility(shadowed, btf.light_dirs),
    )
    return out


def height_error(estimated, truth):
    if estimated is None:
        return None
    d = estimated.height - truth.height
    return float(np.sqrt(np.mean((d - d.mean()) ** 2)))  # up to the offset


def relief_bytes(model, relief):
    if relief is None:
        return 0
    h, w = model.size
    return h * w * 2 + (h * w * 8 * 2 if relief.horizon is not None else 0)


def score_categories(btf, predict):
    """{category: {predictor: PSNR dB, "pairs": N}} of predict(wi, wo, texels) → {name: (T, N, 3)}
    against the exact values at pair_sets' pairs, at every texel centre."""
    exact_fn = procedural_exact(btf.meta)
    texels = np.arange(btf.size[0] * btf.size[1])
    peak = float(np.max(btf.abrdf))
    scores = {}
    for category, (wi, wo) in pair_sets(btf, 14).items():
        exact = exact_fn(wi, wo)
        args = (btf.abrdf, btf.light_dirs, btf.view_dirs, wi, wo, texels)
        predictors = {
            "raw_interpolation": raw_interpolation(*args),
            "nearest_pair": nearest_pair(*args),
            **predict(wi, wo, texels),
        }
        scores[category] = {k: psnr(v, exact, peak) for k, v in predictors.items()}
        scores[category]["pairs"] = len(wi)
    return scores


def run_tables(name, size, log):
    """The table-only study (no fit): raw interpolation, nearest pair and the rectified tables
    of the estimated and the true height read between the samples. Cheap enough for every
    preset at 128² (a 128² fit takes 10–25 min on this machine, docs/benchmarks.md)."""
    from spmm.core.height_estimate import estimate_height
    from spmm.core.relief import Relief

    t0 = time.perf_counter()
    btf = render_btf(name, size)
    estimate = estimate_height(btf)
    relief = Relief(estimate.height) if estimate.registered else None
    log(f"{name} {size}²: BTF and height in {time.perf_counter() - t0:.0f} s: {estimate.reason}")
    tables = table_predictors(btf, relief)

    def predict(wi, wo, texels):
        out = {
            key: table_values(table, r, btf.size, btf.light_dirs, btf.view_dirs, wi, wo, vis)
            for key, (table, r, vis) in tables.items()
        }
        out["table_reprojected_true"] = table_reprojected(
            btf, tables["table_parallax_true"][1], wi, wo
        )
        if relief is not None:
            out["table_reprojected_estimated"] = table_reprojected(btf, relief, wi, wo)
        return out

    scores = score_categories(btf, predict)
    truth = tables["table_parallax_true"][1]
    log(f"  {json.dumps(scores)}")
    return {
        "material": name,
        "size": size,
        "mode": "table-only",
        "scores_db": scores,
        "height_max_texels": float(relief.height_max) if relief is not None else 0.0,
        "true_height_max_texels": float(truth.height_max),
        "height_rms_error_texels": height_error(relief, truth),
        "height_reason": estimate.reason,
    }


def run_material(name, size, quick, log, rectified=False):
    """The fitted study: today's fit, read as today and with reprojection on the estimated
    height (spmm.core.reprojection: no second fit), and with `rectified` the rectified-relief
    fit of spmm fit --parallax on as well (a second fit)."""
    from spmm.core.height_estimate import estimate_height
    from spmm.core.relief import Relief
    from spmm.core.reprojection import reprojected_values

    t0 = time.perf_counter()
    btf = render_btf(name, size)
    log(f"{name} {size}²: BTF rendered in {time.perf_counter() - t0:.0f} s")
    today, _, _, today_s = fit(btf, quick, False)
    log(f"  today's fit {today_s:.0f} s")
    estimate = estimate_height(btf)
    height = Relief(estimate.height) if estimate.registered else None
    log(f"  height in {estimate.seconds:.0f} s: {estimate.reason}")
    model, relief, decision, relief_s = None, None, {}, None
    if rectified:
        model, relief, decision, relief_s = fit(btf, quick, True)
        log(f"  rectified relief fit {relief_s:.0f} s: {decision.get('reason')}")
    truth = Relief(true_height(btf))  # the oracle for the table reprojection

    def predict(wi, wo, texels):
        out = {
            "spmm_today": rendered_values(today, None, texels, btf.size, wi, wo),
            "table_reprojected_true": table_reprojected(btf, truth, wi, wo),
        }
        if height is not None:
            out["spmm_reprojected"] = reprojected_values(today, height, texels, btf.size, wi, wo)
            out["table_reprojected_estimated"] = table_reprojected(btf, height, wi, wo)
        if model is not None:
            out["spmm_relief"] = rendered_values(model, relief, texels, btf.size, wi, wo)
            out["spmm_relief_bilinear"] = rendered_values(
                model, relief, texels, btf.size, wi, wo, "bilinear"
            )
        return out

    scores = score_categories(btf, predict)
    level = level_names(today)[-1]
    h, w = btf.size
    out = {
        "material": name,
        "size": size,
        "scores_db": scores,
        "bytes": {
            "today": packed_bytes(today, level),
            "reprojected": packed_bytes(today, level) + (h * w * 2 if height else 0),
        },
        "fit_s": {"today": today_s, "reprojected": today_s + estimate.seconds},
        "height_reason": estimate.reason,
        "height_max_texels": float(height.height_max) if height is not None else 0.0,
        "true_height_max_texels": float(truth.height_max),
        "height_rms_error_texels": height_error(height, truth),
    }
    if model is not None:
        out["bytes"]["relief"] = packed_bytes(model, level) + relief_bytes(model, relief)
        out["fit_s"]["relief"] = relief_s
        out["relief"] = {
            k: decision.get(k) for k in ("parallax", "shadowing", "softness", "reason")
        }
        out["held_out_proxy_psnr_db"] = decision.get("held_out_proxy_psnr_db")
    log(f"  {json.dumps(scores)}")
    return out


def finite_json(value):
    """value with every infinite PSNR (an exact prediction) as None: JSON has no Infinity."""
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, list):
        return [finite_json(v) for v in value]
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", default="64,128")
    p.add_argument("--materials", default=",".join([*PRESETS, BASKET]))
    p.add_argument("--basket-sizes", default="32,64", help="sizes of the basket weave")
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "between"))
    p.add_argument("--quick", action="store_true", help="16² basket weave only, small fits")
    p.add_argument(
        "--report-only",
        action="store_true",
        help="no runs: rewrite report.md, the plots and the JSON from the results already there",
    )
    p.add_argument(
        "--rectified",
        action="store_true",
        help="also fit the rectified-relief SPMM (spmm fit --parallax on; a second fit)",
    )
    p.add_argument(
        "--table-only",
        action="store_true",
        help="no fits: the rectified tables against raw interpolation (between-tables.json)",
    )
    args = p.parse_args(argv)
    register_builder(BASKET, basket_build)
    runs = []
    if args.quick:
        runs = [("basket-weave", 16)]
    else:
        for name in args.materials.split(","):
            sizes = args.basket_sizes if name == BASKET else args.sizes
            runs += [(name, int(s)) for s in sizes.split(",") if s]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results_file = out / ("between-tables.json" if args.table_only else "between.json")
    done = json.loads(results_file.read_text()) if results_file.exists() and not args.quick else []
    have = {(r["material"], r["size"]) for r in done}
    start = time.perf_counter()

    def log(text):
        print(f"[{time.perf_counter() - start:6.0f} s] {text}", flush=True)

    if args.report_only:
        runs = []
        done = finite_json(done)
        results_file.write_text(json.dumps(done, indent=1, allow_nan=False) + "\n")
    for name, size in runs:
        if (name, size) in have:
            log(f"{name} {size}²: already in {results_file.name}, kept")
            continue
        if args.table_only:
            done.append(run_tables(name, size, log))
        else:
            done.append(run_material(name, size, args.quick, log, args.rectified))
        tmp = results_file.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(finite_json(done), indent=1, allow_nan=False) + "\n")
        tmp.replace(results_file)  # a run cut short keeps every finished material
    from between_report import write_report

    other = out / ("between.json" if args.table_only else "between-tables.json")
    fitted, tables = (done, []) if not args.table_only else ([], done)
    if other.exists() and not args.quick:
        loaded = finite_json(json.loads(other.read_text()))
        if args.report_only:
            other.write_text(json.dumps(loaded, indent=1, allow_nan=False) + "\n")
        fitted, tables = (fitted, loaded) if not args.table_only else (loaded, tables)
    write_report(fitted, tables, out)
    biome = ROOT / "node_modules" / ".bin" / "biome"
    if biome.exists():  # the repository's JSON style (tabs), so that `biome ci` passes
        import subprocess

        for file in (results_file, other):
            if file.exists():
                subprocess.run(
                    [str(biome), "format", "--write", str(file)], check=False, capture_output=True
                )
    log(f"wrote {out}/")


if __name__ == "__main__":
    main()
