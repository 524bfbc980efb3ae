"""`spmm synth PRESET OUT`: a synthetic BTF in any layout."""

import time

from spmm.errors import SPMMError

# Named here so that `spmm --help` does not import the renderer; a test checks they match
# spmm.core.procedural.PRESETS.
PROCEDURAL_PRESETS = ("wool-knit", "corduroy", "leather", "denim")
SIMPLE_PRESETS = ("tiny-weave", "spmm-model")


def add_parser(sub):
    presets = (*PROCEDURAL_PRESETS, *SIMPLE_PRESETS)
    p = sub.add_parser(
        "synth",
        help="generate a synthetic BTF",
        description="Render a synthetic BTF and write it as an ABRDF archive (.npz), a UBO2003 "
        "image set, a generic image set or a UBO2014 .btf. Procedural presets ray-march a "
        "height field (self-shadowing, parallax, anisotropic threads); tiny-weave is the "
        "analytic weave of the demo; spmm-model samples a known SPMM (--model, or a random one "
        "saved with --save-model) so that a fit can be checked against ground truth.",
    )
    p.add_argument("preset", choices=presets, help="material")
    p.add_argument("out", help="output: file (.npz, .btf, .zip) or folder")
    p.add_argument("--size", type=int, default=64, help="texels per side (default 64)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument(
        "--directions",
        default="ubo2003",
        choices=("ubo2003", "ubo2014"),
        help="light and view direction set (default ubo2003: 81 × 81)",
    )
    p.add_argument(
        "--layout",
        choices=("npz", "ubo2003", "generic", "ubo2014"),
        help="output layout (default: from OUT: .npz, .btf → ubo2014, else ubo2003)",
    )
    p.add_argument(
        "--image-format",
        default="png",
        choices=("png", "png16", "jpg", "exr", "exr-half", "hdr"),
        help="image files of the image layouts (default png, 8-bit sRGB)",
    )
    p.add_argument("--zip", action="store_true", help="image layouts: write one zip archive")
    p.add_argument(
        "--per-view-folders",
        action="store_true",
        help="ubo2003 layout: one folder per view (tvTTT_pvPPP/)",
    )
    p.add_argument(
        "--separator",
        default=" ",
        choices=(" ", "_"),
        help="ubo2003 layout: separator in names (default a space)",
    )
    p.add_argument(
        "--color-model",
        type=int,
        default=0,
        choices=(0, 11),
        help="ubo2014 layout: 0 RGB or 11 Ylog-U/Y-V/Y (default 0)",
    )
    p.add_argument(
        "--components",
        type=int,
        help="ubo2014 layout: keep K SVD components (default: exact factorisation)",
    )
    p.add_argument(
        "--scalar",
        type=int,
        default=4,
        choices=(2, 4, 8),
        help="ubo2014 layout: bytes per stored value (default 4)",
    )
    p.add_argument(
        "--storage",
        default="auto",
        choices=("auto", "float32", "float16"),
        help="in-memory precision while generating (default auto)",
    )
    p.add_argument(
        "--stream",
        default="auto",
        choices=("auto", "on", "off"),
        help="ubo2014 layout with --components K, procedural presets: render the views twice "
        "and write the factorisation streaming, never holding the BTF (issue 18; "
        "docs/fit.md). U is the K-component SVD basis of a 2048-texel sample, SxV every "
        "texel's projection onto it: an approximation of the whole matrix's truncated SVD. "
        "auto (default): where the BTF would not fit the memory budget (and was refused)",
    )
    p.add_argument("--model", help="spmm-model preset: the model .npz to sample")
    p.add_argument("--save-model", help="spmm-model preset: where to save the random model")
    p.add_argument("--clusters", type=int, default=4, help="spmm-model preset: clusters (4)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument(
        "--force",
        action="store_true",
        help="replace an existing OUT or --save-model file (atomically: the old one goes once "
        "the new one is in place)",
    )
    p.set_defaults(run=run)


def _layout(args):
    if args.layout:
        return args.layout
    name = args.out.lower()
    if name.endswith(".npz"):
        return "npz"
    if name.endswith(".btf"):
        return "ubo2014"
    return "ubo2003"


def generate(args, light_dirs, view_dirs):
    """The BTF the arguments ask for."""
    from spmm.core.btf import BTF

    if args.preset == "tiny-weave":
        from spmm.core.synthetic import tiny_weave

        return tiny_weave(args.size, light_dirs, view_dirs, seed=args.seed, storage=args.storage)
    if args.preset == "spmm-model":
        from spmm.core.model_sampling import random_spmm_model, sample_spmm
        from spmm.io.archives import load_spmm_model, save_spmm_model

        if args.model:
            model, _ = load_spmm_model(args.model)
        else:
            model = random_spmm_model(
                args.size, light_dirs, view_dirs, args.clusters, seed=args.seed
            )
            if args.save_model:
                report = {"generator": "random_spmm_model", "seed": args.seed}
                save_spmm_model(args.save_model, model, report)
        return sample_spmm(model, {"seed": args.seed}, storage=args.storage)
    from spmm.core.procedural import render_preset
    from spmm.io.progress import progress_bar
    from spmm.io.storage import allocate_abrdf

    shape = (args.size, args.size, len(light_dirs), len(view_dirs), 3)
    out = allocate_abrdf(shape, args.storage, where="--size")
    with progress_bar(shape[2] * shape[3], f"rendering {args.preset}", not args.quiet) as bar:
        abrdf, meta = render_preset(
            args.preset,
            args.size,
            light_dirs,
            view_dirs,
            seed=args.seed,
            out=out,
            progress=bar.update,
        )
    return BTF(abrdf, light_dirs, view_dirs, {**meta, "source": "synthetic"})


