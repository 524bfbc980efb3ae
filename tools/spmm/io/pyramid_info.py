"""What `spmm info` prints for a packed material or a model archive: the levels of its
prefiltered pyramid (issue 13; docs/format.md, docs/fit.md), each with its size, its rectangle
in the texel atlas, clusters, lobes, LPCA components and PSNR against its box-filtered BTF."""

from pathlib import Path

import numpy as np

from spmm.io.archives import SPMM_MODEL_FORMAT, archive_format


def _psnr(value):
    """A PSNR in dB for a line: None is an exact reconstruction (JSON has no infinity)."""
    if value is None or value == float("inf"):
        return "exact"
    return f"{value:.2f} dB"


def describe_packed(folder):
    """A JSON-ready description of a packed material: its sizes, tier and levels (the
    manifest's, checked against the textures by spmm.io.packed_reader)."""
    from spmm.io.packed_reader import load_packed

    data, manifest = load_packed(folder)
    h, w = data.material.atlas_size
    listed = sum(f["bytes"] for f in manifest["files"] if f["path"] != "preview.png")
    indices = data.material.lobe_indices()
    counts = data.material.texels[..., 1]
    levels = []
    for entry, level in zip(manifest["levels"], data.material.pyramid, strict=True):
        rows = slice(level.y, level.y + level.height)
        cols = slice(level.x, level.x + level.width)
        block, count = indices[:, rows, cols], counts[rows, cols]
        used = np.arange(len(block))[:, None, None] < count  # slots j < m_x hold lobes
        levels.append({**entry, "lobesUsed": int(np.unique(block[used]).size)})
    return {
        "kind": "packed material",
        "name": manifest["name"],
        "texels": manifest["texels"],
        "atlas": {"width": w, "height": h},
        "quality": manifest["quality"],
        "residual": manifest["model"]["residual"],
        "lobeTableSize": manifest["model"]["lobeTableSize"],
        "bytesFetched": listed + (folder / "manifest.json").stat().st_size,
        "levels": levels,
        "relief": manifest.get("relief"),
    }


def describe_model(path):
    """A JSON-ready description of a model archive: each pyramid level's size, the rectangle
    it packs to, its clusters, lobes and LPCA components, and the fit report's PSNR against its
    filtered BTF (full reconstruction, measured and held-out pairs)."""
    from spmm.core.pyramid import atlas_rects
    from spmm.io.archives import load_relief, load_spmm_levels

    models, report = load_spmm_levels(path)
    relief = load_relief(path)
    h, w = models[0].size
    rects, (atlas_w, atlas_h) = atlas_rects(w, h, len(models))
    pyramid = report.get("pyramid") or []
    levels = []
    for k, (model, (x, y, lw, lh)) in enumerate(zip(models, rects, strict=True)):
        entry = {
            "level": k,
            "x": x,
            "y": y,
            "width": lw,
            "height": lh,
            "clusters": model.cluster_count,
            "maxLobes": int(model.lobe_count().max()),
            "lobeTableSize": len(model.lobe_family),
            "lpcaComponents": model.lpca_components,
        }
        if k < len(pyramid) and isinstance(pyramid[k], dict):
            for src, dst in (("measured", "psnrDb"), ("held_out", "heldOutPsnrDb")):
                value = pyramid[k].get(src, {}).get("psnr_db")
                entry[dst] = None if value == float("inf") else value
        levels.append(entry)
    return {
        "kind": "model",
        "texels": {"width": w, "height": h},
        "atlas": {"width": atlas_w, "height": atlas_h},
        "levels": levels,
        "relief": None
        if relief is None
        else {
            "heightMax": relief.height_max,
            "shadowing": relief.shadowing,
            "softness": relief.softness,
            "reason": (report.get("relief") or {}).get("reason"),
        },
    }


def level_lines(input_name, info):
    """The lines `spmm info` prints for a describe_packed or describe_model description."""
    t, a = info["texels"], info["atlas"]
    head = f"{input_name}: {info['kind']}, {t['width']}×{t['height']} texels"
    if info["kind"] == "packed material":
        head += (
            f", {info['quality']} tier, residual {info['residual']}, "
            f"{info['lobeTableSize']} lobes in the table, {info['bytesFetched']} bytes fetched"
        )
    count = len(info["levels"])
    lines = [head, f"  {count} pyramid level(s) in a {a['width']}×{a['height']} atlas"]
    for e in info["levels"]:
        lobes = (
            f"{e['lobesUsed']} lobes used, ≤ {e['maxLobes']} a texel"
            if "lobesUsed" in e
            else f"{e['lobeTableSize']} lobes, ≤ {e['maxLobes']} a texel"
        )
        psnr = "no fit figures"
        if "psnrDb" in e:
            psnr = f"{_psnr(e['psnrDb'])} against its filtered BTF"
            if "heldOutPsnrDb" in e:
                psnr += f" ({_psnr(e['heldOutPsnrDb'])} held out)"
        lines.append(
            f"  level {e['level']}: {e['width']}×{e['height']} at ({e['x']}, {e['y']}), "
            f"{e['clusters']} clusters, {lobes}, {e['lpcaComponents']} LPCA, {psnr}"
        )
    relief = info.get("relief")
    if relief:
        shadow = (
            f"shadowing (softness {relief['softness']:g} rad)"
            if relief["shadowing"]
            else ("no shadowing")
        )
        march = f", {relief['steps']} march steps" if "steps" in relief else ""
        lines.append(
            f"  relief: heights up to {relief['heightMax']:.3g} texel widths, {shadow}{march}"
        )
    else:
        lines.append("  relief: none (flat)")
    return lines


def levels_input(path):
    """'packed' for a packed material folder, 'model' for a model archive, else None (a BTF)."""
    path = Path(path)
    if path.is_dir() and (path / "manifest.json").is_file():
        return "packed"
    if path.is_file() and path.suffix == ".npz" and archive_format(path) == SPMM_MODEL_FORMAT:
        return "model"
    return None
