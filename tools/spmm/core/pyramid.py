"""The prefiltered SPMM pyramid (issue 13; docs/fit.md, docs/format.md).

Level k is the BTF box-filtered 2^k × 2^k in space: each of its texels is the mean of the
2^k × 2^k level-0 texels it covers. Filtering the measured reflectance, not the SPMM's
parameters, is the right prefilter (lobes and residual are nonlinear in their parameters), and
the same fitter (spmm.core.fit_spmm) turns each level into an SPMM of its own, as NeuMIP
(Kuznetsov et al. 2021) keeps one learned level per mip. Coarse levels have 4× fewer texels a
step and less variation within them, so they get fewer clusters, lobes and LPCA components
(level_options): issue 13's "model only what a scene requires", and its cost bound of +35 % fit
time and +40 % bytes over level 0 alone.
"""

import time
from dataclasses import dataclass, replace

import numpy as np

from spmm.constants import MAX_LEVELS
from spmm.core.btf import BTF
from spmm.errors import SPMMError


def level_count(width, height):
    """L, the number of levels: the largest count such that width and height are divisible by
    2^(L−1) and the coarsest level is at least 1 × 1, at most MAX_LEVELS (schemas/constants.json).
    Odd sizes and 1 × N give 1 (no pyramid)."""
    if width < 1 or height < 1:
        raise SPMMError(f"pyramid: a {width}×{height} material has no texels")
    count = 1
    while count < MAX_LEVELS and width % (2**count) == 0 and height % (2**count) == 0:
        count += 1
    return count


def atlas_rects(width, height, count):
    """((x, y, width, height) per level, (atlas width, atlas height)) of the texel atlases:
    level 0 at (0, 0), level k ≥ 1 at x = W, y = Σ_{i=1}^{k−1} (H >> i), a right-hand column of
    width W/2 (docs/format.md)."""
    rects, y = [(0, 0, width, height)], 0
    for k in range(1, count):
        rects.append((width, y, width >> k, height >> k))
        y += height >> k
    atlas = (width + width // 2, height) if count > 1 else (width, height)
    return rects, atlas


def box_filter(btf):
    """The BTF box-filtered 2 × 2 in space: (H/2, W/2) texels, each the mean of the four it
    covers (accumulated in float64, stored in the input's dtype). Two level-0 rows at a time,
    so a memory-mapped BTF is read once and never held whole. Applied k times it is the
    2^k × 2^k box filter (a mean of means of equal counts)."""
    h, w = btf.size
    if h % 2 or w % 2:
        raise SPMMError(f"pyramid: a {w}×{h} BTF cannot be box-filtered 2 × 2 (odd size)")
    a = btf.abrdf
    rest = a.shape[2:]
    dtype = a.dtype if a.dtype in (np.float16, np.float32) else np.float32
    out = np.empty((h // 2, w // 2, *rest), dtype)
    for y in range(h // 2):
        rows = np.asarray(a[2 * y : 2 * y + 2], np.float64)
        out[y] = rows.reshape(2, w // 2, 2, *rest).mean(axis=(0, 2))
    meta = {**btf.meta, "pyramid_filter": "box 2x2"}
    return BTF(out, btf.light_dirs, btf.view_dirs, meta)


def level_options(options, level, size):
    """The fit options of pyramid level `level` (size (h, w)) from level 0's: clusters
    C >> 2k (texels shrink 4× a level, so the texels per cluster stay about the same), at most
    M − k lobes and K >> k LPCA components, each at least what a fit needs (1 cluster, 1 lobe,
    0 components) and clusters at most the level's texels; no continuous refinement. Level 0
    keeps its options.

    Why no refinement: its least squares cost about the same whatever the texel count and are
    most of a coarse level's lobe time (the demo weave's level 1 with one cluster: 20 s of a
    23 s fit, 3 s without), and at coarse levels the mean residual and LPCA carry what the
    sampled atoms miss (denim's level 1: 33.6 dB refined, 33.9 dB not; docs/fit.md). Each
    cluster's residual layers are most of the bytes, hence C >> 2k and K >> k."""
    if level == 0:
        return options
    h, w = size
    return replace(
        options,
        clusters=max(1, min(options.clusters >> (2 * level), h * w)),
        max_lobes=max(1, options.max_lobes - level),
        lpca=options.lpca >> level,
        refine=False,
        timings={},
    )


@dataclass
class FittedLevel:
    """One fitted level: its number, filtered BTF, model, fit context and options, the fit
    report against its filtered BTF (spmm.core.fit_report: report, texel_error, pair_error)
    and the wall time of its fit in seconds."""

    level: int
    btf: BTF
    model: object
    context: dict
    options: object
    report: tuple
    seconds: float


def check_levels(levels, size):
    """The level count to fit: `levels` (None: all that level_count allows), refused with the
    --levels option named when it is below 1 or above what the size allows."""
    h, w = size
    allowed = level_count(w, h)
    if levels is None:
        return allowed
    if not 1 <= levels <= allowed:
        raise SPMMError(
            f"--levels: {levels}; a {w}×{h} material allows 1…{allowed} (its sides must be "
            f"divisible by 2^(levels − 1))"
        )
    return levels


def fit_pyramid(btf, options, levels=None, on_level=None, keep_btf=False):
    """[FittedLevel] for levels 0 … L−1 (L = check_levels(levels)). Each level is fitted by
    fit_spmm on the box filter of the previous one, with level_options, and reported against
    its filtered BTF; the dictionary of candidate atoms and its design matrix are built once
    (they depend only on the directions, the families and the seed, not on the texels).
    on_level(FittedLevel) is called as each level is done (progress lines). Filtered BTFs are
    dropped after their level's report unless keep_btf (level 0's is the caller's anyway)."""
    from spmm.core.fit_report import fit_report
    from spmm.core.fit_spmm import fit_spmm

    count = check_levels(levels, btf.size)
    out, current, dictionary = [], btf, None
    for k in range(count):
        if k:
            current = box_filter(current)
        level_opts = level_options(options, k, current.size)
        start = time.perf_counter()
        model, context = fit_spmm(current, level_opts, dictionary=dictionary)
        seconds = time.perf_counter() - start
        dictionary = context["dictionary"]
        report = fit_report(current, model, context, level_opts)
        fitted = FittedLevel(k, current, model, context, level_opts, report, seconds)
        if on_level:
            on_level(fitted)
        if k and not keep_btf:
            fitted.btf = None
        out.append(fitted)
    return out


def pyramid_report(fitted):
    """The fit report's "pyramid" list: per level its size, schedule, fit time and the PSNR /
    RMSE of its full reconstruction against its own filtered BTF (measured and held-out
    pairs), plus every reconstruction level's figures without the per-cluster lists (for the
    tier the pack ships, spmm.io.packed_writer)."""
    out = []
    for f in fitted:
        report = f.report[0]
        h, w = f.model.size
        levels = {
            name: {
                "bytes": entry["bytes"],
                **{
                    src: {"rmse": entry[src]["rmse"], "psnr_db": entry[src]["psnr_db"]}
                    for src in ("measured", "held_out")
                    if src in entry
                },
            }
            for name, entry in report["levels"].items()
        }
        full = levels[list(levels)[-1]]
        out.append(
            {
                "level": f.level,
                "width": w,
                "height": h,
                "clusters": f.model.cluster_count,
                "max_lobes": f.options.max_lobes,
                "lpca": f.model.lpca_components,
                "lobe_table_size": len(f.model.lobe_family),
                "fit_time_s": f.seconds,
                **{src: full[src] for src in ("measured", "held_out") if src in full},
                "levels": levels,
            }
        )
    return out
