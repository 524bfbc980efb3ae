"""Fit report files: report.json and PNG plots beside the model."""

import json
from pathlib import Path

import numpy as np

from spmm.io.atomic import atomic_directory


def write_report(folder, report, texel_error, pair_error):
    """Write folder/ (atomically): report.json, error-per-texel.png, error-per-direction.png,
    lobe-count.png, lobe-families.png; held-out-vs-baselines.png when the report has
    held_out_baselines, novel-directions.png when it has novel (issue 14's truth column)."""
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt

    with atomic_directory(folder) as tmp:
        (tmp / "report.json").write_text(json.dumps(report, indent=2) + "\n", "utf-8")

        fig, ax = plt.subplots(figsize=(4.5, 4))
        im = ax.imshow(texel_error[::-1], cmap="magma", interpolation="nearest")
        ax.set_title("RMSE per texel (full quality, fit directions)")
        ax.set_axis_off()
        fig.colorbar(im, ax=ax, shrink=0.8)
        fig.savefig(tmp / "error-per-texel.png", dpi=110, bbox_inches="tight")
        plt.close(fig)

        fig, ax = plt.subplots(figsize=(5, 4))
        im = ax.imshow(
            np.ma.masked_invalid(pair_error), cmap="viridis", aspect="auto", interpolation="nearest"
        )
        ax.set_xlabel("view index")
        ax.set_ylabel("light index")
        ax.set_title("RMSE per (light, view); blank: held out")
        fig.colorbar(im, ax=ax, shrink=0.8)
        fig.savefig(tmp / "error-per-direction.png", dpi=110, bbox_inches="tight")
        plt.close(fig)

        counts = report["lobes"]["count_histogram"]
        fig, ax = plt.subplots(figsize=(4.5, 3))
        ax.bar(range(len(counts)), counts, color="#8c2a1c")
        ax.set_xlabel("lobes per texel")
        ax.set_ylabel("texels")
        ax.set_title("Lobe count")
        fig.savefig(tmp / "lobe-count.png", dpi=110, bbox_inches="tight")
        plt.close(fig)

        usage = report["lobes"]["family_usage"]
        fig, ax = plt.subplots(figsize=(5.5, 3))
        ax.barh(list(usage), list(usage.values()), color="#2a5c8c")
        ax.set_xlabel("(texel, lobe) uses")
        ax.set_title("Lobe families")
        fig.savefig(tmp / "lobe-families.png", dpi=110, bbox_inches="tight")
        plt.close(fig)

        if report.get("held_out_baselines"):
            fig = held_out_plot(plt, report)
            fig.savefig(tmp / "held-out-vs-baselines.png", dpi=110, bbox_inches="tight")
            plt.close(fig)
        if "categories" in (report.get("novel") or {}):  # not {"skipped": why}
            fig = novel_plot(plt, report["novel"])
            fig.savefig(tmp / "novel-directions.png", dpi=110, bbox_inches="tight")
            plt.close(fig)


# Baseline names as the plots and summary lines show them, with their line colours.
BASELINE_LABELS = {
    "raw_interpolation": ("raw BTF, 9-weight interpolation", "#8c2a1c"),
    "nearest_pair": ("nearest measured pair", "#7a7a7a"),
}
# An exact value (inf dB) has no bar height: plots cap PSNR here (dB) and say so.
PLOT_CAP_DB = 80.0


def _finite_db(value):
    if value is None or not np.isfinite(value):
        return PLOT_CAP_DB
    return min(float(value), PLOT_CAP_DB)


def held_out_plot(plt, report):
    """Bars: each level's held-out PSNR; horizontal lines: the baselines at the same pairs."""
    levels = [k for k, v in report["levels"].items() if "held_out" in v]
    values = [_finite_db(report["levels"][k]["held_out"]["psnr_db"]) for k in levels]
    fig, ax = plt.subplots(figsize=(max(4.5, 0.55 * len(levels) + 2), 3.5))
    bars = ax.bar(levels, values, color="#2a5c8c", label="SPMM level")
    ax.bar_label(bars, fmt="%.1f", fontsize=7)
    lines = []
    for name, stats in report["held_out_baselines"].items():
        label, colour = BASELINE_LABELS.get(name, (name, "black"))
        lines.append(_finite_db(stats["psnr_db"]))
        ax.axhline(lines[-1], color=colour, linestyle="--", label=f"{label} ({lines[-1]:.1f})")
    _zoom(ax, values + lines)
    ax.set_ylabel("held-out PSNR (dB)")
    ax.set_title("Held-out pairs: model levels against the raw table")
    ax.tick_params(axis="x", labelrotation=45)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def _zoom(ax, values):
    """y from a little below the lowest value: differences of tenths of a dB stay visible."""
    ax.set_ylim(max(0.0, np.floor(min(values)) - 3.0), max(values) + 2.0)


