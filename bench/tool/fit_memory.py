"""Peak memory and wall time of `spmm synth --stream` and `spmm fit --memory` at UBO2014
directions (151 × 151) for growing texel counts (issue 18, part 3; docs/fit.md).

    .venv/bin/python bench/tool/fit_memory.py [--sizes 32,64,128] [--synth-only 400]
        [--fit-only 400] [--memory 8G] [--components 16] [--limit SECONDS] [--work DIR]

Each command runs under /usr/bin/time -v (its maximum resident set size) while psutil samples
the whole process tree every 0.2 s (the sum of RSS over the tree: the forked workers too). Its
progress bars go to WORK/<name>.log (with the time each stage's bar first appeared), so a run
stopped at --limit seconds still says which stage it reached and when. Prints one line a run
and the fit's stage times from its report.json.
"""

import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path

import psutil

REPO = Path(__file__).resolve().parents[2]
SPMM = [str(REPO / ".venv/bin/spmm")]
FIT = ["--clusters", "8", "--lpca", "2", "--max-lobes", "3", "--force"]
STAGE = re.compile(r"(?:^|[\r\n])([A-Za-z][A-Za-z ]+):\s+\d+%")  # a tqdm bar's description


def measured(command, log, limit=None):
    """{wall_s, peak_rss (of /usr/bin/time -v, bytes; None when stopped), tree (peak sampled RSS
    of the process tree, bytes), stopped, stages ({bar: seconds when it first appeared})}."""
    start = time.perf_counter()
    with open(log, "w") as err:
        proc = subprocess.Popen(
            ["/usr/bin/time", "-v", *command], stdout=subprocess.DEVNULL, stderr=err, text=True
        )
        peak_tree, stopped, stages = 0, False, {}
        root = psutil.Process(proc.pid)
        while proc.poll() is None:
            try:
                tree = [root, *root.children(recursive=True)][1:]  # not /usr/bin/time itself
                peak_tree = max(peak_tree, sum(p.memory_info().rss for p in tree))
            except psutil.Error:
                pass
            for name in STAGE.findall(Path(log).read_text(errors="replace")):
                stages.setdefault(name.strip(), round(time.perf_counter() - start, 1))
            if limit and time.perf_counter() - start > limit and not stopped:
                stopped = True
                for p in root.children(recursive=True):
                    p.terminate()
            time.sleep(0.2)
    wall = time.perf_counter() - start
    text = Path(log).read_text(errors="replace")
    if proc.returncode and not stopped:
        sys.exit(f"{' '.join(command)} failed:\n{text[-3000:]}")
    kb = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    return {
        "wall_s": round(wall, 1),
        "peak_rss": int(kb.group(1)) * 1024 if kb and not stopped else None,
        "tree": peak_tree,
        "stopped": stopped,
        "stages": stages,
    }


def gb(n):
    return f"{n / 1e9:.2f} GB"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", default="32,64,128", help="texels per side: synth and fit")
    p.add_argument("--synth-only", default="", help="sizes to synthesise only (e.g. 400)")
    p.add_argument("--fit-only", default="", help="sizes whose existing .btf is fitted only")
    p.add_argument("--memory", default="8G")
    p.add_argument("--components", default="16")
    p.add_argument("--preset", default="corduroy")
    p.add_argument(
        "--work",
        default=str(REPO / "bench/materials/fit-memory"),
        help="folder of the BTFs, models and logs (default bench/materials/fit-memory, ignored "
        "by git; --fit-only reuses the .btf found there)",
    )
    p.add_argument("--limit", type=float, help="stop a fit after this many seconds")
    args = p.parse_args(argv)
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    sizes = [int(s) for s in args.sizes.split(",") if s]
    synth_only = [int(s) for s in args.synth_only.split(",") if s]
    fit_only = [int(s) for s in args.fit_only.split(",") if s]
    rows = []
    for size in sorted(set(sizes + synth_only + fit_only)):
        btf = work / f"{args.preset}{size}.btf"
        if size not in fit_only:
            synth = [*SPMM, "synth", args.preset, str(btf), "--size", str(size)]
            synth += ["--directions", "ubo2014", "--components", args.components]
            synth += ["--stream", "on", "--force"]
            row = {"size": size, "step": "synth", **measured(synth, work / f"synth{size}.log")}
            row["file_bytes"] = btf.stat().st_size
            rows.append(row)
            print(json.dumps(row), flush=True)
        if size in synth_only:
            continue
        model = work / f"{args.preset}{size}.npz"
        fit = [*SPMM, "fit", str(btf), str(model), "--memory", args.memory, *FIT]
        row = {"size": size, "step": "fit", **measured(fit, work / f"fit{size}.log", args.limit)}
        if row["stopped"]:
            rows.append(row)
            print(json.dumps(row), flush=True)
            continue
        report = json.loads((work / f"{args.preset}{size}.report/report.json").read_text())
        row["stages_s"] = {k: round(v, 1) for k, v in report["timings_s"].items()}
        row["chunk_texels"] = report["memory"]["chunk_texels"]
        row["psnr_db"] = report["pyramid"][0]["measured"]["psnr_db"]
        rows.append(row)
        print(json.dumps(row), flush=True)
    print()
    print("| texels | step | wall | peak RSS (time -v) | peak RSS (process tree) | stages (s) |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        stages = ", ".join(f"{k} {v}" for k, v in r.get("stages_s", {}).items())
        if r["stopped"]:
            stages = "stopped; bars first seen at (s): " + ", ".join(
                f"{k} {v}" for k, v in r["stages"].items()
            )
        rss = gb(r["peak_rss"]) if r["peak_rss"] is not None else "–"
        print(
            f"| {r['size']}² | {r['step']} | {r['wall_s']:.0f} s | {rss} | "
            f"{gb(r['tree'])} | {stages} |"
        )


if __name__ == "__main__":
    main()
