"""Fit report files: report.json and PNG plots beside the model."""

import json
from pathlib import Path

import numpy as np

from spmm.io.atomic import atomic_directory


def write_report(folder, report, texel_error, pair_error):
    """Write folder/ (atomically): report.json, error-per-texel.png, error-per-direction.png,
    lobe-count.png, lobe-families.png."""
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
        lines.append(
            f"  {level:8s} {megabytes:8.3f} MB   measured {measured:6.2f} dB   "
            f"held out {held:6.2f} dB"
        )
    usage = ", ".join(f"{k} {v}" for k, v in report["lobes"]["family_usage"].items())
    lines.append(f"  lobe families used: {usage}")
    pyramid = report.get("pyramid") or []
    if pyramid:
        lines.append(f"  pyramid: {len(pyramid)} levels, each against its box-filtered BTF")
        lines += [f"  {level_line(entry)}" for entry in pyramid]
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