def novel_plot(plt, novel):
    """Grouped bars: per category of novel directions, each predictor's PSNR against the exact
    values (spmm.core.truth_scores.novel_scores)."""
    categories = list(novel["categories"])
    names = list(dict.fromkeys(n for c in categories for n in novel["categories"][c]["scores"]))
    fig, ax = plt.subplots(figsize=(max(5.0, 1.6 * len(categories) + 1.5), 3.5))
    width = 0.8 / max(len(names), 1)
    x = np.arange(len(categories))
    every = []
    for i, name in enumerate(names):
        values = [
            _finite_db(novel["categories"][c]["scores"].get(name, {}).get("psnr_db"))
            for c in categories
        ]
        every += values
        label, colour = BASELINE_LABELS.get(name, (name, None))
        at = x + (i - (len(names) - 1) / 2) * width
        bars = ax.bar(at, values, width, label=label, color=colour)
        ax.bar_label(bars, fmt="%.1f", fontsize=7)
    _zoom(ax, every)
    ax.set_xticks(x, [f"{c}\n({novel['categories'][c]['pairs']} pairs)" for c in categories])
    ax.set_ylabel("PSNR against the exact values (dB)")
    ax.set_title(f"Novel directions (bars at {PLOT_CAP_DB:.0f} dB: exact)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def summary_lines(report):
    """Human-readable lines of a report: one per level, PSNR at measured and held-out pairs."""
    lines = [
        f"{report['texels']['width']}×{report['texels']['height']} texels, "
        f"{report['clusters']} clusters, {report['lobes']['table_size']} lobes in the "
        f"table; held out {report['directions']['held_out_lights']} lights and "
        f"{report['directions']['held_out_views']} views"
    ]
    for level, entry in report["levels"].items():
        measured = entry.get("measured", {}).get("psnr_db", float("nan"))
        held = entry.get("held_out", {}).get("psnr_db", float("nan"))
        megabytes = entry["bytes"] / 1e6
        gain = entry.get("held_out", {}).get("gain_over_raw_db")
        versus = "" if gain is None else f" ({gain:+.2f} dB over raw interpolation)"
        lines.append(
            f"  {level:8s} {megabytes:8.3f} MB   measured {measured:6.2f} dB   "
            f"held out {held:6.2f} dB{versus}"
        )
    for name, stats in (report.get("held_out_baselines") or {}).items():
        label = BASELINE_LABELS.get(name, (name,))[0]
        lines.append(f"  held out, {label}: {stats['psnr_db']:6.2f} dB")
    lines += novel_lines(report.get("novel"))
    usage = ", ".join(f"{k} {v}" for k, v in report["lobes"]["family_usage"].items())
    lines.append(f"  lobe families used: {usage}")
    pyramid = report.get("pyramid") or []
    if pyramid:
        lines.append(f"  pyramid: {len(pyramid)} levels, each against its box-filtered BTF")
        lines += [f"  {level_line(entry)}" for entry in pyramid]
    return lines


def novel_lines(novel):
    """Lines of a report's "novel" dict (spmm.core.truth_scores.novel_scores): per category the
    PSNR of every predictor against the exact values."""
    if not novel or "categories" not in novel:
        return []
    lines = ["  novel directions, PSNR against the exact values:"]
    for category, entry in novel["categories"].items():
        scores = "   ".join(f"{n} {s['psnr_db']:6.2f} dB" for n, s in entry["scores"].items())
        lines.append(f"    {category} ({entry['pairs']} pairs): {scores}")
    return lines


def level_line(entry):
    """One line of a pyramid level (an entry of the report's "pyramid" list): size, schedule,
    PSNR of its full reconstruction against its filtered BTF, fit time."""
    measured = entry.get("measured", {}).get("psnr_db", float("nan"))
    held = entry.get("held_out", {}).get("psnr_db", float("nan"))
    return (
        f"level {entry['level']}: {entry['width']}×{entry['height']} texels, "
        f"{entry['clusters']} clusters, ≤ {entry['max_lobes']} lobes, {entry['lpca']} LPCA   "
        f"measured {measured:6.2f} dB   held out {held:6.2f} dB   fit {entry['fit_time_s']:.1f} s"
    )


def read_report(path):
    return json.loads(Path(path).read_text("utf-8"))
