"""report.md and plots of bench/between/between_bench.py's results (issue 14)."""

import json
from pathlib import Path

CATEGORY_NAMES = {
    "measured": "measured",
    "interior": "novel ≤ 75°",
    "beyond_75": "beyond 75°",
    "near_mirror": "near mirror",
}
PREDICTORS = {
    "spmm_reprojected": "SPMM full, reprojected on the estimated height (issue 14)",
    "spmm_relief": "SPMM full, rectified relief fit, nearest texel",
    "spmm_relief_bilinear": "SPMM full, relief, bilinear after shading",
    "spmm_today": "SPMM full, today (no relief)",
    "raw_interpolation": "raw BTF, 9-weight interpolation",
    "nearest_pair": "nearest measured pair",
    "table_parallax_estimated": "table only: rectified (estimated height), 9 weights",
    "table_parallax_true": "table only: rectified (true height), 9 weights",
    "table_parallax_shadow_true": "table only: true height + horizon visibility",
    "table_reprojected_estimated": "table only: reprojected per view vertex (estimated height)",
    "table_reprojected_true": "table only: reprojected per view vertex (true height)",
}
AIMS = {"interior": 6.0, "beyond_75": 3.0, "near_mirror": 3.0}


def _db(value):
    return "exact" if value is None or value == float("inf") else f"{value:.1f}"


def table(result, gains=("spmm_relief", "spmm_relief_bilinear")):
    """Markdown table of one material and size, the issue's layout, with a row per predictor
    present and the gain of each of `gains` over the raw interpolation at the novel pairs."""
    cats = list(CATEGORY_NAMES)
    lines = [
        "| | " + " | ".join(CATEGORY_NAMES[c] for c in cats) + " |",
        "|---|" + "---|" * len(cats),
    ]
    scores = result["scores_db"]
    for key, label in PREDICTORS.items():
        if key not in scores["measured"]:
            continue
        row = [_db(scores[c][key]) for c in cats]
        lines.append(f"| {label} | " + " | ".join(row) + " |")
    for key in gains:
        if key not in scores["measured"]:
            continue
        gain = " | ".join(
            f"{scores[c][key] - scores[c]['raw_interpolation']:+.1f}" for c in cats[1:]
        )
        lines.append(f"| gain over raw interpolation: {PREDICTORS[key]} | – | {gain} |")
    return "\n".join(lines)


def aims(results, key="spmm_reprojected"):
    """Lines: each aim of the issue for predictor `key`, met or not, per material and size."""
    out = []
    for r in results:
        s = r["scores_db"]
        if key not in s["measured"]:
            out.append(f"- **{r['material']} {r['size']}²**: no height ({r['height_reason']})")
            continue
        parts = []
        for c, need in AIMS.items():
            gain = s[c][key] - s[c]["raw_interpolation"]
            over = s[c][key] - s[c]["spmm_today"]
            parts.append(
                f"{CATEGORY_NAMES[c]} {gain:+.1f} dB over raw (aim +{need:g}: "
                f"{'met' if gain >= need else 'not met'}; {over:+.1f} over today)"
            )
        loss = s["measured"]["spmm_today"] - s["measured"][key]
        parts.append(
            f"measured {s['measured'][key]:.1f} dB, {loss:+.2f} dB below today (aim ≤ 0.5: "
            f"{'met' if loss <= 0.5 else 'not met'}; ≥ 36 dB: "
            f"{'met' if s['measured'][key] >= 36 else 'not met'})"
        )
        variant = "reprojected" if key == "spmm_reprojected" else "relief"
        size = r["bytes"][variant] / r["bytes"]["today"] - 1
        fit = r["fit_s"][variant] / r["fit_s"]["today"]
        parts.append(f"bytes {size:+.1%} (aim ≤ +10 %), fit time {fit:.2f}× (aim ≤ 1.5×)")
        out.append(f"- **{r['material']} {r['size']}²**: " + "; ".join(parts))
    return out


