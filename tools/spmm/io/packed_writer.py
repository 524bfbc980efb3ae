"""Pack a fitted SPMM into the viewer's files (manifest version 2).

Textures (layouts in spmm.core.packed_layout): texels (cluster id, lobe count), lobes (half
weights and 2-byte table indices, one array layer per lobe slot), lobe table, residual (mean and
LPCA basis per cluster, array layers), LPCA coefficients; as KTX2 (optionally zstd
supercompressed) or 16-bit PNG. Plus the direction sets (spmm.io.directions_file), a preview and
the manifest. The folder is written under a temporary name and renamed at the end
(spmm.io.atomic), so a failed or interrupted pack leaves nothing behind; the manifest is
checked against its schema before it is written.
"""

import hashlib
import json
import math
from pathlib import Path

import numpy as np

from spmm import __version__
from spmm.constants import MANIFEST_VERSION
from spmm.core.evaluate import EvaluationData, evaluate_spmm
from spmm.core.fit_report import level_names
from spmm.core.packed_layout import measured_values, pack_pyramid
from spmm.core.spmm_model import lobe_sum, lobe_table
from spmm.errors import SPMMError
from spmm.io.atomic import atomic_directory
from spmm.io.directions_file import directions_document, parse_directions
from spmm.io.ktx2 import encode_ktx2
from spmm.io.png16 import write_png16
from spmm.io.schema import validate

PREVIEW_FILE = "preview.png"
ERROR_SAMPLE = 1024  # texels sampled for the packed-versus-model error

FILE_STEMS = {
    "texels": "texels",
    "lobes": "lobes",
    "lobeTable": "lobe-table",
    "residual": "residual",
    "lpca": "lpca",
    "height": "height",
    "horizon": "horizon",
}
# The relief's textures (issue 14, docs/parallax.md): level 0 only, with or without a pyramid.
RELIEF_LAYOUTS = {
    "height": "texel (x, y): r the height in level-0 texel widths",
    "horizon": "layer k, texel (x, y): horizon angles (radians) of sectors 4k … 4k + 3",
}
LAYOUTS = {
    "texels": "texel (x, y): r cluster id, g lobe count",
    "lobes": "layer j, texel (x, y): rgb lobe j's RGB weight as half bits, a its table index",
    "lobeTable": "lobe i at texels (2*(i % 128), i / 128) and the next: (family, p0, p1, p2), "
    "(nx, ny, nz, twist)",
    "residual": "layer c*(1+K)+k, texel (view, light): k = 0 mean residual, k > 0 LPCA basis k",
    "lpca": "layer k / 4, texel (x, y): channel k % 4 holds LPCA coefficient k",
    **RELIEF_LAYOUTS,
}
# With a pyramid (manifest.levels), the same per level (docs/format.md).
PYRAMID_LAYOUTS = {
    "texels": "atlas of the levels (manifest levels x, y): r level-local cluster id, g lobe count",
    "lobes": "atlas of the levels, layer j: rgb lobe j's RGB weight as half bits, a its global "
    "index in the table",
    "lobeTable": "the levels' lobes, level 0's first; lobe i at texels (2*(i % 128), i / 128) "
    "and the next: (family, p0, p1, p2), (nx, ny, nz, twist)",
    "residual": "layer residualLayer+c*(1+K)+k of each level, texel (view, light): k = 0 mean "
    "residual, k > 0 LPCA basis k",
    "lpca": "atlas of the levels, layer k / 4: channel k % 4 holds LPCA coefficient k",
    **RELIEF_LAYOUTS,
}


def relief_textures(relief):
    """{role: (array, layered)} of a Relief (spmm.core.relief): the height as one half channel,
    and with shadowing the 8 horizon angles as two RGBA half layers (sectors 0–3, 4–7)."""
    if relief is None:
        return {}
    out = {"height": (relief.height.astype(np.float16)[..., None], False)}
    if relief.horizon is not None:
        h, w, _ = relief.horizon.shape
        layers = relief.horizon.astype(np.float16).reshape(h, w, 2, 4).transpose(2, 0, 1, 3)
        out["horizon"] = (np.ascontiguousarray(layers), True)
    return out


def relief_manifest(relief, steps, refinements, method="rectified"):
    """The manifest's relief field (docs/format.md): heightMax of the heights as packed, and
    the method (docs/parallax.md): "rectified" (the SPMM was fitted to the rectified BTF) or
    "reprojection" (fitted to the BTF as measured; no horizon)."""
    if method not in ("rectified", "reprojection"):
        raise SPMMError(f"relief method {method!r}: expected rectified or reprojection")
    if method == "reprojection" and relief.horizon is not None:
        raise SPMMError("relief method reprojection has no shadowing: the relief has a horizon map")
    return {
        "heightMax": float(relief.height.astype(np.float16).max()),
        "shadowing": relief.horizon is not None,
        "softness": float(relief.softness),
        "steps": int(steps),
        "refinements": int(refinements),
        "method": method,
    }


