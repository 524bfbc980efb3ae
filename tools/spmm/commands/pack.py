"""`spmm pack MODEL OUT`: the GPU format of an SPMM: atlases, direction sets, manifest."""

import math
from pathlib import Path

from spmm.errors import SPMMError


def add_parser(sub):
    from spmm.core.packed_layout import TIERS

    p = sub.add_parser(
        "pack",
        help="pack a fitted SPMM into half-float atlases (KTX2 or 16-bit PNG) and a manifest",
        description="Pack a model from `spmm fit` into the viewer's files (docs/format.md): "
        "texel, lobe, lobe-table, residual and LPCA textures in half precision (indices in 2 "
        "bytes, cluster ids in 1), the direction sets with their triangle lookup, a preview "
        "and a manifest. The folder is written atomically. A model with a prefiltered pyramid "
        "(`spmm fit --levels`) packs every level into the texel, lobe and LPCA atlases "
        "(docs/format.md); the tier applies to every level, and `spmm info OUT` lists them. "
        "Quality tiers: full (all lobes, mean residual, all LPCA components), high (LPCA ≤ 2), "
        "medium (mean residual only), low (≤ 2 lobes per texel, no residual).",
    )
    p.add_argument("model", help="model archive from `spmm fit` (.npz)")
    p.add_argument("out", help="output folder (written atomically)")
    p.add_argument("--quality", default="full", choices=tuple(TIERS), help="tier (default full)")
    p.add_argument(
        "--container", default="ktx2", choices=("ktx2", "png"), help="texture files (ktx2)"
    )
    p.add_argument("--zstd", action="store_true", help="zstd-supercompress the KTX2 files")
    p.add_argument(
        "--clamp-half",
        action="store_true",
        help="clamp values beyond the half range (±65504) instead of refusing them",
    )
    p.add_argument("--name", help="material name (default: the folder's name)")
    p.add_argument(
        "--size-mm",
        type=float,
        nargs=2,
        metavar=("W", "H"),
        help="physical size of the sample in millimetres",
    )
    p.add_argument(
        "--mm-per-texel",
        type=float,
        default=0.5,
        help="used when --size-mm is not given (default 0.5)",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="replace an existing OUT (atomically: the old one goes once the new one is in place)",
    )
    p.set_defaults(run=run)


def _check_sizes(args):
    """--size-mm and --mm-per-texel must be finite and positive: the manifest is JSON, which has
    no NaN or infinity, and a sample has a size."""
    for option, values in (("--size-mm", args.size_mm), ("--mm-per-texel", [args.mm_per_texel])):
        if values is not None and not all(math.isfinite(v) and v > 0 for v in values):
            shown = " ".join(f"{v:g}" for v in values)
            raise SPMMError(f"{option}: {shown} must be finite and positive (millimetres)")


def _check_report(report, where, path="report"):
    """Refuse a NaN anywhere in the model's report, and an infinity anywhere but a PSNR (an
    exact fit's): report figures are copied into the JSON manifest."""
    items = report.items() if isinstance(report, dict) else enumerate(report)
    for key, value in items:
        field = f"{path}/{key}"
        if isinstance(value, dict | list):
            _check_report(value, where, field)
        elif isinstance(value, float) and not math.isfinite(value):
            if math.isnan(value) or key != "psnr_db":
                raise SPMMError(f"{where}: field {field} is {value}; expected a finite number")
    if path != "report":
        return
    levels = report.get("levels", {})
    if not isinstance(levels, dict):
        raise SPMMError(f"{where}: field report/levels is not an object")
    for level, entry in levels.items():
        for src in ("measured", "held_out") if isinstance(entry, dict) else ():
            figures = entry.get(src, {})
            numbers = isinstance(figures, dict) and all(
                isinstance(figures.get(k), int | float) and not isinstance(figures.get(k), bool)
                for k in ("rmse", "psnr_db")
            )
            if src in entry and not numbers:
                raise SPMMError(
                    f"{where}: field report/levels/{level}/{src} must hold numbers rmse and psnr_db"
                )
        if not isinstance(entry, dict):
            raise SPMMError(f"{where}: field report/levels/{level} is not an object")


def run(args):
    from spmm.io.archives import load_relief, load_spmm_levels
    from spmm.io.output_policy import check_outputs
    from spmm.io.packed_writer import pack

    _check_sizes(args)
    check_outputs([args.out], inputs=[args.model], force=args.force)
    models, report = load_spmm_levels(args.model)
    model = models[0]
    _check_report(report, args.model)
    h, w = model.size
    size_mm = args.size_mm or (w * args.mm_per_texel, h * args.mm_per_texel)
    name = args.name or Path(args.out).name
    relief = load_relief(args.model)
    manifest = pack(
        model,
        report,
        args.out,
        name,
        size_mm,
        quality=args.quality,
        container=args.container,
        zstd=args.zstd,
        clamp_half=args.clamp_half,
        levels=models[1:],
        relief=relief,
        relief_method=relief.method if relief is not None else "rectified",
    )
    total = sum(f["bytes"] for f in manifest["files"] if f["path"] != "preview.png")
    error = manifest["fit"]["packError"]
    psnr = "exact" if error["psnrDb"] is None else f"{error['psnrDb']:.1f} dB"
    print(
        f"wrote {args.out}/: {args.quality} tier, {len(manifest['files'])} files, {total} bytes "
        f"fetched by the viewer; against the full model {psnr} (RMSE {error['rmse']:.2e})"
    )
    for level in manifest["levels"][1:]:
        psnr = level.get("psnrDb")
        shown = "exact" if psnr is None else f"{psnr:.1f} dB"
        shown = shown if "psnrDb" in level else "no fit figures"
        print(
            f"  level {level['level']}: {level['width']}×{level['height']} at "
            f"({level['x']}, {level['y']}), {level['clusters']} clusters, ≤ {level['maxLobes']} "
            f"lobes, {level['lpcaComponents']} LPCA, {shown} against its filtered BTF"
        )
    for line in manifest["fit"]["half"]["details"]:
        print(f"  half precision: {line}")
