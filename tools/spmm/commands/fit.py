"""`spmm fit INPUT MODEL`: fit an SPMM and write it with its fit report."""

import sys
from pathlib import Path

from spmm.errors import SPMMError


def add_parser(sub):
    from spmm.core.spmm_model import FAMILY_NAMES

    p = sub.add_parser(
        "fit",
        help="fit an SPMM to a BTF and write the model and a fit report",
        description="Fit a Sparse Parametric Mixture Model: multilevel k-means, BLasso lobe "
        "selection on representative texels, continuous refinement, NNLS for every texel, a "
        "mean residual and LPCA per cluster. Writes MODEL (full precision) and a report "
        "folder (MODEL without .npz + .report/: report.json and PNG plots) with RMSE and PSNR "
        "at measured and held-out directions for each quality level. By default also the "
        "prefiltered pyramid (issue 13, docs/fit.md): level k is the BTF box-filtered 2^k × 2^k "
        "in space, fitted with clusters C >> 2k, at most M − k lobes and K >> k LPCA "
        "components, each reported against its own filtered BTF (report.json: pyramid); "
        "--levels 1 fits level 0 alone. With --memory SIZE the fit streams texel chunks from "
        "the input (a factorised .btf is decoded chunk by chunk, never expanded) and stays "
        "within SIZE (issue 18, docs/fit.md).",
    )
    p.add_argument("input", help="BTF: .npz, .btf, .zip or a folder of images")
    p.add_argument("out", help="output model .npz (full precision)")
    p.add_argument("--clusters", type=int, default=32, help="k-means clusters (default 32)")
    p.add_argument("--max-lobes", type=int, default=4, help="lobes per texel at most (default 4)")
    p.add_argument("--lpca", type=int, default=4, help="LPCA components per cluster (default 4)")
    p.add_argument(
        "--families",
        default=",".join(FAMILY_NAMES),
        help="comma-separated lobe families (default: all seven)",
    )
    p.add_argument(
        "--representatives",
        type=int,
        default=4,
        help="texels per cluster that get the full lobe search (default 4)",
    )
    p.add_argument(
        "--holdout",
        type=float,
        default=0.1,
        help="fraction of light and view directions held out for the report (0.1)",
    )
    p.add_argument(
        "--levels",
        type=int,
        help="pyramid levels to fit, level 0 included (default: all that the size allows, "
        "while width and height stay divisible by 2^(levels − 1); with --memory 1); 1: no "
        "pyramid",
    )
    p.add_argument(
        "--memory",
        help="bound the fit's peak memory by SIZE (e.g. 8G, 512M): texel chunks are streamed "
        "from the input, k-means runs on a 20000-texel sample with every texel assigned to its "
        "nearest centre, and each cluster's LPCA is a randomised SVD streamed over chunks. "
        "A .btf input stays factorised; other inputs are read whole and count against SIZE. "
        "Fits level 0 only and --parallax off (refused otherwise: neither streams yet); a "
        "SIZE below what the fit needs is refused with the minimum",
    )
    p.add_argument(
        "--parallax",
        choices=("auto", "on", "off"),
        default=None,
        help="estimate a height field from the views, fit the rectified BTF and march the view "
        "ray at render time (issue 14, docs/parallax.md): auto keeps it when it beats the flat "
        "table at the held-out pairs by 0.25 dB (default; off with --memory), on keeps it "
        "whenever the views register, off fits the BTF as it is",
    )
    p.add_argument(
        "--shadowing",
        choices=("auto", "on", "off"),
        default="auto",
        help="with parallax, divide the horizon map's smooth light visibility out of the fit "
        "and multiply it back at render time: auto (default) keeps it when it gains 0.25 dB "
        "at the held-out pairs over parallax alone",
    )
    p.add_argument(
        "--relief-method",
        choices=("auto", "rectified", "reprojection"),
        default="auto",
        help="how a kept relief is modelled (docs/parallax.md): reprojection fits the BTF as "
        "measured and reads each view vertex where the surface point appears in its images; "
        "rectified fits the rectified BTF (and allows --shadowing); auto (default) takes the "
        "better at the held-out pairs",
    )
    p.add_argument("--no-refine", action="store_true", help="skip the continuous refinement")
    p.add_argument("--report", help="report folder (default: next to OUT)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument(
        "--workers",
        type=int,
        default=1,
        help="processes for the per-cluster stages (lobes, residual and LPCA; issue 18, "
        "docs/fit.md): the same result for every count (default 1)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument(
        "--force",
        action="store_true",
        help="replace an existing OUT or report folder (atomically: the old ones go once the "
        "new ones are in place)",
    )
    p.set_defaults(run=run)


