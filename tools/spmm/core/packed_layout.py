"""The GPU form of an SPMM: what the packed textures hold, as numpy arrays.

Layout (Silva et al. 2012, section 3: cluster ids in one byte, lobe indices in two bytes, every
float payload in half precision, a per-texel lobe count):

- texels (H, W, 2) uint8: cluster id, lobe count m_x.
- lobes (M, H, W, 4) uint16, M array layers: per texel and lobe slot j < m_x the RGB weight as
  half-float bits and the lobe's index in the table (8 bytes a lobe: 2 for the index, 6 for the
  weights). Slots are ordered strongest first, so a renderer that keeps n < M lobes drops the
  weakest.
- lobe_table (rows, TABLE_WIDTH, 4) float16: lobe j in texels (2·(j mod 128), j div 128) and the
  one after (TABLE_WIDTH = 256, 2 texels a lobe, 128 lobes a row: schemas/constants.json):
  (family id, p0, p1, p2) and (n_x, n_y, n_z, twist). Unused parameters are 0.
- residual (C·(1 + K), L, V, 3) float16, array layers of L rows × V columns: layer c·(1 + K) is
  cluster c's mean residual ε̄_c, layer c·(1 + K) + k its k-th LPCA basis function E_{c,k}.
- lpca (⌈K/4⌉, H, W, 4) float16: per texel the LPCA coefficient a_{x,k} in layer k div 4,
  channel k mod 4 (absent when K = 0).
The residual texture is absent when the tier ships no residual.

Quality tiers choose at pack time what ships (TIERS); the renderer may use less (spmm.core.
evaluate.Knobs).
"""

from dataclasses import dataclass

import numpy as np

from spmm.constants import LOBES_PER_ROW, MAX_TABLE_LOBES, TABLE_WIDTH, TEXELS_PER_LOBE
from spmm.core.half import HalfReport, to_half
from spmm.core.spmm_model import FAMILY_NAMES, MAX_PARAMETERS, lobe_table
from spmm.errors import SPMMError

# TABLE_WIDTH (texels a row of the lobe table), TEXELS_PER_LOBE, LOBES_PER_ROW and
# MAX_TABLE_LOBES (indices are 2 bytes) come from schemas/constants.json, as the viewer's do.
MAX_CLUSTERS = 255  # cluster ids are 1 byte

# Quality tier → (residual mode, LPCA components at most, lobes per texel at most); None keeps
# what the model has. Sizes and errors of each are in the fit report and the pack's output.
TIERS = {
    "full": ("lpca", None, None),
    "high": ("lpca", 2, None),
    "medium": ("mean", 0, None),
    "low": ("none", 0, 2),
}
RESIDUAL_MODES = ("none", "mean", "lpca")


@dataclass(frozen=True)
class PackedLevel:
    """One level of the prefiltered pyramid (issue 13, docs/format.md): its rectangle in the
    texels / lobes / lpca atlases, its cluster count, lobes per texel at most, LPCA components
    and the residual layer of its cluster 0."""

    level: int
    x: int
    y: int
    width: int
    height: int
    clusters: int
    max_lobes: int
    lpca_components: int
    residual_layer: int