def plot(results, path, colours=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    cats = list(CATEGORY_NAMES)[1:]
    colours = colours or FIT_COLOURS
    keys = [k for k in colours if any(k in r["scores_db"]["interior"] for r in results)]
    fig, axes = plt.subplots(
        1,
        len(cats),
        figsize=(4.2 * len(cats), 0.45 * len(results) * len(keys) / 4 + 2.4),
        sharey=True,
    )
    labels = [f"{r['material']} {r['size']}²" for r in results]
    y = np.arange(len(results))
    bar = 0.8 / len(keys)
    for ax, c in zip(axes, cats, strict=True):
        for k, key in enumerate(keys):
            values = [r["scores_db"][c].get(key, np.nan) for r in results]
            ax.barh(
                y + (k - (len(keys) - 1) / 2) * bar,
                values,
                bar,
                color=colours[key],
                label=PREDICTORS[key],
            )
        ax.set_title(CATEGORY_NAMES[c])
        ax.set_xlabel("PSNR against exact values (dB)")
        lo = np.nanmin([[r["scores_db"][c].get(key, np.nan) for key in keys] for r in results])
        ax.set_xlim(max(0, lo - 3), None)
    axes[0].set_yticks(y, labels)
    axes[0].invert_yaxis()
    axes[-1].legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


FIT_COLOURS = {
    "spmm_reprojected": "#8c2a1c",
    "spmm_relief": "#e07b39",
    "spmm_today": "#d9b25f",
    "table_reprojected_true": "#6a3d9a",
    "raw_interpolation": "#2a5c8c",
    "nearest_pair": "#9bb7d4",
}


TABLE_COLOURS = {
    "table_reprojected_estimated": "#6a3d9a",
    "table_reprojected_true": "#b39ddb",
    "table_parallax_shadow_true": "#8c2a1c",
    "table_parallax_true": "#c0392b",
    "table_parallax_estimated": "#d98c5f",
    "raw_interpolation": "#2a5c8c",
    "nearest_pair": "#9bb7d4",
}


def write_report(results, tables, out):
    """report.md and the plots of the fitted study (results) and the table-only one (tables)."""
    out = Path(out)
    if results:
        plot(results, out / "novel-directions.png")
    if tables:
        plot(tables, out / "tables-novel-directions.png", TABLE_COLOURS)
    parts = [
        "# Between the measured directions (issue 14)",
        "",
        "`npm run bench:between` (bench/between/between_bench.py): PSNR against the procedural",
        "renderer's exact values at every texel centre, peak the BTF's largest value; 200",
        "measured pairs, 200 novel pairs inside 75°, 50 beyond, 30 near mirror",
        "(spmm.core.novel_pairs, seed 14). Fits: the defaults at level 0 (`--levels 1`).",
        "",
        "![PSNR per category](novel-directions.png)",
        "",
        "## Aims",
        "",
        *aims(results),
        "",
    ]
    for r in results:
        gains = (
            "spmm_reprojected",
            "spmm_relief",
            "spmm_relief_bilinear",
            "table_reprojected_estimated",
            "table_reprojected_true",
        )
        text = (
            f"Height: {r['height_reason']}; max {r['height_max_texels']:.2f} texels (true "
            f"{r['true_height_max_texels']:.2f}, RMS error up to the offset "
            f"{r['height_rms_error_texels']}); bytes {r['bytes']['today']:,} today, "
            f"{r['bytes']['reprojected']:,} reprojected; fit {r['fit_s']['today']:.0f} s, "
            f"+ height {r['fit_s']['reprojected'] - r['fit_s']['today']:.0f} s."
        )
        if "relief" in r:
            text += (
                f" Rectified relief fit: {r['relief'].get('reason')}, "
                f"{r['bytes']['relief']:,} bytes, {r['fit_s']['relief']:.0f} s; held-out proxy "
                f"`{json.dumps(r['held_out_proxy_psnr_db'])}`."
            )
        parts += [f"## {r['material']}, {r['size']}² texels", "", table(r, gains), "", text, ""]
    filters = sorted(out.glob("filter-*.json"))
    if filters:
        parts += [
            "## The filter at the reprojected points (bench/between/filter_study.py)",
            "",
            "The same fit read with the nearest texel and bilinearly after shading (what the",
            "viewer's default stochastic filter converges to up close), today and reprojected.",
            "",
            "| material | predictor | measured | novel ≤ 75° | beyond 75° | near mirror |",
            "|---|---|---|---|---|---|",
        ]
        for path in filters:
            f = json.loads(path.read_text())
            for key in f["scores_db"]["measured"]:
                row = [_db(f["scores_db"][c][key]) for c in CATEGORY_NAMES]
                parts.append(f"| {f['material']} {f['size']}² | {key} | " + " | ".join(row) + " |")
        parts.append("")
    if tables:
        parts += [
            "## Table only (no fit)",
            "",
            "The tables an SPMM's residual interpolates, without the fit: the raw BTF, and the",
            "BTF rectified with the estimated height and with the procedural material's true",
            "height (the oracle: what a perfect height estimate would give this design), read at",
            "the marched surface point (nearest texel) with the renderer's 9 weights; the last",
            "also divides out and multiplies back the true height's horizon visibility",
            "(softness 0.1). `--table-only`.",
            "",
            "![Table-only PSNR per category](tables-novel-directions.png)",
            "",
        ]
        for r in tables:
            parts += [
                f"### {r['material']}, {r['size']}² texels",
                "",
                table(
                    r,
                    (
                        "table_parallax_estimated",
                        "table_parallax_true",
                        "table_parallax_shadow_true",
                        "table_reprojected_estimated",
                        "table_reprojected_true",
                    ),
                ),
                "",
                f"Height: {r['height_reason']}; max {r['height_max_texels']:.2f} texels (true "
                f"{r['true_height_max_texels']:.2f}; RMS error up to the offset "
                f"{r['height_rms_error_texels']}).",
                "",
            ]
    (out / "report.md").write_text("\n".join(parts) + "\n", "utf-8")
