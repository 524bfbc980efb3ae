"""A factorised UBO2014 .btf as a texel source (spmm.core.texel_source; issue 18).

The file's factors stay factorised: U (L·V × K a channel) and SxV (texels × K a channel) are
small (at 400² texels, 151 × 151 directions and K = 16: 4.4 MB and 30 MB in float32), and a
chunk of texels decodes as U[pairs] @ SxV[texels]ᵀ, then the colour model is undone on the chunk
(model 11 is nonlinear per value, so it cannot be undone on the factors). Small negative values,
a truncated factorisation's ringing around dark values, are clamped at 0 (the renderer clamps
its reconstruction the same way); NaN or infinite values are refused by chunk.
"""

from pathlib import Path

import numpy as np

from spmm.errors import SPMMError
from spmm.io.ubo2014 import _to_dirs, decode_values, parse_ubo2014


class FactorisedTexels:
    """rows(texels, pairs) decoded from a DFMF or FMF .btf without expanding it."""

    def __init__(self, path):
        self.path = Path(path)
        parsed = parse_ubo2014(self.path)
        lights, views = parsed["lights"], parsed["views"]
        n_l, n_v = len(lights), len(views)
        self.size, self.pairs = (parsed["height"], parsed["width"]), n_l * n_v
        self.light_dirs, self.view_dirs = _to_dirs(lights), _to_dirs(views)
        self.model, self.drr = parsed["model"], parsed["drr"]
        self.mean, self.transform = parsed["mean"], parsed["transform"]
        # The file orders rows view·L + light; the fit's pairs are l·V + v.
        p = np.arange(n_l * n_v)
        order = (p % n_v) * n_l + p // n_v
        self.u = [np.ascontiguousarray(u[order]) for u, _ in parsed["factors"]]
        self.sxv = [np.ascontiguousarray(s) for _, s in parsed["factors"]]
        for c, (u, s) in enumerate(zip(self.u, self.sxv, strict=True)):
            if not (np.isfinite(u).all() and np.isfinite(s).all()):
                raise SPMMError(f"{self.path}: the factors of channel {c} hold NaN or infinity")
        meta = dict(parsed["meta"])
        meta.update(
            source=str(self.path),
            layout="ubo2014",
            signature=parsed["signature"].decode(),
            colour_model=self.model,
            components=int(self.u[0].shape[1]),
        )
        self.meta = meta
        self.held_bytes = sum(a.nbytes for a in (*self.u, *self.sxv))

    def rows(self, texels, pairs=None):
        texels = np.asarray(texels)
        coded = np.stack(
            [
                (u if pairs is None else u[pairs]) @ s[texels].T
                for u, s in zip(self.u, self.sxv, strict=True)
            ],
            axis=-1,
        ).transpose(1, 0, 2)  # (n, |pairs|, 3)
        rgb = decode_values(coded, self.model, self.mean, self.transform, self.drr, str(self.path))
        rgb = np.asarray(rgb, np.float32)
        if not np.all(np.isfinite(rgb)):
            raise SPMMError(f"{self.path}: texels {texels[0]}… decode to NaN or infinite values")
        return np.maximum(rgb, 0, out=rgb)

    def __getitem__(self, texels):
        return self.rows(texels)

    def __len__(self):
        return self.size[0] * self.size[1]
