"""Speed-up of `spmm fit --workers N` (issue 18): the fit of one synthetic material at 1, 2 and 4
workers, median wall time of each stage over --repeats runs (interleaved, so that a change of
load hits every count alike), and a check that every count fits the same model.

`--workers N` runs BLAS at one thread in its workers, so its bytes are those of one worker at one
BLAS thread (docs/fit.md); `--workers 1` keeps BLAS's own threads. Both one-worker fits are
timed: "1 (1 BLAS thread)" is the reference of the bytes check, "1" that of the speed-up.

    .venv/bin/python bench/tool/fit_workers.py --preset corduroy --size 32 --repeats 3

Only the per-cluster stages (lobes, residual and LPCA) run in workers; clustering and the
dictionary stay in the parent, so they bound the speed-up (Amdahl). On a machine with C cores,
more than C workers cannot beat C: the table says how many cores there are.
"""

import argparse
import os
import statistics
import time

import numpy as np
from threadpoolctl import threadpool_limits

from spmm.core.btf import BTF
from spmm.core.directions import named_angles, spherical_to_cartesian
from spmm.core.fit_spmm import FitOptions, fit_spmm
from spmm.core.procedural import render_preset

STAGES = ("clustering", "dictionary", "lobes", "residual and LPCA", "total", "cpu")
MODEL_ARRAYS = ("lobe_params", "lobe_normal", "texel_lobes", "texel_weights", "residual_mean")
MODEL_ARRAYS += ("lpca_basis", "lpca_coeff")


def _cpu_seconds():
    """User + system CPU seconds of this process and of its finished workers."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def synthetic(preset, size, seed):
    angles = named_angles("ubo2003")
    dirs = spherical_to_cartesian(angles[:, 0], angles[:, 1])
    abrdf, meta = render_preset(preset, size, dirs, dirs, seed=seed)
    return BTF(np.asarray(abrdf, np.float32), dirs, dirs, meta)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="corduroy")
    parser.add_argument("--size", type=int, default=32)
    parser.add_argument("--clusters", type=int, default=8)
    parser.add_argument("--max-lobes", type=int, default=3)
    parser.add_argument("--lpca", type=int, default=2)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2, 4])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    btf = synthetic(args.preset, args.size, seed=0)
    # (workers, one BLAS thread): the reference of the bytes first, then the counts asked for.
    runs = [(1, True), (1, False), *((w, False) for w in args.workers if w != 1)]
    times = {r: {s: [] for s in STAGES} for r in runs}
    models = {}
    for repeat in range(args.repeats):
        for w, one_thread in runs:
            options = FitOptions(
                clusters=args.clusters,
                max_lobes=args.max_lobes,
                lpca=args.lpca,
                progress=False,
                workers=w,
            )
            start, cpu = time.perf_counter(), _cpu_seconds()
            with threadpool_limits(1 if one_thread else None):
                model, _ = fit_spmm(btf, options)
            options.timings["total"] = time.perf_counter() - start
            options.timings["cpu"] = _cpu_seconds() - cpu
            for s in STAGES:
                times[w, one_thread][s].append(options.timings.get(s, 0.0))
            models.setdefault((w, one_thread), model)
            print(
                f"repeat {repeat + 1}, {_label(w, one_thread)}: {options.timings['total']:.1f} s",
                flush=True,
            )
    reference = models[1, True]
    same = {
        r: all(
            np.array_equal(getattr(m, a), getattr(reference, a), equal_nan=True)
            for a in MODEL_ARRAYS
        )
        for r, m in models.items()
    }
    same_n = all(v for (w, _), v in same.items() if w > 1)
    print(
        f"\n{args.preset} {args.size}² × 81 × 81, {args.clusters} clusters, ≤ {args.max_lobes} "
        f"lobes, {args.lpca} LPCA, level 0 only; {os.cpu_count()} cores, load average at the "
        f"end {os.getloadavg()[0]:.1f}; median of {args.repeats}; every count above 1 the "
        f"model of one worker at one BLAS thread: {same_n}; one worker at BLAS's own threads "
        f"the same model: {same[1, False]}\n"
    )
    base = {r: statistics.median(times[r]["total"]) for r in runs[:2]}
    names = [f"{s} (s)" for s in STAGES[:-1]] + ["CPU, workers included (s)"]
    print(
        "| workers | " + " | ".join(names) + " | speed-up over 1 at 1 BLAS thread | over 1 | same "
        "model as 1 at 1 BLAS thread |"
    )
    print("|---" * (len(STAGES) + 4) + "|")
    for r in runs:
        medians = [statistics.median(times[r][s]) for s in STAGES]
        cells = " | ".join(f"{m:.1f}" for m in medians)
        ups = " | ".join(f"{base[b] / medians[-2]:.2f}×" for b in runs[:2])
        print(f"| {_label(*r)} | {cells} | {ups} | {'yes' if same[r] else 'no'} |")


def _label(workers, one_thread):
    return f"{workers}" + (" (1 BLAS thread)" if one_thread else "")


if __name__ == "__main__":
    main()
