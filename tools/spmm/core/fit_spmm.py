"""The SPMM fit (Wu et al. 2011, section 4; the steps as Silva et al. 2012, section 2.2, list them).

1. Hold out some light and view directions (spmm.core.holdout) and fit on the other pairs.
2. Multilevel k-means over the texels (spmm.core.clustering): clusters, then representatives.
3. For each representative, the stagewise Lasso (BLasso, Zhao & Yu 2007) over a dictionary of
   candidate atoms sampled over the lobe families' parameters and normals; the atoms it selects,
   over all of a cluster's representatives, become the cluster's lobe dictionary.
4. Every texel of the cluster is solved over that dictionary as a sparse non-negative linear
   problem (NNLS, RGB), keeping its max_lobes strongest lobes.
5. Mean residual per cluster, then LPCA of what remains (Müller et al. 2003, section 3).

The model keeps every direction (the residual tables cover the held-out ones too, computed from
the data); the held-out figures of the report come from a second residual table interpolated
from the fit directions only, which is what the renderer does at a novel direction.
"""

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import nnls

from spmm.core import clustering
from spmm.core.blasso import blasso
from spmm.core.dictionary import atom_matrix, candidate_atoms
from spmm.core.holdout import holdout_mask
from spmm.core.lpca import lpca
from spmm.core.parallel import map_ordered
from spmm.core.refine import design_matrix, refine_lobes
from spmm.core.spmm_model import FAMILY_NAMES, MAX_PARAMETERS, SPMMModel, lobe_sum
from spmm.errors import SPMMError
from spmm.io.memory_budget import check_allocation
from spmm.io.progress import progress_bar

DEFAULT_FAMILIES = FAMILY_NAMES
DICTIONARY_PER_LOBE = 3  # a cluster dictionary holds at most this many atoms per allowed lobe
ADAPTIVE_ROUNDS = 1  # extra rounds with the worst-fitted texels as representatives
REFINE_TEXELS = 12  # texels of a cluster the refinement fits: representatives, then others
REFINE_PAIRS = 1024  # (light, view) pairs the continuous refinement fits on, sampled at random
SOLVE_CHUNK = 256  # texels whose targets are projected together (256 × P × 3 float64: ~32 MB)


@dataclass
class FitOptions:
    clusters: int = 32  # as the Bonn SPMMs of Silva et al. 2012, section 4, use
    max_lobes: int = 4
    families: tuple = DEFAULT_FAMILIES
    lpca: int = 4
    representatives: int = 4  # per cluster
    holdout: float = 0.1  # fraction of the light and of the view directions
    seed: int = 0
    refine: bool = True  # continuous refinement of the selected lobes
    progress: bool = True
    # Processes for the per-cluster stages (spmm.core.parallel; issue 18): the result is the
    # same for every count.
    workers: int = 1
    timings: dict = field(default_factory=dict)


def validate_btf(btf, options):
    """Refuse what would give a silent garbage fit: an empty BTF, bad options, NaN, infinite or
    negative values."""
    h, w, n_l, n_v, _ = btf.abrdf.shape
    if h * w == 0 or n_l == 0 or n_v == 0:
        raise SPMMError(f"input: an empty BTF ({btf.describe()})")
    check_options(h * w, options)
    for v in range(n_v):
        block = np.asarray(btf.abrdf[:, :, :, v], np.float32)
        if not np.all(np.isfinite(block)):
            raise SPMMError(f"input: view {v} holds NaN or infinite values; refusing to fit")
        if block.min() < 0:
            raise SPMMError(f"input: view {v} holds negative values ({block.min():.4g})")


def check_options(texels, options):
    """Refuse fit options that cannot give a model for `texels` texels."""
    if options.clusters < 1:
        raise SPMMError(f"--clusters: {options.clusters} must be at least 1")
    if options.clusters > texels:
        raise SPMMError(
            f"--clusters: {options.clusters} clusters for {texels} texels; at most "
            "one cluster per texel"
        )
    if not 1 <= options.max_lobes <= 16:
        raise SPMMError(f"--max-lobes: {options.max_lobes} must be in 1…16")
    if options.lpca < 0 or options.lpca > 64:
        raise SPMMError(f"--lpca: {options.lpca} must be in 0…64")
    unknown = [f for f in options.families if f not in FAMILY_NAMES]
    if unknown or not options.families:
        raise SPMMError(
            f"--families: unknown {unknown or 'empty list'}; known: {', '.join(FAMILY_NAMES)}"
        )


