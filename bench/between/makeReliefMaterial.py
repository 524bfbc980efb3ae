"""A packed material with relief to look at (issue 14): the benchmark's independently made basket
weave (bench/between/basket_weave.py) at 64² (relief ≈ 2.9 texel widths), rendered over the Bonn
81 × 81 directions, fitted with parallax and shadowing forced on and packed at the full tier,
for the grazing screenshots and the frame cost of bench/between/benchReliefFrame.mjs. The relief
method is the rectified one (docs/parallax.md): the reprojection method has no shadowing, and the
fit's auto choice could take it.

The fit uses reduced options (8 clusters, 2 LPCA components, level 0 only) so that it takes
minutes, not tens of minutes: the pictures and the frame cost depend on the shader's march and
horizon term, which are the same whatever the fit's sizes. Each step is skipped when its output
exists (delete the folder, or pass --force, to redo them).

Usage: .venv/bin/python bench/between/makeReliefMaterial.py [--out test-results/relief-basket]
       [--size 64] [--force]
Writes OUT/basket-SIZE.npz (the BTF), OUT/basket-SIZE-model.npz (and its .report/ folder) and
OUT/material/ (manifest.json and textures), and prints the material's manifest field relief.
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from basket_weave import NAME, RELIEF  # noqa: E402
from basket_weave import build as basket_build  # noqa: E402

SPMM = ROOT / ".venv" / "bin" / "spmm"
FIT_OPTIONS = ["--clusters", "8", "--lpca", "2", "--levels", "1"]


def log(text):
    print(f"[makeReliefMaterial] {text}", flush=True)


def make_btf(path, size):
    from spmm.core.btf import BTF
    from spmm.core.directions import ubo2003_directions
    from spmm.core.procedural import render_preset
    from spmm.core.procedural.presets import register_builder
    from spmm.io.archives import save_btf

    register_builder(NAME, basket_build)
    dirs = ubo2003_directions()
    abrdf, meta = render_preset(NAME, size, dirs, dirs, seed=0)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_btf(path, BTF(abrdf, dirs, dirs, meta))


def run(args):
    subprocess.run([str(SPMM), *args], check=True)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=ROOT / "test-results" / "relief-basket")
    p.add_argument("--size", type=int, default=64, help="texels across (default 64)")
    p.add_argument("--force", action="store_true", help="redo every step")
    a = p.parse_args(argv)
    out = a.out.resolve()
    btf = out / f"basket-{a.size}.npz"
    model = out / f"basket-{a.size}-model.npz"
    material = out / "material"
    log(f"{NAME} at {a.size}²: relief {RELIEF * a.size:.2f} texel widths")
    steps = [
        (btf, "BTF", lambda: make_btf(btf, a.size)),
        (
            model,
            "fit",
            lambda: run(
                [
                    "fit",
                    str(btf),
                    str(model),
                    "--parallax",
                    "on",
                    "--shadowing",
                    "on",
                    "--relief-method",
                    "rectified",
                    *FIT_OPTIONS,
                    "--quiet",
                    "--force",
                ]
            ),
        ),
        (
            material / "manifest.json",
            "pack",
            lambda: run(["pack", str(model), str(material), "--quality", "full", "--force"]),
        ),
    ]
    for target, name, step in steps:
        if target.exists() and not a.force:
            log(f"{name}: {target.relative_to(out)} exists, skipped")
            continue
        start = time.perf_counter()
        step()
        log(f"{name}: {target.relative_to(out)} in {time.perf_counter() - start:.0f} s")
    manifest = json.loads((material / "manifest.json").read_text())
    relief = manifest.get("relief")
    if not relief:
        sys.exit(
            f"makeReliefMaterial: {material / 'manifest.json'}: no field relief; the fit dropped it"
        )
    print(json.dumps(relief))


if __name__ == "__main__":
    main()
