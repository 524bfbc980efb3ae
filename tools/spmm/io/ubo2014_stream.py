"""A factorised UBO2014 `.btf` written view by view, never holding the BTF (issue 18, part 3).

`spmm synth … OUT.btf --components K --stream` renders a catalogue-sized material (400² texels ×
151 × 151 directions is 10.9·10⁹ values, 44 GB in float32) in two passes over the views:

1. every view is rendered and the coded values of SAMPLE_TEXELS texels (a fixed random sample)
   are kept: per channel a (rows × S) matrix, rows = view·L + light as the file orders them;
   its K leading left singular vectors are U (a randomised range finder over a sample of the
   texel columns: the basis the sampled texels span best);
2. every view is rendered again and SxV = Mᵀ U is accumulated view block by view block
   (M_vᵀ U_v), which is each texel's least-squares projection onto span(U).

What it approximates: the truncated SVD of the whole matrix (what `--components K` gives in
memory) is replaced by the projection onto the basis of a sample's SVD; texels unlike every
sampled one are represented less well. Memory: the sample (rows × S × 3 float32, 0.56 GB at
UBO2014 directions and S = 2048), one view block and SxV (texels × K × 3 float64); time: two
renders.
"""

import struct

import numpy as np

from spmm.core.btf import BTF
from spmm.errors import SPMMError
from spmm.io.atomic import atomic_file
from spmm.io.memory_budget import check_allocation
from spmm.io.progress import progress_bar
from spmm.io.ubo2014 import DFMF, SCALARS, _encode_colour_model, _header, _sampling_bytes

SAMPLE_TEXELS = 2048  # texel columns the basis U is computed from (pass 1)


def stream_bytes(n_l, n_v, cols, components, sample):
    """Bytes the streamed writer holds: the sample (3 channels, float32) and one channel's SVD
    copy (float64), two float64 copies of one view's coded values, and SxV (float64)."""
    rows = n_l * n_v
    held = 3 * rows * sample * 4 + rows * sample * 8
    return int(held + 2 * cols * n_l * 3 * 8 + 3 * cols * components * 8)


def write_ubo2014_streamed(
    path,
    render_view,
    size,
    light_dirs,
    view_dirs,
    meta,
    components,
    colour_model=0,
    scalar=4,
    seed=0,
    sample=SAMPLE_TEXELS,
    progress=True,
):
    """Write a DFMF `.btf` of K = `components` components, atomically, from render_view(v) →
    (size, size, L, 3) float32 (the values of view v), called twice for every view (see the
    module docstring). meta goes into the header (its "source")."""
    n_l, n_v = len(light_dirs), len(view_dirs)
    rows, cols = n_v * n_l, size * size
    if scalar not in SCALARS:
        raise SPMMError(f"--scalar: {scalar} is not 2, 4 or 8")
    if colour_model not in (0, 11):
        raise SPMMError(f"--color-model: {colour_model} cannot be written (0 or 11)")
    s = min(sample, cols)
    k = min(int(components), rows, s)
    check_allocation(
        "--stream",
        f"the texel sample and SxV ({s} sampled texels, {k} components)",
        stream_bytes(n_l, n_v, cols, k, s),
    )
    rng = np.random.default_rng(seed)
    picked = np.sort(rng.choice(cols, s, replace=False))

    def coded(v):
        block = np.asarray(render_view(v), np.float64).reshape(cols, n_l, 3)
        return _encode_colour_model(block, colour_model)  # (cols, L, 3)

    samples = np.empty((3, rows, s), np.float32)
    with progress_bar(2 * n_v, "streaming views", progress, unit="view") as bar:
        for v in range(n_v):
            block = coded(v)[picked]  # (S, L, 3)
            samples[:, v * n_l : (v + 1) * n_l] = block.transpose(2, 1, 0)
            bar.update(1)
        bases = [_basis(samples[c], k, seed) for c in range(3)]
        del samples
        sxv = np.zeros((3, cols, k))
        for v in range(n_v):
            block = coded(v)
            for c in range(3):
                sxv[c] += block[..., c] @ bases[c][v * n_l : (v + 1) * n_l]
            bar.update(1)
    stand_in = BTF(
        np.broadcast_to(np.zeros((), np.float32), (size, size, n_l, n_v, 3)),
        light_dirs,
        view_dirs,
        meta,
    )
    channels = ["R", "G", "B"] if colour_model == 0 else ["Y", "U/Y", "V/Y"]
    le = np.dtype(SCALARS[scalar]).newbyteorder("<")
    with atomic_file(path) as tmp, open(tmp, "wb") as f:
        f.write(_header(stand_in, DFMF, channels))
        f.write(_sampling_bytes(stand_in))
        f.write(struct.pack("<Ii3f", k, colour_model, 0.0, 0.0, 0.0))
        f.write(np.eye(3, dtype="<f4").tobytes())
        for c in range(3):
            f.write(struct.pack("<BIII", scalar, k, rows, cols))
            f.write(np.ones(k, le).tobytes())
            f.write(np.ascontiguousarray(bases[c]).astype(le).tobytes())
            for a in range(0, cols, 65536):
                f.write(np.ascontiguousarray(sxv[c, a : a + 65536]).astype(le).tobytes())


def _basis(matrix, k, seed):
    """(rows, k) orthonormal columns: the k leading left singular vectors of matrix (float64)."""
    if min(matrix.shape) <= 1024:
        u = np.linalg.svd(matrix.astype(np.float64), full_matrices=False)[0]
        return u[:, :k]
    from sklearn.utils.extmath import randomized_svd

    u, _, _ = randomized_svd(matrix, k, n_iter=4, random_state=seed)
    return u.astype(np.float64)