@dataclass
class PackedMaterial:
    texels: np.ndarray  # (H, W, 2) uint8
    lobes: np.ndarray  # (M, H, W, 4) uint16
    lobe_table: np.ndarray  # (rows, TABLE_WIDTH, 4) float16
    residual: np.ndarray | None  # (C·(1+K), L, V, 3) float16; None when the mode is "none"
    lpca: np.ndarray | None  # (⌈K/4⌉, H, W, 4) float16
    lobe_count: int  # J, lobes in the table
    clusters: int
    lpca_components: int  # K
    residual_mode: str
    families: tuple  # names of the families present in the table
    levels: tuple = ()  # PackedLevel per pyramid level; () is one level, the whole atlas

    @property
    def pyramid(self):
        """The levels, level 0 first; one level covering the atlas when none were given."""
        if self.levels:
            return self.levels
        h, w = self.size
        k = self.lpca_components
        return (PackedLevel(0, 0, 0, w, h, self.clusters, self.max_lobes, k, 0),)

    @property
    def size(self):
        return self.texels.shape[:2]

    @property
    def max_lobes(self):
        return self.lobes.shape[0]

    def lobe_weights(self):
        """(M, H, W, 3) float32 weights decoded from their half bits."""
        return np.ascontiguousarray(self.lobes[..., :3]).view(np.float16).astype(np.float32)

    def lobe_indices(self):
        return self.lobes[..., 3].astype(np.int64)

    def table_entry(self, index):
        """(family (…,), params (…, 3), normal (…, 3), twist (…,)) of lobe indices (…)."""
        index = np.asarray(index, np.int64)
        row, col = index // LOBES_PER_ROW, TEXELS_PER_LOBE * (index % LOBES_PER_ROW)
        a = self.lobe_table[row, col].astype(np.float64)
        b = self.lobe_table[row, col + 1].astype(np.float64)
        return np.rint(a[..., 0]).astype(np.int64), a[..., 1:4], b[..., :3], b[..., 3]

    def residual_layer(self, cluster, k=0):
        """Layer index of cluster's mean (k = 0) or LPCA basis k (1…K)."""
        return cluster * (1 + self.lpca_components) + k

    def lpca_coefficients(self):
        """(H, W, K) float32."""
        h, w = self.size
        if self.lpca is None:
            return np.zeros((h, w, 0), np.float32)
        flat = self.lpca.transpose(1, 2, 0, 3).reshape(h, w, -1)
        return flat[..., : self.lpca_components].astype(np.float32)


def _order_lobes(model):
    """(H, W, M) lobe indices and (H, W, M, 3) weights, strongest first (weight sum × the lobe's
    norm over the measured pairs), −1 / 0 past each texel's count."""
    table = lobe_table(model).reshape(len(model.lobe_family), -1)
    norms = np.linalg.norm(table, axis=1)
    idx = model.texel_lobes
    weights = model.texel_weights.astype(np.float64)
    energy = np.where(idx >= 0, weights.sum(-1) * norms[np.maximum(idx, 0)], -1.0)
    order = np.argsort(-energy, axis=-1, kind="stable")
    idx = np.take_along_axis(idx, order, -1)
    weights = np.take_along_axis(weights, order[..., None], -2)
    return idx, weights


