"""The SPMM fit over a texel source, in memory bounded by a budget (`spmm fit --memory`; issue 18,
part 3; docs/fit.md, "Memory at catalogue scale").

The steps are spmm.core.fit_spmm's, with what held the whole BTF replaced:

- clustering runs k-means on the features of a sample of CLUSTER_SAMPLE texels; every texel
  then goes to its nearest centre, chunk by chunk (labels of materials above the sample size
  differ from the in-memory fit's); representatives are chosen among the sampled members;
- the lobe search and the texel solve read their targets from the source, in chunks sized from
  the budget (plan_chunk);
- each cluster's mean residual is one pass over its members, and its LPCA a randomised SVD
  streamed over chunks (Halko et al. 2011, algorithm 4.4: a range finder with STREAM_POWER
  power iterations, then the SVD of the small projection), rows recomputed each pass as the
  source minus the lobe sum, so no cluster's rows are ever held. A cluster small enough for one
  chunk is held and given spmm.core.lpca as in memory.

Not streamed (refused by `spmm fit --memory`): pyramid levels above 0 and the relief estimate.
"""

import time

import numpy as np

from spmm.core import clustering
from spmm.core.dictionary import atom_matrix, candidate_atoms
from spmm.core.fit_spmm import (
    FitOptions,
    _ClusterLobes,
    _Stages,
    assemble_model,
    check_options,
    cluster_residuals,
    dictionary_key,
    fit_context,
    held_out_pairs,
    lobe_pairs,
)
from spmm.core.lpca import lpca
from spmm.core.parallel import map_ordered
from spmm.core.spmm_model import lobe_sum, lobe_table
from spmm.errors import SPMMError
from spmm.io.memory_budget import format_bytes
from spmm.io.progress import progress_bar

CLUSTER_SAMPLE = 20000  # texels k-means runs on (184 MB of features at UBO2014 directions)
STREAM_POWER = 3  # power iterations of the streamed randomised SVD (each is two passes)
OVERSAMPLE = 10  # extra columns of its range finder (Halko et al. 2011, section 4.2)
MIN_CHUNK = 16  # texels: below this the per-chunk overhead dominates; the minimum budget's unit
MAX_CHUNK = 1024  # texels: larger chunks gain nothing (the products are BLAS-bound already)
BASE_BYTES = 400 * 2**20  # the interpreter, numpy, scipy and scikit-learn, measured ~0.3 GB
# Bytes a chunk takes a texel and value (L·V·3): the source's float32 rows, the fit's float64
# targets, the lobe sum and the residual (float32), and their temporaries.
CHUNK_COPIES = 32


def fixed_bytes(source, options, atoms):
    """Bytes the fit holds whatever the chunk size: the interpreter, the source's factors, the
    design matrix (fit pairs × atoms, float64), the sampled features (and k-means' copies), the
    model and the fit report's per-cluster residual tables."""
    n = source.size[0] * source.size[1]
    pairs = source.pairs
    sample = min(n, CLUSTER_SAMPLE)
    feature = min(clustering.FEATURE_PAIRS, pairs) * 3 * 4
    model = n * (options.max_lobes * (8 + 12) + options.lpca * 4 + 8)
    tables = 3 * options.clusters * (1 + options.lpca) * pairs * 3 * 4
    per_texel = 64 + options.max_lobes * 40  # labels, the lobe solutions' dicts
    return int(
        BASE_BYTES
        + source.held_bytes
        + pairs * atoms * 8 * 2
        + 4 * sample * feature
        + model
        + tables
        + n * per_texel
    )


def chunk_bytes(source, chunk):
    return int(chunk * source.pairs * 3 * CHUNK_COPIES)


def plan_chunk(source, options, atoms, memory):
    """Texels a chunk from the budget `memory` (bytes), shared by the workers; refused with the
    minimum when even MIN_CHUNK-texel chunks do not fit."""
    fixed = fixed_bytes(source, options, atoms)
    workers = max(1, options.workers)
    minimum = fixed + workers * chunk_bytes(source, MIN_CHUNK)
    if memory < minimum:
        raise SPMMError(
            f"--memory: {format_bytes(memory)} is below the {format_bytes(minimum)} this fit "
            f"needs at least ({format_bytes(fixed)} held whatever the chunk size, and "
            f"{workers} × {MIN_CHUNK}-texel chunks of {source.pairs} pairs)"
        )
    chunk = (memory - fixed) // (workers * chunk_bytes(source, 1))
    return int(min(MAX_CHUNK, chunk)), fixed


def _chunks(items, size):
    return [items[a : a + size] for a in range(0, len(items), size)]


