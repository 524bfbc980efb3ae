"""Texel sources: a BTF's values for chunks of texels, without holding it whole (issue 18).

A source has size (h, w), light_dirs, view_dirs, meta, pairs (L·V) and rows(texels, pairs=None)
→ float32 (n, |pairs|, 3) at the flat pairs l·V + v (all of them for None), texels y·W + x.
`source[texels]` is rows(texels), so a source stands where the fit indexed the flat
(H·W, L·V, 3) array. ArrayTexels wraps an array (in memory or a .npy memory map);
spmm.io.factorised_texels decodes a factorised UBO2014 .btf chunk by chunk.
"""

import numpy as np


class ArrayTexels:
    """The source of an (H, W, L, V, 3) array (a BTF's abrdf, or a memory map of one)."""

    def __init__(self, btf):
        h, w, n_l, n_v, _ = btf.abrdf.shape
        self.size, self.pairs = (h, w), n_l * n_v
        self.light_dirs, self.view_dirs, self.meta = btf.light_dirs, btf.view_dirs, btf.meta
        self.flat = btf.abrdf.reshape(h * w, n_l * n_v, 3)
        memmapped = isinstance(btf.abrdf, np.memmap) or isinstance(
            getattr(btf.abrdf, "base", None), np.memmap
        )
        self.held_bytes = 0 if memmapped else int(btf.abrdf.nbytes)

    def rows(self, texels, pairs=None):
        block = self.flat[np.asarray(texels)]
        return np.asarray(block if pairs is None else block[:, pairs], np.float32)

    def __getitem__(self, texels):
        return self.rows(texels)

    def __len__(self):
        return self.size[0] * self.size[1]


class SourceBTF:
    """What the fit report reads of a BTF (size, directions, meta, describe()) over a source;
    `texels` is the source (spmm.core.fit_report reads its rows chunk by chunk)."""

    def __init__(self, source):
        self.texels, self.size = source, source.size
        self.light_dirs, self.view_dirs, self.meta = (
            source.light_dirs,
            source.view_dirs,
            source.meta,
        )

    def describe(self):
        h, w = self.size
        n_l, n_v = len(self.light_dirs), len(self.view_dirs)
        return f"{w}×{h} texels, {n_l} lights × {n_v} views, {type(self.texels).__name__}"