def interpolation_matrix(dirs, fit_mask):
    """(N, N) matrix A: row i interpolates direction i from the fit directions (identity rows
    for fit directions), with the renderer's triangulation and hull policy."""
    from spmm.core.interpolation import direction_weights
    from spmm.core.triangulation import triangulate

    fit = np.flatnonzero(fit_mask)
    tri = triangulate(dirs[fit])
    ids, weights = direction_weights(dirs, tri)
    a = np.zeros((len(dirs), len(dirs)))
    for k in range(3):
        np.add.at(a, (np.arange(len(dirs)), fit[ids[:, k]]), weights[:, k])
    return a


class _ClusterLobes:
    """A cluster's lobe dictionary and every member's lobes (steps 3 and 4 of the fit).

    BLasso runs on the representatives; the atoms they choose (strongest first) form the
    dictionary, refined continuously on the representatives; every member is solved over it.
    Representatives may miss lobes that other members need, so the worst-fitted members become
    representatives of one more round (ADAPTIVE_ROUNDS), when they fit clearly worse than the
    representatives.
    """

    def __init__(self, flat, fit_pairs, design, atoms, wi, wo, refine_pairs, options):
        self.flat, self.fit_pairs, self.design, self.atoms = flat, fit_pairs, design, atoms
        self.wi, self.wo, self.refine_pairs, self.options = wi, wo, refine_pairs, options
        self.norms = np.linalg.norm(design, axis=0)
        self.chunk = SOLVE_CHUNK  # texels a chunk of the solve (spmm.core.fit_streamed sets it)

    def _targets(self, texels):
        return np.asarray(self.flat[texels][:, self.fit_pairs], np.float64)

    def _select(self, texels, chosen):
        for t in texels:
            grey = self._targets([t])[0].mean(axis=-1)
            # Lobe dictionaries are coherent: the Lasso path meets "average" atoms first and
            # drops them only later, so BLasso gets room for 2M + 2 atoms (measured on exact
            # texels: every true lobe found with 2M + 2, 7 of 62 texels with M); the texel
            # solve prunes to M.
            result = blasso(self.design, grey, max_atoms=2 * self.options.max_lobes + 2)
            active = result.active
            contribution = result.coefficients[active] * self.norms[active]
            for j, a in zip(active, contribution, strict=True):
                chosen[int(j)] = chosen.get(int(j), 0.0) + float(a)
        best = sorted(chosen, key=lambda j: -chosen[j])
        cap = DICTIONARY_PER_LOBE * self.options.max_lobes
        return [self.atoms.atom(j) for j in best[:cap]]

    def _solve(self, dictionary, members):
        """Every member's lobes over the dictionary. One QR of the (unit-column) design per
        cluster turns each texel's NNLS over the P fit pairs into one over k × k (the same
        minimiser: ‖Ax − b‖² = ‖Rx − Qᵀb‖² + ‖b‖² − ‖Qᵀb‖²), and the projections Qᵀb of a chunk
        of texels are one matrix product."""
        matrix = design_matrix(dictionary, self.wi, self.wo)
        solver = _QRSolver(matrix)
        solution, errors = {}, {}
        members = list(members)
        for start in range(0, len(members), self.chunk):
            chunk = members[start : start + self.chunk]
            targets = self._targets(chunk)  # (n, P, 3)
            projected = np.einsum("pk,npc->nkc", solver.q, targets)
            total = np.einsum("npc,npc->n", targets, targets)
            for i, t in enumerate(chunk):
                weights, residual = solver.solve(projected[i], total[i], self.options.max_lobes)
                used = np.flatnonzero(weights.sum(axis=1) > 0)[: self.options.max_lobes]
                solution[t] = (used, weights[used])
                errors[t] = residual / max(total[i], 1e-30)
        return solution, errors

    def fit(self, members, representatives):
        chosen = {}
        used = set(int(t) for t in representatives)
        dictionary = self._select(representatives, chosen)
        for round_ in range(ADAPTIVE_ROUNDS + 1):
            if self.options.refine and dictionary:
                pool = [t for t in members if t not in used]
                extra = np.random.default_rng(self.options.seed).permutation(pool)
                sample = sorted(used) + sorted(extra[: max(0, REFINE_TEXELS - len(used))])
                targets = self._targets(sample)[:, self.refine_pairs]
                dictionary, _ = refine_lobes(
                    dictionary, self.wi[self.refine_pairs], self.wo[self.refine_pairs], targets
                )
            dictionary = [half_exact_lobe(atom) for atom in dictionary]
            solution, errors = self._solve(dictionary, members)
            if round_ == ADAPTIVE_ROUNDS:
                break
            rep_error = max(errors[t] for t in used)
            worst = [t for t in sorted(errors, key=lambda t: -errors[t]) if t not in used]
            worst = [t for t in worst[: len(representatives)] if errors[t] > 4 * rep_error + 1e-8]
            if not worst:
                break
            used.update(int(t) for t in worst)
            dictionary = self._select(worst, chosen)
        return dictionary, solution