def _cluster(source, fit_pairs, options, chunk):
    """(labels (n,), representatives {cluster: texels}): k-means on a sample's features, then
    every texel assigned to its nearest centre, chunk by chunk."""
    n = source.size[0] * source.size[1]
    rng = np.random.default_rng(options.seed)
    chosen = np.sort(rng.choice(fit_pairs, min(clustering.FEATURE_PAIRS, len(fit_pairs)), False))
    sample = np.arange(n)
    if n > CLUSTER_SAMPLE:
        sample = np.sort(np.random.default_rng(options.seed + 2).choice(n, CLUSTER_SAMPLE, False))

    def features(texels):
        return source.rows(texels, chosen).reshape(len(texels), -1)

    step = max(chunk, 4096)  # feature rows are 768 pairs, not L·V: larger chunks fit
    sampled = np.concatenate([features(t) for t in _chunks(sample, step)])
    first = clustering.cluster_texels(sampled, options.clusters, options.seed)
    if len(sample) == n:  # every texel sampled: k-means' own labels, as in memory
        reps = clustering.representatives(sampled, first, options.representatives, options.seed)
        return first, reps
    centres = np.stack([sampled[first == c].mean(axis=0) for c in range(first.max() + 1)])

    def nearest(block):
        d = (block**2).sum(1)[:, None] - 2 * block @ centres.T + (centres**2).sum(1)[None]
        return np.argmin(d, axis=1)

    sample_labels = nearest(sampled)
    kept = np.unique(sample_labels)  # a centre nearest to no sampled texel is dropped
    centres = centres[kept]
    remap = np.full(len(first), -1)
    remap[kept] = np.arange(len(kept))
    sample_labels = remap[sample_labels]
    labels = np.empty(n, np.int64)
    for t in _chunks(np.arange(n), step):
        labels[t] = nearest(features(t))  # the kept centres: already renumbered
    reps = clustering.representatives(sampled, sample_labels, options.representatives, options.seed)
    return labels, {c: sample[r] for c, r in reps.items()}


def fit_spmm_streamed(source, options, memory):
    """(SPMMModel, fit context) for a texel source (spmm.core.texel_source) within `memory`
    bytes; the context as spmm.core.fit_spmm.fit_spmm's (fit_report reads it)."""
    options = options or FitOptions()
    h, w = source.size
    n = h * w
    if n == 0 or source.pairs == 0:
        raise SPMMError("input: an empty BTF")
    check_options(n, options)
    start = time.perf_counter()
    stage = _Stages(options)
    hold_l, hold_v, fit_pairs = held_out_pairs(source.light_dirs, source.view_dirs, options)
    atoms = candidate_atoms(families=options.families, seed=options.seed)
    chunk, fixed = plan_chunk(source, options, len(atoms), memory)

    stage("clustering")
    labels, reps = _cluster(source, fit_pairs, options, chunk)
    clusters = int(labels.max()) + 1

    stage("dictionary")
    key = dictionary_key(options, source.light_dirs, source.view_dirs, fit_pairs)
    design = atom_matrix(atoms, source.light_dirs, source.view_dirs, pairs=fit_pairs)

    stage("lobes")
    wi, wo, refine_pairs = lobe_pairs(source.light_dirs, source.view_dirs, fit_pairs, options)
    lobes = _SourceLobes(source, fit_pairs, design, atoms, wi, wo, refine_pairs, options)
    lobes.chunk = chunk
    with progress_bar(clusters, "lobes per cluster", options.progress, unit="cluster") as bar:
        fitted = map_ordered(
            _cluster_lobes, (lobes, labels, reps), range(clusters), options.workers, bar
        )
    model = assemble_model(source, (h, w), labels, fitted, options)

    stage("residual and LPCA")
    _fit_residual(model, source, labels, options, chunk)
    stage(None)
    options.timings["total"] = time.perf_counter() - start
    context = {
        **fit_context(hold_l, hold_v, fit_pairs, reps, (key, atoms, design)),
        "memory": {"budget": int(memory), "fixed_estimate": fixed, "chunk_texels": chunk},
    }
    return model, context


class _SourceLobes(_ClusterLobes):
    """_ClusterLobes reading its targets from a texel source at the fit pairs only."""

    def _targets(self, texels):
        return np.asarray(self.flat.rows(np.asarray(texels), self.fit_pairs), np.float64)


def _cluster_lobes(shared, c):
    lobes, labels, reps = shared
    return lobes.fit(np.flatnonzero(labels == c), reps[c])


def _fit_residual(model, source, labels, options, chunk):
    n_l, n_v = len(model.light_dirs), len(model.view_dirs)
    table = lobe_table(model).reshape(len(model.lobe_family), n_l * n_v)
    shared = (model, source, labels, table, options, chunk)
    cluster_residuals(model, labels, options, _cluster_residual, shared)