def _textures(packed):
    """{role: (array, layered)} of what ships."""
    out = {
        "texels": (packed.texels, False),
        "lobes": (packed.lobes, True),
        "lobeTable": (packed.lobe_table, False),
    }
    if packed.residual is not None:
        out["residual"] = (packed.residual, True)
    if packed.lpca is not None:
        out["lpca"] = (packed.lpca, True)
    return out


def _format_name(array):
    kind = {np.dtype(np.uint8): "8ui", np.dtype(np.uint16): "16ui", np.dtype(np.float16): "16f"}
    return ("r", "rg", "rgb", "rgba")[array.shape[-1] - 1] + kind[array.dtype]


def _fit_levels(report, packed, model):
    """Report figures of the fit level that matches the tier, when the report has them."""
    k = packed.lpca_components
    level = {"none": "lobes", "mean": "mean", "lpca": f"lpca{k}"}[packed.residual_mode]
    entry = report.get("levels", {}).get(level) if isinstance(report, dict) else None
    if entry is None or level not in level_names(model):
        return {}
    out = {"level": level}
    for src, dst in (("measured", "measured"), ("held_out", "heldOut")):
        if src in entry:
            psnr = entry[src]["psnr_db"]  # infinite for an exact fit: JSON writes it as null
            psnr = None if isinstance(psnr, float) and not math.isfinite(psnr) else psnr
            out[dst] = {"rmse": entry[src]["rmse"], "psnrDb": psnr}
    return out


def _tier_level(residual_mode, k):
    """The fit report's reconstruction level that a packed level ships."""
    if residual_mode == "none":
        return "lobes"
    return f"lpca{k}" if residual_mode == "lpca" and k else "mean"


def _manifest_levels(report, packed):
    """manifest.levels: each level's rectangle, schedule and residual layer, with the PSNR of
    what it ships against its filtered BTF at the measured pairs (the fit report's pyramid;
    null when exact or not reported)."""
    pyramid = report.get("pyramid") if isinstance(report, dict) else None
    out = []
    for level in packed.pyramid:
        entry = {
            "level": level.level,
            "x": level.x,
            "y": level.y,
            "width": level.width,
            "height": level.height,
            "clusters": level.clusters,
            "maxLobes": level.max_lobes,
            "lpcaComponents": level.lpca_components,
            "residualLayer": level.residual_layer,
        }
        figures = None
        if isinstance(pyramid, list) and level.level < len(pyramid):
            name = _tier_level(packed.residual_mode, level.lpca_components)
            figures = pyramid[level.level].get("levels", {}).get(name, {}).get("measured")
        if figures is not None:
            psnr = figures["psnr_db"]
            entry["psnrDb"] = None if isinstance(psnr, float) and not math.isfinite(psnr) else psnr
        out.append(entry)
    return out


def pack_error(model, packed, seed=0):
    """RMSE and PSNR of the packed material against the full-precision model's full
    reconstruction (all lobes, mean, all LPCA terms), at the measured pairs of up to
    ERROR_SAMPLE texels: what the tier and the half precision cost together."""
    h, w = model.size
    rng = np.random.default_rng(seed)
    texels = np.sort(rng.choice(h * w, min(ERROR_SAMPLE, h * w), replace=False))
    table = lobe_table(model).reshape(len(model.lobe_family), -1)
    full = lobe_sum(model, texels, table)
    cluster = model.cluster.ravel()[texels]
    n_pairs = table.shape[1]
    full += model.residual_mean.reshape(model.cluster_count, n_pairs, 3)[cluster]
    basis = model.lpca_basis.reshape(model.cluster_count, model.lpca_components, n_pairs, 3)
    coeff = model.lpca_coeff.reshape(h * w, -1)[texels]
    for k in range(model.lpca_components):
        full += coeff[:, k, None, None] * basis[cluster, k]
    got = measured_values(packed, model.light_dirs, model.view_dirs, texels)
    rmse = float(np.sqrt(np.mean((np.maximum(got, 0) - np.maximum(full, 0)) ** 2)))
    peak = float(np.maximum(full, 0).max())
    psnr = None if rmse == 0 or peak == 0 else float(20 * np.log10(peak / rmse))
    return {"rmse": rmse, "psnrDb": psnr, "texels": len(texels)}


def _preview(data, path):
    """8-bit sRGB PNG of the material under head-on light and view, through OpenImageIO."""
    import OpenImageIO as oiio

    from spmm.io.images import linear_to_srgb, write_encoded

    h, w = data.material.size
    v, u = np.mgrid[0:h, 0:w]
    uv = np.stack([(u + 0.5) / w, (v + 0.5) / h], axis=-1).reshape(-1, 2)
    z = np.broadcast_to([0.0, 0.0, 1.0], (h * w, 3))
    linear = np.clip(evaluate_spmm(data, uv, z, z).reshape(h, w, 3) * np.pi, 0.0, 1.0)
    pixels = np.round(linear_to_srgb(linear) * 255).astype(np.uint8)
    write_encoded(path, oiio.ImageSpec(w, h, 3, "uint8"), pixels)


