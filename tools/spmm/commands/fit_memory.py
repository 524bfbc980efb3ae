"""`spmm fit INPUT MODEL --memory SIZE`: the fit over a texel source within SIZE (issue 18, part 3;
spmm.core.fit_streamed, docs/fit.md)."""

import time
from pathlib import Path

from spmm.errors import SPMMError

# Options the streamed fit cannot honour yet, with why (docs/fit.md): each is refused by name.
NOT_STREAMED = {
    "--levels": "pyramid levels above 0 box-filter the whole BTF (not yet streamed from the "
    "source); use --levels 1",
    "--parallax": "the relief estimate and the rectified BTF need every view of every texel at "
    "once (not yet streamed); use --parallax off",
}


def memory_bytes(text):
    from spmm.io.memory_budget import parse_size

    try:
        return parse_size(text)
    except ValueError as error:
        raise SPMMError(f"--memory: {error}") from None


def peak_rss():
    """{"peak_rss": bytes, "peak_rss_workers": bytes} so far: this process's maximum resident set
    and the largest of its finished workers' (getrusage; Linux counts kilobytes)."""
    import resource

    return {
        "peak_rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
        "peak_rss_workers": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024,
    }


def refused_options(args):
    """Refuse what the streamed path cannot do, naming the option and why."""
    if args.levels is not None and args.levels != 1:
        raise SPMMError(f"--levels {args.levels} with --memory: {NOT_STREAMED['--levels']}")
    if args.parallax not in (None, "off"):
        raise SPMMError(f"--parallax {args.parallax} with --memory: {NOT_STREAMED['--parallax']}")


def open_source(path, quiet):
    """The texel source of an input: a factorised .btf stays factorised, a .npy is memory mapped,
    anything else is read whole (and counts against the budget)."""
    from spmm.core.texel_source import ArrayTexels

    path = Path(path)
    if not path.exists():
        raise SPMMError(f"{path}: no such file or folder")
    suffix = path.suffix.lower()
    if suffix == ".btf":
        from spmm.io.factorised_texels import FactorisedTexels

        return FactorisedTexels(path), None
    from spmm.io.btf_files import read_btf

    btf = read_btf(path, progress=not quiet)
    return ArrayTexels(btf), btf


def run_streamed(args, folder):
    import sys

    from spmm.commands.fit import fit_options
    from spmm.core.fit_report import fit_report
    from spmm.core.fit_streamed import fit_spmm_streamed
    from spmm.core.pyramid import FittedLevel, pyramid_report
    from spmm.core.texel_source import SourceBTF
    from spmm.io.archives import save_spmm_model
    from spmm.io.atomic import atomic_outputs
    from spmm.io.output_policy import check_outputs
    from spmm.io.report_files import summary_lines, write_report

    memory = memory_bytes(args.memory)
    refused_options(args)
    if args.clusters < 1:
        raise SPMMError(f"--clusters: {args.clusters} must be at least 1")
    check_outputs([args.out, folder], inputs=[args.input], force=args.force)
    source, btf = open_source(args.input, args.quiet)
    options = fit_options(args)
    start = time.perf_counter()
    try:
        model, context = fit_spmm_streamed(source, options, memory)
    except SPMMError as error:  # the fitter's checks say "input:"; name the file instead
        text = str(error)
        if text.startswith("input: "):
            raise SPMMError(f"{args.input}: {text.removeprefix('input: ')}") from None
        raise
    seconds = time.perf_counter() - start
    report_start = time.perf_counter()
    view = SourceBTF(source)
    report = fit_report(view, model, context, options)
    fitted = FittedLevel(0, view, model, context, options, report, seconds)
    report, texel_error, pair_error = report
    report["timings_s"]["report"] = time.perf_counter() - report_start
    report["pyramid"] = pyramid_report([fitted])
    report["timings_s"]["pyramid_total"] = seconds
    report["source"] = source.meta
    report["relief"] = {"parallax": False, "shadowing": False, "reason": "--memory"}
    report["memory"] = {**context["memory"], **peak_rss()}
    if btf is not None:
        from spmm.core.novel_report import novel_report

        report["novel"] = novel_report(btf, model, None, options.seed)
    else:
        report["novel"] = {"skipped": "--memory with a factorised .btf: no exact values"}
    if not args.quiet:
        print(
            f"fit in {seconds:.1f} s, chunks of {context['memory']['chunk_texels']} texels",
            file=sys.stderr,
            flush=True,
        )
    with atomic_outputs():  # the model and its report appear together or not at all
        save_spmm_model(args.out, model, report, [], relief=None)
        write_report(folder, report, texel_error, pair_error)
    print(f"wrote {args.out} and {folder}/ in {seconds:.1f} s (1 pyramid level, --memory)")
    print("\n".join(summary_lines(report)))
