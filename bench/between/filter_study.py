"""The filter's share of the reprojected SPMM's score (issue 14): one material fitted with the
defaults at level 0, read today and with reprojection on the estimated height, each with the
nearest texel and bilinearly after shading (what the stochastic filter converges to up close),
against the exact values at bench/between's pairs. Writes filter-NAME-SIZE.json.

Usage: .venv/bin/python bench/between/filter_study.py NAME SIZE [--out bench/results/between]
"""

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import between_bench as bb
import numpy as np


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("name")
    p.add_argument("size", type=int)
    p.add_argument("--out", default=str(bb.ROOT / "bench" / "results" / "between"))
    args = p.parse_args(argv)
    from spmm.core.height_estimate import estimate_height
    from spmm.core.relief import Relief
    from spmm.core.reprojection import reprojected_values

    bb.register_builder(bb.BASKET, bb.basket_build)
    start = time.perf_counter()
    btf = bb.render_btf(args.name, args.size)
    today, _, _, seconds = bb.fit(btf, False, False)
    height = Relief(estimate_height(btf).height)
    exact_fn = bb.procedural_exact(btf.meta)
    texels = np.arange(args.size**2)
    peak = float(np.max(btf.abrdf))
    scores = {}
    for category, (wi, wo) in bb.pair_sets(btf, 14).items():
        exact = exact_fn(wi, wo)
        values = {
            "spmm_today": bb.rendered_values(today, None, texels, btf.size, wi, wo),
            "spmm_today_bilinear": bb.rendered_values(
                today, None, texels, btf.size, wi, wo, "bilinear"
            ),
            "spmm_reprojected": reprojected_values(today, height, texels, btf.size, wi, wo),
            "spmm_reprojected_bilinear": reprojected_values(
                today, height, texels, btf.size, wi, wo, filter="bilinear"
            ),
            "raw_interpolation": bb.raw_interpolation(
                btf.abrdf, btf.light_dirs, btf.view_dirs, wi, wo, texels
            ),
        }
        scores[category] = {k: bb.psnr(v, exact, peak) for k, v in values.items()}
    out = {"material": args.name, "size": args.size, "fit_s": seconds, "scores_db": scores}
    path = Path(args.out) / f"filter-{args.name}-{args.size}.json"
    path.write_text(json.dumps(bb.finite_json(out), indent=1, allow_nan=False) + "\n")
    print(json.dumps(bb.finite_json(out)), f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
