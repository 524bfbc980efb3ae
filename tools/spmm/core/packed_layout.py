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

The prefiltered pyramid (issue 13, pack_pyramid): texels, lobes and lpca are atlases holding
every level (spmm.core.pyramid.atlas_rects), texels.r is the level-local cluster id, lobe indices
are global into one table that concatenates the levels' tables (level 0's first), and the
residual layers concatenate the levels (level k's cluster c from levels[k].residual_layer +
c·(1 + K_k)).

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
        h, w = self.atlas_size
        k = self.lpca_components
        return (PackedLevel(0, 0, 0, w, h, self.clusters, self.max_lobes, k, 0),)

    @property
    def size(self):
        """(height, width) of level 0, the material's texels (manifest.texels)."""
        level = self.pyramid[0]
        return level.height, level.width

    @property
    def atlas_size(self):
        """(height, width) of the texels / lobes / lpca atlases."""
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

    def residual_layer(self, cluster, k=0, level=0):
        """Layer index of cluster's mean (k = 0) or LPCA basis k (1…K_level) of a pyramid level
        (level-local cluster ids; cluster, k and level may be arrays)."""
        levels = self.pyramid
        base = np.array([lv.residual_layer for lv in levels], np.int64)[level]
        stride = 1 + np.array([lv.lpca_components for lv in levels], np.int64)[level]
        return base + np.asarray(cluster) * stride + k

    def lpca_coefficients(self):
        """(atlas H, atlas W, K) float32; level k's channels beyond its K_k are zero."""
        h, w = self.atlas_size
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


