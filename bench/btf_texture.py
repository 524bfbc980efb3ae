"""A BTF as the float texture array of bench/BTFMaterial.js (the accuracy ceiling of
the speed/accuracy study).

Writes OUT/btf.f32 (float32 RGBA, little endian: layer y·W + x per texel, L rows of V columns,
row = light id, column = view id, the layout of the packed residual) and OUT/btf.json
({width, height, lights, views, peak}). The direction ids are those of the BTF, which the
packed SPMM fitted from it keeps.

    .venv/bin/python bench/btf_texture.py BTF.npz OUT_DIR
"""

import argparse
import json
from pathlib import Path

import numpy as np


def btf_texture(abrdf):
    """(H·W, L, V, 4) float32 RGBA of an (H, W, L, V, 3) ABRDF array, alpha 1."""
    h, w, n_l, n_v, _ = abrdf.shape
    out = np.ones((h * w, n_l, n_v, 4), np.float32)
    out[..., :3] = np.asarray(abrdf, np.float32).reshape(h * w, n_l, n_v, 3)
    return out


def _relative(path):
    """path relative to the repository when inside it (bench.json is committed), else its name."""
    path = Path(path).resolve()
    repo = Path(__file__).resolve().parents[1]
    return str(path.relative_to(repo)) if path.is_relative_to(repo) else path.name


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("btf", help="BTF archive (.npz, spmm synth)")
    parser.add_argument("out", help="output folder")
    args = parser.parse_args(argv)
    from spmm.io.archives import load_btf

    btf = load_btf(args.btf)
    h, w, n_l, n_v, _ = btf.abrdf.shape
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    data = btf_texture(btf.abrdf)
    data.astype("<f4").tofile(out / "btf.f32")
    meta = {
        "width": w,
        "height": h,
        "lights": n_l,
        "views": n_v,
        "peak": float(np.max(btf.abrdf)),
        "source": _relative(args.btf),  # committed reports name no machine path
    }
    (out / "btf.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(f"wrote {out}/btf.f32 ({data.nbytes / 1e6:.1f} MB) and btf.json")


if __name__ == "__main__":
    main()