def _cluster_residual(shared, c):
    """(mean (D,), basis (k, D), coefficients (n, k)) of cluster c, D = L·V·3, streamed."""
    model, source, labels, table, options, chunk = shared
    members = np.flatnonzero(labels == c)
    parts = _chunks(members, chunk)

    def rows(part):
        value = source.rows(part) - lobe_sum(model, part, table, np.float32)
        return value.reshape(len(part), -1)

    if len(parts) == 1:  # one chunk holds the cluster: as in memory
        held = rows(members)
        mean = held.mean(axis=0, dtype=np.float64)
        held -= mean.astype(np.float32)
        basis, coefficients = lpca(held, options.lpca, options.seed)
        return mean, basis, coefficients
    d = source.pairs * 3
    # The lobe sums enter the streamed products through a J × l table (_LobeProducts), never as
    # (n, L·V·3) rows: a pass decodes the source's rows only.
    lobe_part = _LobeProducts(model, table)
    total = np.zeros(d)
    for part in parts:
        total += source.rows(part).reshape(len(part), -1).sum(axis=0, dtype=np.float64)
        total -= lobe_part.transposed(part, np.ones((len(part), 1)))[:, 0]
    mean = total / len(members)
    mean32 = mean.astype(np.float32)

    def source_rows(part):
        return source.rows(part).reshape(len(part), -1) - mean32

    basis, coefficients = streamed_lpca(
        source_rows, parts, d, options.lpca, options.seed, minus=lobe_part
    )
    return mean, basis, coefficients


class _LobeProducts:
    """Products with the lobe sums L (n, L·V·3) of a part's texels without forming them (the
    flat index is pair·3 + channel): L·M = Σ_slots w_c (table · M_c)[lobe] and
    Lᵀ·X = Σ_c tableᵀ · (Σ_slots w_c X)[lobe], through J × l numbers a channel."""

    def __init__(self, model, table):
        h, w = model.size
        self.lobes = model.texel_lobes.reshape(h * w, -1)
        self.weights = model.texel_weights.reshape(h * w, -1, 3).astype(np.float64)
        self.table = np.asarray(table, np.float64)  # (J, pairs)

    def times(self, part, matrix):
        """L[part] @ matrix, (n, l)."""
        matrix = np.asarray(matrix, np.float64)
        by_lobe = np.stack([self.table @ matrix[c::3] for c in range(3)])  # (3, J, l)
        lobes, weights = self.lobes[part], self.weights[part]
        out = np.zeros((len(part), matrix.shape[1]))
        for slot in range(lobes.shape[1]):
            active = np.flatnonzero(lobes[:, slot] >= 0)
            picked = by_lobe[:, lobes[active, slot]]  # (3, n', l)
            out[active] += np.einsum("nc,cnl->nl", weights[active, slot], picked)
        return out

    def transposed(self, part, x):
        """L[part]ᵀ @ x, (L·V·3, l)."""
        x = np.asarray(x, np.float64)
        lobes, weights = self.lobes[part], self.weights[part]
        gathered = np.zeros((3, self.table.shape[0], x.shape[1]))
        for slot in range(lobes.shape[1]):
            active = np.flatnonzero(lobes[:, slot] >= 0)
            for c in range(3):
                np.add.at(
                    gathered[c], lobes[active, slot], weights[active, slot, c, None] * x[active]
                )
        out = np.empty((self.table.shape[1] * 3, x.shape[1]))
        for c in range(3):
            out[c::3] = self.table.T @ gathered[c]
        return out


def streamed_lpca(rows, parts, d, components, seed=0, power=STREAM_POWER, minus=None):
    """(basis (k, D), coefficients (n, k)) as spmm.core.lpca.lpca gives for the rows stacked over
    `parts` (rows(part) → float32 (len(part), D)), never holding them: a randomised range finder
    with `power` power iterations (Halko et al. 2011, algorithms 4.3–4.4), each pass over the
    chunks recomputing their rows; 2·power + 3 passes. `minus` (times(part, M), transposed(part,
    X)) is a matrix subtracted from the rows, given by its products alone (_LobeProducts)."""
    n = sum(len(p) for p in parts)
    k = min(components, n, d)
    if k == 0:
        return np.zeros((0, d)), np.zeros((n, 0))

    def times(matrix):  # R @ matrix, (n, l)
        m = matrix.astype(np.float32)
        blocks = [(rows(p) @ m).astype(np.float64) for p in parts]
        if minus is not None:
            blocks = [b - minus.times(p, matrix) for b, p in zip(blocks, parts, strict=True)]
        return np.concatenate(blocks)

    def transposed_times(matrix):  # Rᵀ @ matrix, (D, l)
        out = np.zeros((d, matrix.shape[1]))
        offset = 0
        for p in parts:
            x = matrix[offset : offset + len(p)]
            out += rows(p).T @ x.astype(np.float32)
            if minus is not None:
                out -= minus.transposed(p, x)
            offset += len(p)
        return out

    rng = np.random.default_rng(seed)
    width = min(k + OVERSAMPLE, n, d)
    y = times(rng.standard_normal((d, width)))
    for _ in range(power):
        q = np.linalg.qr(y)[0]
        y = times(np.linalg.qr(transposed_times(q))[0])
    q = np.linalg.qr(y)[0]
    basis = np.linalg.svd(transposed_times(q).T, full_matrices=False)[2][:k]  # of Qᵀ R (l, D)
    # The sign convention of spmm.core.lpca: each basis vector's largest entry positive.
    signs = np.sign(basis[np.arange(k), np.argmax(np.abs(basis), axis=1)])
    basis = basis * signs[:, None]
    return basis, times(basis.T)