def pack(
    model,
    report,
    out_dir,
    name,
    physical_size_mm,
    quality="full",
    container="ktx2",
    zstd=False,
    clamp_half=False,
    levels=(),
    relief=None,
    relief_method="rectified",
):
    """Write the packed material folder; returns the manifest dict; relief_method: the
    relief's method (relief_manifest). levels: the coarser levels
    of the model's prefiltered pyramid (spmm.io.archives.load_spmm_levels), packed into the
    atlases beside it (docs/format.md); none gives the one-level layout. relief: the model's
    Relief (spmm.io.archives.load_relief), packed as the height and horizon textures."""
    from spmm.core.relief import DEFAULT_REFINEMENTS, DEFAULT_STEPS

    if container not in ("ktx2", "png"):
        raise SPMMError(f"--container: {container!r}; expected ktx2 or png")
    if zstd and container != "ktx2":
        raise SPMMError("--zstd: supercompression applies to the ktx2 container only")
    packed, half_report = pack_pyramid([model, *levels], quality, clamp_half)
    layouts = PYRAMID_LAYOUTS if len(packed.pyramid) > 1 else LAYOUTS
    same_sets = np.array_equal(model.light_dirs, model.view_dirs)
    light_file = "directions.json" if same_sets else "directions-light.json"
    view_file = "directions.json" if same_sets else "directions-view.json"
    documents = {light_file: directions_document("light", model.light_dirs)}
    documents[view_file] = documents.get(view_file) or directions_document("view", model.view_dirs)

    out_dir = Path(out_dir)
    with atomic_directory(out_dir) as tmp:
        textures = {}
        for role, (array, layered) in {**_textures(packed), **relief_textures(relief)}.items():
            extension = "ktx2" if container == "ktx2" else "png"
            file = f"{FILE_STEMS[role]}.{extension}"
            if container == "ktx2":
                (tmp / file).write_bytes(
                    encode_ktx2(array, layers=layered, zstd_level=19 if zstd else None)
                )
            else:
                write_png16(tmp / file, array, layers=layered)
            textures[role] = {
                "file": file,
                "container": "ktx2" if container == "ktx2" else "png16",
                "format": _format_name(array),
                "width": int(array.shape[-2]),
                "height": int(array.shape[-3]),
                "layers": int(array.shape[0]) if layered else 0,
                "supercompression": "zstd" if zstd else "none",
                "layout": layouts[role],
            }
        for file, doc in documents.items():
            (tmp / file).write_text(
                json.dumps(doc, separators=(",", ":"), allow_nan=False) + "\n", "utf-8"
            )
        # The preview is rendered from exactly what ships: half values and the written triangles.
        _, light_tri = parse_directions((tmp / light_file).read_bytes(), light_file)
        _, view_tri = parse_directions((tmp / view_file).read_bytes(), view_file)
        _preview(EvaluationData(packed, light_tri, view_tri), tmp / PREVIEW_FILE)
        files = []
        for path in sorted(tmp.iterdir()):
            payload = path.read_bytes()
            files.append(
                {
                    "path": path.name,
                    "bytes": len(payload),
                    "sha256": hashlib.sha256(payload).hexdigest(),
                }
            )
        h, w = model.size
        counts = half_report.counts()
        manifest = {
            "format": "spmm-material",
            "version": MANIFEST_VERSION,
            "name": name,
            "physicalSize": {"widthMm": physical_size_mm[0], "heightMm": physical_size_mm[1]},
            "texels": {"width": w, "height": h},
            "clusters": packed.clusters,
            "model": {
                "families": list(packed.families),
                "maxLobes": packed.max_lobes,
                "lobeTableSize": packed.lobe_count,
                "residual": packed.residual_mode,
                "lpcaComponents": packed.lpca_components,
            },
            "quality": quality,
            "directions": {"light": light_file, "view": view_file},
            "textures": textures,
            "files": files,
            "fit": {
                **_fit_levels(report, packed, model),
                "packError": pack_error(model, packed),
                "half": {**counts, "details": half_report.lines()},
            },
            "generator": {"tool": f"spmm-tools {__version__}", "source": report.get("source", {})},
            "levels": _manifest_levels(report, packed),
        }
        if relief is not None:
            manifest["relief"] = relief_manifest(
                relief, DEFAULT_STEPS, DEFAULT_REFINEMENTS, relief_method
            )
        validate(manifest, "manifest", f"{out_dir / 'manifest.json'} (about to be written)")
        (tmp / "manifest.json").write_text(
            json.dumps(manifest, indent=2, allow_nan=False) + "\n", "utf-8"
        )
    return manifest
