"""The prefiltered pyramid's cost (issue 13): fit time and packed bytes, without and with it.

For each demo material (spmm.commands.demo.DEMO_MATERIALS: the same synthetic BTF, size, fit
options and seed as `spmm demo`), fits with `--levels 1` (level 0 alone) and with the default
pyramid, one after the other so that both see the same machine load, and packs each (full tier,
KTX2, as the demo ships). Prints a Markdown table of fit wall time (the `spmm fit` command: read,
every level's fit and report, writing) and of the bytes the viewer fetches (manifest.json and
every file it lists except preview.png), with the increase over level 0 alone; then each
level's PSNR against its own box-filtered BTF at the measured and held-out pairs (the fit
report's "pyramid" list). Issue 13's aims: ≤ +35 % fit time and ≤ +40 % bytes.

    .venv/bin/python bench/pyramid/pyramid_bench.py [--only NAME …] [--json FILE | --tables FILE]
"""

import argparse
import contextlib
import io
import json
import resource
import sys
import tempfile
import time
from pathlib import Path

from spmm.cli import main
from spmm.commands.demo import DEMO_MATERIALS

AIMS = {"fit": 35.0, "bytes": 40.0}  # per cent over level 0 alone (issue 13)


def _spmm(argv):
    """Runs `spmm ARGV` in this process, its stdout swallowed; raises when it fails."""
    with contextlib.redirect_stdout(io.StringIO()):
        status = main(argv)
    if status:
        raise SystemExit(f"spmm {argv[0]} failed with status {status}")


def _cpu_seconds():
    """User + system CPU seconds of this process, all its threads (BLAS included): less
    sensitive than wall time to other work on the machine."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def fetched_bytes(folder):
    """Bytes the viewer fetches from a packed folder: manifest.json and every listed file but
    the preview."""
    manifest_path = Path(folder, "manifest.json")
    manifest = json.loads(manifest_path.read_text("utf-8"))
    listed = sum(f["bytes"] for f in manifest["files"] if f["path"] != "preview.png")
    return listed + manifest_path.stat().st_size


def measure(name, work):
    """{levels: {fit_s, bytes, pyramid}} of one demo material, levels 1 and the default."""
    material, size, fit_options, size_mm = DEMO_MATERIALS[name]
    btf = work / f"{name}.npz"
    _spmm(["synth", material, str(btf), "--size", str(size), "--seed", "0", "--quiet"])
    out = {}
    for label, extra in (("level 0", ["--levels", "1"]), ("pyramid", [])):
        stem = work / f"{name}-{label.replace(' ', '')}"
        model = stem.with_suffix(".npz")
        start, cpu = time.perf_counter(), _cpu_seconds()
        _spmm(["fit", str(btf), str(model), *fit_options, "--seed", "0", "--quiet", *extra])
        seconds, cpu = time.perf_counter() - start, _cpu_seconds() - cpu
        report = json.loads(Path(f"{stem}.report", "report.json").read_text("utf-8"))
        packed = work / f"{stem.name}-packed"
        _spmm(["pack", str(model), str(packed), "--size-mm", str(size_mm), str(size_mm)])
        out[label] = {
            "fit_s": seconds,
            "fit_cpu_s": cpu,
            "bytes": fetched_bytes(packed),
            "pyramid": report.get("pyramid", []),
        }
    return out


def _increase(new, old):
    return 100.0 * (new / old - 1.0)


def _change(base, pyr, key):
    """'old → new (+x %)': seconds with one decimal, bytes whole."""
    shown = "{:,}" if key == "bytes" else "{:.1f}"
    increase = _increase(pyr[key], base[key])
    digits = 1 if key == "bytes" else 0
    return f"{shown.format(base[key])} → {shown.format(pyr[key])} ({increase:+.{digits}f} %)"


def cost_table(results):
    """Per material: fit wall and CPU time and fetched bytes, level 0 alone and with the
    pyramid, each increase; the pyramid's wall time with its level-0 fit counted at the level-0
    run's seconds (the same deterministic work, so what differs is the pyramid's own cost: its
    coarse fits, their reports, the larger archive); and the coarse levels' own fit time over
    level 0's in the pyramid run (the fitter's seconds per level, the same process)."""
    rows = [
        "| material | levels | fit wall (s): level 0 alone → pyramid | the same, level 0's fit "
        "counted once | fit CPU (s): level 0 alone → pyramid | levels ≥ 1 / level 0 fit "
        "| bytes fetched: level 0 alone → pyramid |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, r in results.items():
        base, pyr = r["level 0"], r["pyramid"]
        levels = pyr["pyramid"]
        coarse = sum(e["fit_time_s"] for e in levels[1:]) / levels[0]["fit_time_s"]
        same = pyr["fit_s"] - levels[0]["fit_time_s"] + base["pyramid"][0]["fit_time_s"]
        rows.append(
            f"| {name} | {len(levels)} | {_change(base, pyr, 'fit_s')} "
            f"| {_change(base, {'fit_s': same}, 'fit_s')} "
            f"| {_change(base, pyr, 'fit_cpu_s')} | {100 * coarse:+.1f} % "
            f"| {_change(base, pyr, 'bytes')} |"
        )
    return rows


def _psnr(entry, src):
    value = entry.get(src, {}).get("psnr_db")
    return "–" if value is None else f"{value:.1f}"


def level_table(results):
    rows = [
        "| material | level | texels | clusters | ≤ lobes | LPCA | fit (s) | PSNR measured (dB) "
        "| PSNR held out (dB) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in results.items():
        for e in r["pyramid"]["pyramid"]:
            rows.append(
                f"| {name} | {e['level']} | {e['width']}×{e['height']} | {e['clusters']} | "
                f"{e['max_lobes']} | {e['lpca']} | {e['fit_time_s']:.1f} | "
                f"{_psnr(e, 'measured')} | {_psnr(e, 'held_out')} |"
            )
    return rows


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--only", nargs="+", choices=tuple(DEMO_MATERIALS), help="these materials")
    p.add_argument("--json", help="also write the figures as JSON here")
    p.add_argument("--tables", metavar="JSON", help="print the tables of an earlier --json file")
    return p.parse_args(argv)


def run(argv=None):
    args = parse_args(argv)
    names = args.only or list(DEMO_MATERIALS)
    results = {}
    if args.tables:
        results = json.loads(Path(args.tables).read_text("utf-8"))
    with tempfile.TemporaryDirectory() as tmp:
        for name in [] if args.tables else names:
            print(f"{name} …", file=sys.stderr, flush=True)
            results[name] = measure(name, Path(tmp))
    print("\n".join(cost_table(results)))
    print(f"\nAims (issue 13): fit time ≤ +{AIMS['fit']:.0f} %, bytes ≤ +{AIMS['bytes']:.0f} %.\n")
    print("\n".join(level_table(results)))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2) + "\n", "utf-8")


if __name__ == "__main__":
    run()