def _to_half_within(values, lower, upper):
    """float64 copies of values rounded to the nearest half, stepped one half ulp back inside
    [lower, upper] where rounding left the bounds."""
    h = np.asarray(values, np.float64).astype(np.float16)
    lo, hi = np.asarray(lower, np.float64), np.asarray(upper, np.float64)
    h = np.where(h.astype(np.float64) < lo, np.nextafter(h, np.float16(np.inf)), h)
    h = np.where(h.astype(np.float64) > hi, np.nextafter(h, np.float16(-np.inf)), h)
    return h.astype(np.float64)


def half_exact_lobe(atom):
    """The lobe with its parameters, normal and twist rounded to half precision, as the GPU
    format stores them (half-float payloads, Silva et al. 2012, section 3): the texels' weights
    are then solved for the lobes the renderer will evaluate, and packing the lobe table loses
    nothing. Sharp lobes (exponents near 10⁴) would otherwise move their peaks by the half
    rounding of their normals."""
    from spmm.core.lobes import FAMILIES

    name, params, normal, twist = atom
    family = FAMILIES[name]
    p = tuple(float(v) for v in _to_half_within(params, family.lower, family.upper))
    n = np.asarray(normal, np.float64).astype(np.float16).astype(np.float64)
    return (name, p, n, float(np.float16(twist)))


class _QRSolver:
    """Non-negative RGB weights over the columns of a design matrix A (P, k), for many targets,
    through A's thin QR (columns normalised first, as spmm.core.blasso.refit_nonnegative does)."""

    def __init__(self, matrix):
        self.norms = np.linalg.norm(matrix, axis=0)
        self.live = np.flatnonzero(self.norms > 0)
        self.k = matrix.shape[1]
        self.q, self.r = np.linalg.qr(matrix[:, self.live] / self.norms[self.live])

    def _nnls(self, columns, projected):
        x = np.zeros((len(columns), projected.shape[1]))
        for c in range(projected.shape[1]):
            x[:, c] = nnls(self.r[:, columns], projected[:, c])[0]
        return x

    def solve(self, projected, total, max_lobes):
        """(weights (k, 3), ‖Ax − b‖²) keeping the max_lobes columns that contribute most
        (relaxed-lasso style refit on the kept support). projected = Qᵀb (k', 3), total = ‖b‖²."""
        columns = np.arange(len(self.live))
        x = self._nnls(columns, projected)
        if np.count_nonzero(x.sum(axis=1)) > max_lobes:
            columns = np.sort(np.argsort(-x.sum(axis=1))[:max_lobes])
            x = self._nnls(columns, projected)
        fitted = self.r[:, columns] @ x
        residual = float(max(total - np.sum(projected**2), 0.0) + np.sum((fitted - projected) ** 2))
        weights = np.zeros((self.k, projected.shape[1]))
        weights[self.live[columns]] = x / self.norms[self.live[columns], None]
        return weights, residual


class _Stages:
    """Wall time of each named stage, in seconds, into options.timings."""

    def __init__(self, options):
        self.options, self.name, self.start = options, None, time.perf_counter()

    def __call__(self, name):
        now = time.perf_counter()
        if self.name:
            self.options.timings[self.name] = now - self.start
        self.name, self.start = name, now


def held_out_pairs(light_dirs, view_dirs, options):
    """(held-out lights, held-out views, the flat fit pairs l·V + v of neither)."""
    hold_l = holdout_mask(light_dirs, options.holdout, options.seed)
    hold_v = holdout_mask(view_dirs, options.holdout, options.seed + 1)
    return hold_l, hold_v, np.flatnonzero((~hold_l[:, None] & ~hold_v[None, :]).ravel())


def dictionary_key(options, light_dirs, view_dirs, fit_pairs):
    """What the dictionary's design matrix depends on (a pyramid's levels reuse it on a match)."""
    return (
        tuple(options.families),
        options.seed,
        np.asarray(light_dirs, np.float64).tobytes(),
        np.asarray(view_dirs, np.float64).tobytes(),
        fit_pairs.tobytes(),
    )