def pack_material(model, tier="full", clamp_half=False):
    """(PackedMaterial, HalfReport) of an SPMMModel at a quality tier (TIERS)."""
    if tier not in TIERS:
        raise SPMMError(f"--quality: unknown tier {tier!r}; known: {', '.join(TIERS)}")
    mode, lpca_cap, lobe_cap = TIERS[tier]
    h, w = model.size
    c = model.cluster_count
    j = len(model.lobe_family)
    if c > MAX_CLUSTERS:
        raise SPMMError(f"model: {c} clusters; at most {MAX_CLUSTERS} can be packed (1-byte ids)")
    if j > MAX_TABLE_LOBES:
        raise SPMMError(f"model: {j} lobes in the table; at most {MAX_TABLE_LOBES} (2-byte ids)")
    model.check()
    report = HalfReport()
    k = model.lpca_components if mode == "lpca" else 0
    if lpca_cap is not None:
        k = min(k, lpca_cap)
    idx, weights = _order_lobes(model)
    m = idx.shape[-1] if lobe_cap is None else min(idx.shape[-1], lobe_cap)
    idx, weights = idx[..., :m], weights[..., :m, :]
    count = np.count_nonzero(idx >= 0, axis=-1)

    texels = np.stack([model.cluster, count], axis=-1).astype(np.uint8)
    w_half, _ = to_half(
        np.where(idx[..., None] >= 0, weights, 0.0), "texel_weights", report, clamp_half
    )
    lobes = np.zeros((m, h, w, 4), np.uint16)
    lobes[..., :3] = np.moveaxis(w_half.view(np.uint16), 2, 0)
    lobes[..., 3] = np.moveaxis(np.maximum(idx, 0), 2, 0)

    rows = max(1, -(-j // LOBES_PER_ROW))
    entries = np.zeros((rows * LOBES_PER_ROW, TEXELS_PER_LOBE, 4))
    entries[:j, 0, 0] = model.lobe_family
    params = np.nan_to_num(model.lobe_params[:, :MAX_PARAMETERS], nan=0.0)
    entries[:j, 0, 1 : 1 + params.shape[1]] = params[:, :3]
    entries[:j, 1, :3] = model.lobe_normal
    entries[:j, 1, 3] = model.lobe_twist
    table, _ = to_half(entries, "lobe table", report, clamp_half)
    table = table.reshape(rows, TABLE_WIDTH, 4)

    if mode == "lpca" and k == 0:
        mode = "mean"
    residual = None
    if mode != "none":
        layers = np.zeros((c, 1 + k, len(model.light_dirs), len(model.view_dirs), 3))
        layers[:, 0] = model.residual_mean
        layers[:, 1:] = model.lpca_basis[:, :k]
        flat = layers.reshape(-1, *layers.shape[2:])
        residual, _ = to_half(flat, "residual", report, clamp_half)

    lpca = None
    if k:
        coeff = np.zeros((h, w, -(-k // 4) * 4))
        coeff[..., :k] = model.lpca_coeff[..., :k]
        half, _ = to_half(coeff, "lpca_coeff", report, clamp_half)
        lpca = np.ascontiguousarray(half.reshape(h, w, -1, 4).transpose(2, 0, 1, 3))
    present = sorted(set(model.lobe_family[idx[idx >= 0]].tolist()))
    packed = PackedMaterial(
        texels=texels,
        lobes=lobes,
        lobe_table=table,
        residual=residual,
        lpca=lpca,
        lobe_count=j,
        clusters=c,
        lpca_components=k,
        residual_mode=mode,
        families=tuple(FAMILY_NAMES[f] for f in present),
    )
    return packed, report


def measured_values(material, light_dirs, view_dirs, texels):
    """(n, L·V, 3) values of the packed material at every measured (light, view) pair for flat
    texel indices `texels`: lobes from the half-precision table, residual layers as stored (at a
    measured pair the interpolation weights are those of the pair itself). Not clamped."""
    from spmm.core.lobes import FAMILIES, evaluate_lobe

    _, w = material.size
    y, x = np.divmod(np.asarray(texels, np.int64), w)
    wi = np.asarray(light_dirs, np.float64)[:, None, :]
    wo = np.asarray(view_dirs, np.float64)[None, :, :]
    used = np.unique(material.lobe_indices()[:, y, x])
    values = {}
    for j in used:
        family, params, normal, twist = material.table_entry(j)
        name = FAMILY_NAMES[int(family)]
        n = len(FAMILIES[name].parameter_names)
        values[int(j)] = evaluate_lobe(name, tuple(params[:n]), normal, twist, wi, wo).ravel()
    out = np.zeros((len(y), wi.shape[0] * wo.shape[1], 3))
    count = material.texels[y, x, 1]
    weights = material.lobe_weights()
    indices = material.lobe_indices()
    for j in range(material.max_lobes):
        for t in np.flatnonzero(count > j):
            out[t] += values[int(indices[j, y[t], x[t]])][:, None] * weights[j, y[t], x[t]]
    if material.residual is not None:
        cluster = material.texels[y, x, 0].astype(np.int64)
        table = material.residual.astype(np.float64).reshape(material.residual.shape[0], -1, 3)
        out += table[material.residual_layer(cluster)]
        coeff = material.lpca_coefficients()[y, x]
        for k in range(material.lpca_components):
            out += coeff[:, k, None, None] * table[material.residual_layer(cluster, k + 1)]
    return out