def pack_material(model, tier="full", clamp_half=False, *, lpca_limit=None, report=None, label=""):
    """(PackedMaterial, HalfReport) of an SPMMModel at a quality tier (TIERS), one level (the
    levels field holds it). lpca_limit caps K further (a pyramid level's K ≤ level 0's);
    report collects the half conversions of several calls; label prefixes the model's name in
    errors and half reports ("level 2 " in a pyramid)."""
    if tier not in TIERS:
        raise SPMMError(f"--quality: unknown tier {tier!r}; known: {', '.join(TIERS)}")
    mode, lpca_cap, lobe_cap = TIERS[tier]
    h, w = model.size
    c = model.cluster_count
    j = len(model.lobe_family)
    if c > MAX_CLUSTERS:
        raise SPMMError(
            f"{label}model: {c} clusters; at most {MAX_CLUSTERS} can be packed (1-byte ids)"
        )
    if j > MAX_TABLE_LOBES:
        raise SPMMError(
            f"{label}model: {j} lobes in the table; at most {MAX_TABLE_LOBES} (2-byte ids)"
        )
    model.check()
    report = HalfReport() if report is None else report
    k = model.lpca_components if mode == "lpca" else 0
    for cap in (lpca_cap, lpca_limit):
        if cap is not None:
            k = min(k, cap)
    idx, weights = _order_lobes(model)
    m = idx.shape[-1] if lobe_cap is None else min(idx.shape[-1], lobe_cap)
    idx, weights = idx[..., :m], weights[..., :m, :]
    count = np.count_nonzero(idx >= 0, axis=-1)

    texels = np.stack([model.cluster, count], axis=-1).astype(np.uint8)
    w_half, _ = to_half(
        np.where(idx[..., None] >= 0, weights, 0.0), f"{label}texel_weights", report, clamp_half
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
    table, _ = to_half(entries, f"{label}lobe table", report, clamp_half)
    table = table.reshape(rows, TABLE_WIDTH, 4)

    if mode == "lpca" and k == 0:
        mode = "mean"
    residual = None
    if mode != "none":
        layers = np.zeros((c, 1 + k, len(model.light_dirs), len(model.view_dirs), 3))
        layers[:, 0] = model.residual_mean
        layers[:, 1:] = model.lpca_basis[:, :k]
        flat = layers.reshape(-1, *layers.shape[2:])
        residual, _ = to_half(flat, f"{label}residual", report, clamp_half)

    lpca = None
    if k:
        coeff = np.zeros((h, w, -(-k // 4) * 4))
        coeff[..., :k] = model.lpca_coeff[..., :k]
        half, _ = to_half(coeff, f"{label}lpca_coeff", report, clamp_half)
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
        levels=(PackedLevel(0, 0, 0, w, h, c, m, k, 0),),
    )
    return packed, report


def pack_pyramid(models, tier="full", clamp_half=False):
    """(PackedMaterial, HalfReport) of the levels of a prefiltered pyramid (models[k] fitted
    on the BTF box-filtered 2^k × 2^k; spmm.core.pyramid), each packed at the tier (a level's K
    at most the tier's cap and level 0's K), laid out as docs/format.md says: texels, lobes and
    lpca atlases (spmm.core.pyramid.atlas_rects, zero outside the levels), one lobe table with
    level 0's lobes first, the residual layers of the levels one after the other. One model
    gives exactly pack_material's arrays."""
    from spmm.core.pyramid import atlas_rects

    models = list(models)
    report = HalfReport()
    base, _ = pack_material(models[0], tier, clamp_half, report=report)
    if len(models) == 1:
        return base, report
    h, w = base.size
    rects, (atlas_w, atlas_h) = atlas_rects(w, h, len(models))
    parts = [base]
    for k, model in enumerate(models[1:], start=1):
        label = f"level {k} "
        expected = (h >> k, w >> k)
        if model.size != expected:
            raise SPMMError(
                f"{label}model: {model.size[1]}×{model.size[0]} texels, expected "
                f"{expected[1]}×{expected[0]} (level 0 halved {k} times)"
            )
        if not np.array_equal(model.light_dirs, models[0].light_dirs) or not np.array_equal(
            model.view_dirs, models[0].view_dirs
        ):
            raise SPMMError(f"{label}model: its directions differ from level 0's")
        part, _ = pack_material(
            model, tier, clamp_half, lpca_limit=base.lpca_components, report=report, label=label
        )
        if part.max_lobes > base.max_lobes:
            raise SPMMError(
                f"{label}model: {part.max_lobes} lobes per texel, more than level 0's "
                f"{base.max_lobes} (the lobes atlas has level 0's layers)"
            )
        parts.append(part)

    m = base.max_lobes
    texels = np.zeros((atlas_h, atlas_w, 2), np.uint8)
    lobes = np.zeros((m, atlas_h, atlas_w, 4), np.uint16)
    lpca = (
        None if base.lpca is None else np.zeros((len(base.lpca), atlas_h, atlas_w, 4), np.float16)
    )
    levels, offset, layer, residuals, entries = [], 0, 0, [], []
    for k, (part, (x, y, lw, lh)) in enumerate(zip(parts, rects, strict=True)):
        texels[y : y + lh, x : x + lw] = part.texels
        slots = part.lobes.copy()
        slots[..., 3] += np.uint16(offset)  # global indices into the concatenated table
        slots[..., 3] = np.where(
            np.arange(len(slots))[:, None, None] < part.texels[..., 1], slots[..., 3], 0
        )
        lobes[: part.max_lobes, y : y + lh, x : x + lw] = slots
        if part.lpca is not None:
            lpca[: len(part.lpca), y : y + lh, x : x + lw] = part.lpca
        table = part.lobe_table.reshape(-1, TEXELS_PER_LOBE, 4)[: part.lobe_count]
        entries.append(table)
        levels.append(
            PackedLevel(k, x, y, lw, lh, part.clusters, part.max_lobes, part.lpca_components, layer)
        )
        if base.residual is not None:
            residuals.append(part.residual)
        layer += part.clusters * (1 + part.lpca_components)
        offset += part.lobe_count
    if offset > MAX_TABLE_LOBES:
        raise SPMMError(
            f"pyramid: {offset} lobes in the levels' tables; at most {MAX_TABLE_LOBES} (2-byte ids)"
        )
    rows = max(1, -(-offset // LOBES_PER_ROW))
    table = np.zeros((rows * LOBES_PER_ROW, TEXELS_PER_LOBE, 4), np.float16)
    table[:offset] = np.concatenate(entries)
    families = sorted({FAMILY_NAMES.index(f) for part in parts for f in part.families})
    packed = PackedMaterial(
        texels=texels,
        lobes=lobes,
        lobe_table=table.reshape(rows, TABLE_WIDTH, 4),
        residual=None if base.residual is None else np.concatenate(residuals),
        lpca=lpca,
        lobe_count=offset,
        clusters=base.clusters,
        lpca_components=base.lpca_components,
        residual_mode=base.residual_mode,
        families=tuple(FAMILY_NAMES[f] for f in families),
        levels=tuple(levels),
    )
    return packed, report


def measured_values(material, light_dirs, view_dirs, texels):
    """(n, L·V, 3) values of the packed material at every measured (light, view) pair for flat
    texel indices `texels`: lobes from the half-precision table, residual layers as stored (at a
    measured pair the interpolation weights are those of the pair itself). Not clamped."""
    from spmm.core.lobes import FAMILIES, evaluate_lobe

    _, w = material.size  # flat indices of level 0 (at the atlas origin)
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
