"""`spmm demo`: rebuild the viewer's built-in demo materials (synth → fit → pack), byte for byte.

Every demo material is fitted by the real fitter from the project's own synthetic BTFs: the
analytic tiny-weave at 16 × 16 texels, and the four procedural presets at 32 × 32 with 8 clusters
and 2 LPCA components, each with its prefiltered pyramid (fit's default, issue 13), so that the
five rebuild in a few minutes and ship in about 6.3 MB, well under the 30 MB the viewer's demo
may download.
"""

import tempfile
from pathlib import Path

from spmm.errors import SPMMError

# The demo stays flat (no relief, issue 14) until its goldens are remade with relief.
FLAT = ("--parallax", "off")
# name → (synth material, texels per side, fit options, physical size in mm)
DEMO_MATERIALS = {
    "demo-weave": ("tiny-weave", 16, ["--clusters", "4", "--lpca", "2", "--max-lobes", "3"], 8),
    "wool-knit": ("wool-knit", 32, ["--clusters", "8", "--lpca", "2", "--max-lobes", "3"], 16),
    "corduroy": ("corduroy", 32, ["--clusters", "8", "--lpca", "2", "--max-lobes", "3"], 16),
    "leather": ("leather", 32, ["--clusters", "8", "--lpca", "2", "--max-lobes", "3"], 24),
    "denim": ("denim", 32, ["--clusters", "8", "--lpca", "2", "--max-lobes", "3"], 12),
}


def add_parser(sub):
    p = sub.add_parser(
        "demo",
        help="regenerate the viewer's built-in demo materials",
        description="Regenerate the viewer's demo materials under OUT (default public/"
        f"materials): {', '.join(DEMO_MATERIALS)}. Each is synthesised, fitted (with its "
        "prefiltered pyramid, docs/fit.md) and packed "
        "with fixed seeds, so the output is the same byte for byte.",
    )
    p.add_argument(
        "out",
        nargs="?",
        default="public/materials",
        help="folder that receives one folder per material (default public/materials)",
    )
    p.add_argument(
        "--only",
        nargs="+",
        choices=tuple(DEMO_MATERIALS),
        help="regenerate only these materials",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="replace material folders that exist (each atomically)",
    )
    p.set_defaults(run=run)


def run(args):
    from spmm.cli import main
    from spmm.io.output_policy import check_outputs

    names = list(dict.fromkeys(args.only or DEMO_MATERIALS))  # each once, in order
    check_outputs([Path(args.out, name) for name in names], force=args.force)
    for name in names:
        material, size, fit_options, size_mm = DEMO_MATERIALS[name]
        with tempfile.TemporaryDirectory() as tmp:
            btf, model = Path(tmp, "btf.npz"), Path(tmp, "model.npz")
            steps = [
                ["synth", material, str(btf), "--size", str(size), "--seed", "0", "--quiet"],
                ["fit", str(btf), str(model), *fit_options, *FLAT, "--seed", "0", "--quiet"],
                [
                    "pack",
                    str(model),
                    str(Path(args.out, name)),
                    "--name",
                    name,
                    "--size-mm",
                    str(size_mm),
                    str(size_mm),
                    *(["--force"] if args.force else []),
                ],
            ]
            for step in steps:
                if main(step):
                    raise SPMMError(f"demo {name}: `spmm {step[0]}` failed (see above)")