def _report_folder(args):
    if args.report:
        return Path(args.report)
    out = Path(args.out)
    return out.with_name(out.name.removesuffix(".npz") + ".report")


def fit_options(args):
    """The FitOptions of the command line's arguments."""
    from spmm.core.fit_spmm import FitOptions

    families = tuple(f.strip() for f in args.families.split(",") if f.strip())
    return FitOptions(
        clusters=args.clusters,
        max_lobes=args.max_lobes,
        families=families,
        lpca=args.lpca,
        representatives=max(1, args.representatives),
        holdout=args.holdout,
        seed=args.seed,
        refine=not args.no_refine,
        progress=not args.quiet,
        workers=args.workers,
    )


def run(args):
    from spmm.core.parallel import worker_count_error
    from spmm.io.btf_files import read_btf
    from spmm.io.output_policy import check_outputs

    if args.seed < 0:
        raise SPMMError(f"--seed: {args.seed} must be 0 or more (numpy's generators need it)")
    if worker_count_error(args.workers):
        raise SPMMError(worker_count_error(args.workers))
    folder = _report_folder(args)
    if args.memory is not None:
        from spmm.commands.fit_memory import run_streamed

        return run_streamed(args, folder)
    if args.parallax is None:
        args.parallax = "auto"
    check_outputs([args.out, folder], inputs=[args.input], force=args.force)
    btf = read_btf(args.input, progress=not args.quiet)
    from spmm.core.pyramid import check_levels, fit_pyramid, pyramid_report
    from spmm.io.archives import save_spmm_model
    from spmm.io.atomic import atomic_outputs
    from spmm.io.report_files import level_line, summary_lines, write_report

    if args.clusters < 1:
        raise SPMMError(f"--clusters: {args.clusters} must be at least 1")
    check_levels(args.levels, btf.size)  # before any work
    options = fit_options(args)

    def on_level(fitted):
        if not args.quiet:  # a line a level, beside the fitter's progress bars (stderr)
            print(level_line(pyramid_report([fitted])[0]), file=sys.stderr, flush=True)

    from spmm.core.relief_choice import choose_relief

    relief, fit_btf, decision = choose_relief(
        btf,
        options.holdout,
        options.seed,
        args.parallax,
        args.shadowing,
        method=args.relief_method,
    )
    if not args.quiet:
        print(f"relief: {decision['reason']}", file=sys.stderr, flush=True)
    try:
        fitted = fit_pyramid(fit_btf, options, args.levels, on_level=on_level)
    except SPMMError as error:  # the fitter's checks say "input:"; name the file instead
        text = str(error)
        if text.startswith("input: "):
            raise SPMMError(f"{args.input}: {text.removeprefix('input: ')}") from None
        raise
    report, texel_error, pair_error = fitted[0].report
    report["pyramid"] = pyramid_report(fitted)
    report["timings_s"]["pyramid_total"] = sum(f.seconds for f in fitted)
    report["source"] = btf.meta
    report["relief"] = decision
    from spmm.core.novel_report import novel_report

    report["novel"] = novel_report(btf, fitted[0].model, relief, options.seed)
    if relief is not None:
        from spmm.core.observed_scores import observed_scores

        report["relief"]["observed"] = observed_scores(btf, fitted[0].model, relief, options)
    with atomic_outputs():  # the model and its report appear together or not at all
        save_spmm_model(
            args.out, fitted[0].model, report, [f.model for f in fitted[1:]], relief=relief
        )
        write_report(folder, report, texel_error, pair_error)
    seconds = report["timings_s"]["pyramid_total"]
    print(f"wrote {args.out} and {folder}/ in {seconds:.1f} s ({len(fitted)} pyramid levels)")
    print("\n".join(summary_lines(report)))