def lobe_pairs(light_dirs, view_dirs, fit_pairs, options):
    """(wi, wo) of the fit pairs and the sorted sample of them that the refinement fits."""
    n_v = len(view_dirs)
    wi, wo = light_dirs[fit_pairs // n_v], view_dirs[fit_pairs % n_v]
    rng = np.random.default_rng(options.seed)
    refine_pairs = np.sort(rng.choice(len(fit_pairs), min(REFINE_PAIRS, len(fit_pairs)), False))
    return wi, wo, refine_pairs


def fit_spmm(btf, options=None, dictionary=None):
    """(SPMMModel, fit context) for a BTF; the context feeds spmm.core.fit_report. Its
    "dictionary" entry may be passed back as `dictionary` to a fit with the same directions,
    families, seed and held-out split (the levels of a pyramid, spmm.core.pyramid): the candidate
    atoms and their design matrix are then reused, not rebuilt (about 2 s a fit)."""
    options = options or FitOptions()
    validate_btf(btf, options)
    start = time.perf_counter()
    stage = _Stages(options)
    h, w, n_l, n_v, _ = btf.abrdf.shape
    n = h * w
    flat = btf.abrdf.reshape(n, n_l * n_v, 3)
    hold_l, hold_v, fit_pairs = held_out_pairs(btf.light_dirs, btf.view_dirs, options)

    stage("clustering")
    features = clustering.texel_features(flat, fit_pairs, options.seed)
    labels = clustering.cluster_texels(features, options.clusters, options.seed)
    reps = clustering.representatives(features, labels, options.representatives, options.seed)
    clusters = int(labels.max()) + 1

    stage("dictionary")
    key = dictionary_key(options, btf.light_dirs, btf.view_dirs, fit_pairs)
    if dictionary is not None and dictionary[0] == key:
        _, atoms, design = dictionary
    else:
        atoms = candidate_atoms(families=options.families, seed=options.seed)
        design = atom_matrix(atoms, btf.light_dirs, btf.view_dirs, pairs=fit_pairs)

    stage("lobes")
    wi, wo, refine_pairs = lobe_pairs(btf.light_dirs, btf.view_dirs, fit_pairs, options)
    lobes = _ClusterLobes(flat, fit_pairs, design, atoms, wi, wo, refine_pairs, options)
    with progress_bar(clusters, "lobes per cluster", options.progress, unit="cluster") as bar:
        fitted = map_ordered(
            _cluster_lobes, (lobes, labels, reps), range(clusters), options.workers, bar
        )
    model = assemble_model(btf, (h, w), labels, fitted, options)

    stage("residual and LPCA")
    _fit_residual(model, flat, labels, options)
    stage(None)
    options.timings["total"] = time.perf_counter() - start
    return model, fit_context(hold_l, hold_v, fit_pairs, reps, (key, atoms, design))


def fit_context(hold_light, hold_view, fit_pairs, reps, dictionary):
    """What spmm.core.fit_report reads of a fit besides its model (fit_spmm's second result)."""
    return {
        "hold_light": hold_light,
        "hold_view": hold_view,
        "fit_pairs": fit_pairs,
        "representatives": {int(c): np.asarray(r).tolist() for c, r in reps.items()},
        "dictionary": dictionary,
    }


def assemble_model(btf, size, labels, fitted, options):
    """The SPMMModel of the clusters' (dictionary, solution) pairs, its residual tables zero."""
    h, w = size
    n, n_l, n_v = h * w, len(btf.light_dirs), len(btf.view_dirs)
    clusters = len(fitted)
    dictionaries = [d for d, _ in fitted]
    solutions = [s for _, s in fitted]
    texel_lobes = np.full((n, options.max_lobes), -1, np.int64)
    texel_weights = np.zeros((n, options.max_lobes, 3), np.float32)
    offset = 0
    for c in range(clusters):
        for t, (used, weights) in solutions[c].items():
            texel_lobes[t, : len(used)] = offset + used
            texel_weights[t, : len(used)] = weights
        offset += len(dictionaries[c])

    table = [a for d in dictionaries for a in d]
    params = np.full((len(table), MAX_PARAMETERS), np.nan)
    for j, (_, p, _, _) in enumerate(table):
        params[j, : len(p)] = p
    return SPMMModel(
        light_dirs=np.asarray(btf.light_dirs, np.float64),
        view_dirs=np.asarray(btf.view_dirs, np.float64),
        cluster=labels.reshape(h, w),
        lobe_family=np.array([FAMILY_NAMES.index(a[0]) for a in table], np.int64),
        lobe_params=params,
        lobe_normal=np.array([a[2] for a in table]).reshape(-1, 3),
        lobe_twist=np.array([a[3] for a in table], np.float64),
        lobe_cluster=np.concatenate([np.full(len(d), c) for c, d in enumerate(dictionaries)]),
        texel_lobes=texel_lobes.reshape(h, w, -1),
        texel_weights=texel_weights.reshape(h, w, options.max_lobes, 3),
        residual_mean=np.zeros((clusters, n_l, n_v, 3), np.float32),
        lpca_basis=np.zeros((clusters, options.lpca, n_l, n_v, 3), np.float32),
        lpca_coeff=np.zeros((h, w, options.lpca), np.float32),
    )


def _cluster_lobes(shared, c):
    """(dictionary, solution) of cluster c: one task of spmm.core.parallel.map_ordered."""
    lobes, labels, reps = shared
    return lobes.fit(np.flatnonzero(labels == c), reps[c])


def _fit_residual(model, flat, labels, options):
    """Mean residual per cluster and the LPCA of what remains, at every measured pair."""
    from spmm.core.spmm_model import lobe_table

    n_l, n_v = len(model.light_dirs), len(model.view_dirs)
    table = lobe_table(model).reshape(len(model.lobe_family), n_l * n_v)
    # float32 rows, filled in chunks: the largest cluster of a 256² material holds a few
    # thousand texels × L·V·3 values, and a 256² fit is to stay within 8 GB. The rows and the
    # LPCA's working copy, beside the BTF (spmm.io.memory_budget) and, with N workers, beside
    # the rows of the N − 1 largest other clusters (being worked on at the same time), all
    # checked before any cluster starts.
    row_bytes = 2 * n_l * n_v * 3 * 4  # a texel's float32 row and its working copy
    sizes = np.bincount(labels, minlength=model.cluster_count)
    by_size = np.argsort(-sizes, kind="stable")
    for c in range(model.cluster_count):
        others = [int(sizes[o]) for o in by_size if o != c][: max(1, options.workers) - 1]
        check_allocation(
            "fit",
            f"the residual rows of cluster {c} ({int(sizes[c])} texels)",
            int(sizes[c]) * row_bytes,
            held=flat.nbytes + sum(others) * row_bytes,
        )
    shared = (model, flat, labels, table, options)
    cluster_residuals(model, labels, options, _cluster_residual, shared)


def cluster_residuals(model, labels, options, task, shared):
    """Runs task(shared, c) → (mean (L·V·3,), basis (k, L·V·3), coefficients (n_c, k)) for every
    cluster c (in options.workers processes, with a progress bar) and stores them in model (the
    in-memory fit's step 7 and spmm.core.fit_streamed's)."""
    n_l, n_v = len(model.light_dirs), len(model.view_dirs)
    h, w = model.size
    coeff = model.lpca_coeff.reshape(h * w, -1)
    with progress_bar(
        model.cluster_count, "residual and LPCA", options.progress, unit="cluster"
    ) as bar:
        fitted = map_ordered(task, shared, range(model.cluster_count), options.workers, bar)
    for c, (mean, basis, coefficients) in enumerate(fitted):
        model.residual_mean[c] = mean.reshape(n_l, n_v, 3)
        k = basis.shape[0]
        model.lpca_basis[c, :k] = basis.reshape(k, n_l, n_v, 3)
        coeff[np.flatnonzero(labels == c), :k] = coefficients


def _cluster_residual(shared, c):
    """(mean residual (L·V·3,), LPCA basis (k, L·V·3), coefficients (n, k)) of cluster c: one
    task of spmm.core.parallel.map_ordered."""
    model, flat, labels, table, options = shared
    members = np.flatnonzero(labels == c)
    rows = np.empty((len(members), table.shape[1] * 3), np.float32)
    for start in range(0, len(members), SOLVE_CHUNK):
        part = members[start : start + SOLVE_CHUNK]
        value = np.asarray(flat[part], np.float32) - lobe_sum(model, part, table, np.float32)
        rows[start : start + len(part)] = value.reshape(len(part), -1)
    mean = rows.mean(axis=0, dtype=np.float64)
    rows -= mean.astype(np.float32)
    basis, coefficients = lpca(rows, options.lpca, options.seed)
    return mean, basis, coefficients