def _streams(args):
    """Whether the BTF is written streaming (--stream), refusing --stream on where it cannot."""
    from spmm.core.directions import named_angles
    from spmm.io.storage import check_abrdf

    if args.stream == "off":
        return False
    n = len(named_angles(args.directions))
    if args.stream == "auto":
        if not (
            _layout(args) == "ubo2014"
            and args.components is not None
            and args.preset in PROCEDURAL_PRESETS
        ):
            return False
        try:  # only where the in-memory BTF would be refused: what fitted keeps its bytes
            check_abrdf((args.size, args.size, n, n, 3), args.storage, where="--size")
        except SPMMError:
            return True
        return False
    if _layout(args) != "ubo2014":
        raise SPMMError(f"--stream on: writes a factorised .btf only, not layout {_layout(args)}")
    if args.components is None:
        raise SPMMError(
            "--stream on: needs --components K (the exact factorisation is the whole matrix)"
        )
    if args.preset not in PROCEDURAL_PRESETS:
        raise SPMMError(
            f"--stream on: renders view by view, which only the procedural presets do "
            f"({', '.join(PROCEDURAL_PRESETS)}), not {args.preset}"
        )
    return True


def _write_streamed(args, dirs):
    """The procedural preset's factorised .btf, rendered view by view (spmm.io.ubo2014_stream)."""
    from spmm.core.procedural.render import render_preset_view
    from spmm.io.ubo2014_stream import write_ubo2014_streamed

    def render_view(v):
        return render_preset_view(args.preset, args.size, dirs, dirs[v], seed=args.seed)

    write_ubo2014_streamed(
        args.out,
        render_view,
        args.size,
        dirs,
        dirs,
        {"source": "synthetic"},
        args.components,
        colour_model=args.color_model,
        scalar=args.scalar,
        seed=args.seed,
        progress=not args.quiet,
    )
    n = len(dirs)
    return (
        f"{args.size}×{args.size} texels, {n} lights × {n} views, streamed, K = {args.components}"
    )


def _check_inputs(args):
    """Refuse a bad --seed or --clusters, and a BTF beyond the memory budget, before any work."""
    from spmm.core.directions import named_angles
    from spmm.core.packed_layout import MAX_CLUSTERS
    from spmm.io.storage import check_abrdf

    if args.seed < 0:
        raise SPMMError(f"--seed: {args.seed} must be 0 or more (numpy's generators need it)")
    if args.preset == "spmm-model" and not args.model and not 1 <= args.clusters <= MAX_CLUSTERS:
        raise SPMMError(
            f"--clusters: {args.clusters} is outside 1…{MAX_CLUSTERS} (packed cluster ids are "
            "one byte)"
        )
    if _streams(args):
        return
    if not (args.preset == "spmm-model" and args.model):  # a model's size is known once read
        n = len(named_angles(args.directions))
        check_abrdf((args.size, args.size, n, n, 3), args.storage, where="--size")


def run(args):
    from spmm.core.directions import named_angles, spherical_to_cartesian
    from spmm.io.atomic import atomic_outputs
    from spmm.io.btf_files import write_btf
    from spmm.io.output_policy import check_outputs

    if not 1 <= args.size <= 4096:
        raise SPMMError(f"--size: {args.size} texels is outside 1…4096")
    if args.components is not None and args.components < 1:
        raise SPMMError(f"--components: {args.components} must be at least 1")
    _check_inputs(args)
    saves_model = args.preset == "spmm-model" and args.save_model and not args.model
    outputs = [args.out, args.save_model] if saves_model else [args.out]
    check_outputs(outputs, inputs=[args.model], force=args.force)
    angles = named_angles(args.directions)
    dirs = spherical_to_cartesian(angles[:, 0], angles[:, 1])
    start = time.perf_counter()
    if _streams(args):
        described = _write_streamed(args, dirs)
        total = time.perf_counter() - start
        print(f"wrote {args.out}: {args.preset}, {described}, layout ubo2014 ({total:.1f} s)")
        return
    with atomic_outputs():  # the BTF and --save-model's model appear together or not at all
        btf = generate(args, dirs, dirs)
        generated = time.perf_counter() - start
        layout = _layout(args)
        write_btf(
            btf,
            args.out,
            layout,
            image_format=args.image_format,
            as_zip=args.zip,
            per_view_folders=args.per_view_folders,
            separator=args.separator,
            colour_model=args.color_model,
            components=args.components,
            scalar=args.scalar,
            progress=not args.quiet,
        )
    total = time.perf_counter() - start
    print(
        f"wrote {args.out}: {args.preset}, {btf.describe()}, layout {layout} "
        f"(generated in {generated:.1f} s, {total:.1f} s in all)"
    )
