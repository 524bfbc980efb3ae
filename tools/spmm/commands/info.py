"""`spmm info INPUT`: what a BTF holds, and a contact sheet of a few of its images; or the
levels of a packed material or a fitted model (its prefiltered pyramid, issue 13)."""

import json

import numpy as np

from spmm.errors import SPMMError


def add_parser(sub):
    p = sub.add_parser(
        "info",
        help="describe a BTF (sizes, directions, value range) and draw a contact sheet, or "
        "list the pyramid levels of a packed material or a model",
        description="Read a BTF in any supported layout and print its texel size, direction "
        "sets, value range and metadata; with --thumbnail, write a PNG contact sheet of a few "
        "(light, view) images (rows: view θ 0/45/75°, columns: light θ 0/30/60/75°), so "
        "shadows and parallax show. Given a packed material (a folder from `spmm pack`) or a "
        "model (.npz from `spmm fit`), print each level of its prefiltered pyramid instead: "
        "size, position in the texel atlas, clusters, lobes, LPCA components and PSNR against "
        "its box-filtered BTF (docs/format.md, docs/fit.md).",
    )
    p.add_argument(
        "input",
        help=".npz, .btf, .zip or a folder of images (a BTF); a packed material folder; or a "
        "model .npz",
    )
    p.add_argument("--thumbnail", help="write a contact sheet PNG here")
    p.add_argument("--json", action="store_true", help="print the description as JSON")
    p.add_argument("--gamma", default="srgb", help="8/16-bit images: srgb (default) or a number")
    p.add_argument("--storage", default="auto", choices=("auto", "float32", "float16"))
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument(
        "--force",
        action="store_true",
        help="replace an existing --thumbnail file (atomically)",
    )
    p.set_defaults(run=run)


def _dir_summary(dirs):
    theta = np.degrees(np.arccos(np.clip(np.asarray(dirs)[:, 2], -1, 1)))
    rings = sorted({round(float(t), 2) for t in theta})
    return {"count": len(dirs), "theta_max_deg": float(theta.max()), "rings_deg": rings}


def describe(btf):
    """A JSON-ready description of a BTF."""
    a = btf.abrdf
    chunk_max, chunk_min, total = -np.inf, np.inf, 0.0
    for v in range(a.shape[3]):  # one view at a time: bounded memory for large sets
        block = np.asarray(a[:, :, :, v], np.float32)
        chunk_max = max(chunk_max, float(block.max()))
        chunk_min = min(chunk_min, float(block.min()))
        total += float(block.sum(dtype=np.float64))
    h, w = a.shape[:2]
    meta = {k: v for k, v in btf.meta.items() if not k.endswith("angles_deg")}
    return {
        "texels": {"width": w, "height": h},
        "lights": _dir_summary(btf.light_dirs),
        "views": _dir_summary(btf.view_dirs),
        "values": {
            "min": chunk_min,
            "max": chunk_max,
            "mean": total / a.size,
            "count": a.size,
            "storage": str(a.dtype),
            "bytes": int(a.nbytes),
        },
        "meta": meta,
    }


SHEET_LIGHTS = ((0, 0), (30, 0), (60, 0), (75, 0))  # (θ, φ) degrees: light from +u, rising
SHEET_VIEWS = ((0, 0), (45, 180), (75, 180))  # views from the opposite side: parallax shows
SHEET_GAP = 2  # pixels between cells


def _nearest(dirs, targets):
    from spmm.core.directions import spherical_to_cartesian

    t = spherical_to_cartesian(*np.array(targets, np.float64).T)
    return [int(np.argmax(np.asarray(dirs) @ d)) for d in t]


def contact_sheet(btf):
    """Linear RGB contact sheet: rows are views (θ_v 0, 45, 75° from −u), columns lights
    (θ_i 0, 30, 60, 75° from +u), the nearest measured directions; image rows top down."""
    ls, vs = _nearest(btf.light_dirs, SHEET_LIGHTS), _nearest(btf.view_dirs, SHEET_VIEWS)
    h, w = btf.abrdf.shape[:2]
    scale = max(1, 128 // max(h, w))  # small materials are enlarged (nearest) to be seen
    ch, cw = h * scale + SHEET_GAP, w * scale + SHEET_GAP
    sheet = np.full((len(vs) * ch - SHEET_GAP, len(ls) * cw - SHEET_GAP, 3), 0.02, np.float32)
    for r, v in enumerate(vs):
        for c, light in enumerate(ls):
            cell = np.asarray(btf.abrdf[::-1, :, light, v], np.float32)
            cell = cell.repeat(scale, axis=0).repeat(scale, axis=1)
            sheet[r * ch : r * ch + h * scale, c * cw : c * cw + w * scale] = cell
    return sheet


def write_contact_sheet(btf, path):
    from spmm.io.atomic import atomic_file
    from spmm.io.images import write_image

    sheet = contact_sheet(btf)
    scale = np.percentile(sheet, 99.5) or 1.0  # expose so the brightest 0.5 % clip
    with atomic_file(path) as tmp:
        write_image(tmp, sheet / scale, "png")


def run(args):
    from pathlib import Path

    from spmm.io.btf_files import read_btf
    from spmm.io.output_policy import check_outputs
    from spmm.io.pyramid_info import describe_model, describe_packed, level_lines, levels_input

    kind = levels_input(args.input)
    if kind:
        if args.thumbnail:
            what = "a packed material" if kind == "packed" else "a model"
            raise SPMMError(f"--thumbnail: {args.input} is {what}; contact sheets are of BTFs")
        describe_levels = describe_packed if kind == "packed" else describe_model
        info = describe_levels(Path(args.input))
        print(json.dumps(info, indent=2) if args.json else "\n".join(level_lines(args.input, info)))
        return

    if args.thumbnail:
        check_outputs([args.thumbnail], inputs=[args.input], force=args.force)

    gamma = args.gamma if args.gamma == "srgb" else _gamma(args.gamma)
    btf = read_btf(args.input, storage=args.storage, gamma=gamma, progress=not args.quiet)
    info = describe(btf)
    if args.thumbnail:
        write_contact_sheet(btf, args.thumbnail)
        info["thumbnail"] = args.thumbnail
    if args.json:
        print(json.dumps(info, indent=2))
        return
    t, v = info["texels"], info["values"]
    print(f"{args.input}: {t['width']}×{t['height']} texels")
    for kind in ("lights", "views"):
        d = info[kind]
        print(
            f"  {kind}: {d['count']} directions, θ up to {d['theta_max_deg']:.1f}°, rings at "
            f"{', '.join(f'{r:g}' for r in d['rings_deg'])}°"
        )
    print(
        f"  values: {v['min']:.4g} … {v['max']:.4g} (mean {v['mean']:.4g}), {v['count']} "
        f"stored as {v['storage']} ({v['bytes'] / 2**20:.1f} MiB)"
    )
    for key, value in info["meta"].items():
        print(f"  {key}: {value}")
    if args.thumbnail:
        print(f"  contact sheet: {args.thumbnail}")


def _gamma(text):
    try:
        value = float(text)
    except ValueError:
        raise SPMMError(f"--gamma: {text!r} is neither srgb nor a number") from None
    if not 0.1 <= value <= 10:
        raise SPMMError(f"--gamma: {value} is outside 0.1…10")
    return value
