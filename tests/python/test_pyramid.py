"""The prefiltered SPMM pyramid (issue 13, spmm.core.pyramid): the level count, the atlas layout,
the 2 × 2 box filter, the per-level schedule, and fitted pyramids of materials whose filtered
levels are known exactly (a constant material, a two-texel checker)."""

import numpy as np
import pytest

from spmm.constants import MAX_LEVELS
from spmm.core.btf import BTF
from spmm.core.fit_spmm import FitOptions
from spmm.core.pyramid import (
    atlas_rects,
    box_filter,
    check_levels,
    fit_pyramid,
    level_count,
    level_options,
    pyramid_report,
)
from spmm.core.spmm_model import reconstruct
from spmm.errors import SPMMError

# Small, quick fits: two families, no refinement (level_options turns it off above level 0).
FAST = FitOptions(
    clusters=2,
    max_lobes=2,
    lpca=2,
    families=("lambertian", "blinn_phong"),
    refine=False,
    progress=False,
)


def trailing_zeros(n):
    return (n & -n).bit_length() - 1


@pytest.mark.parametrize(
    ("width", "height"),
    [(1, 1), (1, 64), (64, 1), (3, 8), (8, 5), (6, 4), (12, 12), (16, 16), (256, 256), (400, 400)],
)
def test_level_count_halves_while_both_sides_stay_whole(width, height):
    count = level_count(width, height)
    # The rule of docs/fit.md, independently: one level, plus one for each halving that keeps
    # both sides whole, at most MAX_LEVELS.
    assert count == min(MAX_LEVELS, 1 + min(trailing_zeros(width), trailing_zeros(height)))
    for k in range(count):
        assert (width >> k) << k == width and (height >> k) << k == height  # whole sides
        assert width >> k >= 1 and height >> k >= 1


def test_level_count_of_odd_sizes_and_single_rows_is_one_and_the_cap_holds():
    assert level_count(15, 16) == level_count(16, 15) == level_count(1, 1024) == 1
    assert level_count(16, 16) == 5 and level_count(32, 8) == 4  # 16 → 1 × 1, 8 → 1 row
    side = 2 ** (MAX_LEVELS + 2)
    assert level_count(side, side) == MAX_LEVELS
    with pytest.raises(SPMMError, match="0×4 material has no texels"):
        level_count(0, 4)


@pytest.mark.parametrize(("width", "height"), [(16, 16), (32, 8), (8, 32), (12, 4), (6, 6)])
def test_atlas_rects_lie_where_docs_format_says_without_overlap(width, height):
    count = level_count(width, height)
    rects, (atlas_w, atlas_h) = atlas_rects(width, height, count)
    assert len(rects) == count and rects[0] == (0, 0, width, height)
    cover = np.zeros((atlas_h, atlas_w), np.int64)
    for k, (x, y, w, h) in enumerate(rects):
        assert (w, h) == (width >> k, height >> k)
        if k:  # the right-hand column: x = W, y = Σ_{i=1}^{k−1} H >> i
            assert x == width and y == sum(height >> i for i in range(1, k))
        assert 0 <= x and x + w <= atlas_w and 0 <= y and y + h <= atlas_h  # inside
        cover[y : y + h, x : x + w] += 1
    assert cover.max() == 1  # no texel belongs to two levels
    assert cover.sum() == sum(w * h for *_, w, h in rects)
    assert (atlas_w, atlas_h) == ((width + width // 2, height) if count > 1 else (width, height))


def test_one_level_is_the_material_alone():
    assert atlas_rects(16, 16, 1) == ([(0, 0, 16, 16)], (16, 16))


def test_box_filter_is_the_exact_mean_of_each_2_by_2_block(bonn, rng):
    values = rng.random((4, 6, 3, 2, 3)).astype(np.float32)
    btf = BTF(values, bonn[:3], bonn[:2], {"preset": "random"})
    half = box_filter(btf)
    assert half.abrdf.shape == (2, 3, 3, 2, 3) and half.abrdf.dtype == np.float32
    v = values.astype(np.float64)
    for y in range(2):
        for x in range(3):
            block = [v[2 * y + i, 2 * x + j] for i in (0, 1) for j in (0, 1)]
            expected = ((block[0] + block[1]) + (block[2] + block[3])) / 4
            np.testing.assert_allclose(half.abrdf[y, x], expected, rtol=6e-8, atol=0)
    assert half.meta["preset"] == "random" and half.meta["pyramid_filter"] == "box 2x2"
    # Twice is the 4 × 4 box filter (a mean of means of equal counts).
    square = BTF(values[:, :4], btf.light_dirs, btf.view_dirs, {})
    twice = box_filter(box_filter(square)).abrdf
    np.testing.assert_allclose(twice[0, 0], v[:, :4].mean(axis=(0, 1)), rtol=1e-6)


def test_box_filter_refuses_an_odd_size(bonn):
    btf = BTF(np.zeros((3, 4, 2, 2, 3), np.float32), bonn[:2], bonn[:2], {})
    with pytest.raises(SPMMError, match=r"4×3 BTF cannot be box-filtered 2 × 2 \(odd size\)"):
        box_filter(btf)


def test_level_options_give_each_level_what_its_texels_need():
    options = FitOptions(clusters=32, max_lobes=4, lpca=4, seed=7, holdout=0.2, progress=False)
    assert level_options(options, 0, (64, 64)) is options  # level 0 keeps its options
    for k in range(1, 6):
        size = (64 >> k, 64 >> k)
        got = level_options(options, k, size)
        # docs/fit.md: C >> 2k clusters (at least 1, at most the texels), M − k lobes (at
        # least 1), K >> k LPCA components, no refinement; the rest as level 0.
        assert got.clusters == max(1, min(32 >> (2 * k), size[0] * size[1]))
        assert got.max_lobes == max(1, 4 - k) and got.lpca == 4 >> k and not got.refine
        assert (got.seed, got.holdout, got.families) == (7, 0.2, options.families)
    assert [level_options(options, k, (64, 64)).clusters for k in range(1, 4)] == [8, 2, 1]
    assert level_options(options, 1, (1, 2)).clusters == 2  # capped by the level's 2 texels
    assert options.clusters == 32 and options.refine  # level 0's options are not changed


def test_check_levels_names_the_option_and_the_allowed_range():
    assert check_levels(None, (16, 16)) == 5 and check_levels(2, (16, 16)) == 2
    for bad in (0, -1, 6):
        with pytest.raises(SPMMError, match=rf"--levels: {bad}; a 16×16 material allows 1…5"):
            check_levels(bad, (16, 16))


def psnr(got, reference):
    rmse = np.sqrt(np.mean((got - reference) ** 2))
    return 20 * np.log10(reference.max() / rmse) if rmse else np.inf


@pytest.fixture(scope="module")
def constant_pyramid(weave):
    """A 4 × 4 material whose every texel is the weave's texel (1, 2), fitted with the
    pyramid."""
    abrdf = np.broadcast_to(weave.abrdf[1, 2], (4, 4, *weave.abrdf.shape[2:])).copy()
    btf = BTF(abrdf, weave.light_dirs, weave.view_dirs, {})
    return abrdf[0, 0].astype(np.float64), fit_pyramid(btf, FAST, keep_btf=True)


def test_a_constant_material_stays_constant_at_every_level(constant_pyramid):
    value, fitted = constant_pyramid
    assert [f.model.size for f in fitted] == [(4, 4), (2, 2), (1, 1)]
    for f in fitted:
        # The filtered BTF of a constant is that constant, exactly (means of equal values).
        assert np.array_equal(f.btf.abrdf, np.broadcast_to(value, f.btf.abrdf.shape))
        got = reconstruct(f.model)
        # Every texel reconstructs the same ABRDF (one cluster's fit, whatever the texel) …
        assert np.abs(got - got[0, 0]).max() <= 1e-7 * value.max()
        # … and that is the constant, as close as the full fit gets: the mean residual holds
        # what the lobes miss at every measured pair (bound: float32 rounding of the tables).
        assert np.abs(got[0, 0] - value).max() <= 1e-6 * value.max(), f.level


def test_a_two_texel_checker_filters_to_the_mean_of_its_texels(weave):
    a, b = weave.abrdf[0, 0], weave.abrdf[3, 5]
    assert psnr(a.astype(np.float64), b.astype(np.float64)) < 30  # two distinct texels
    abrdf = np.stack([np.stack([a, b]), np.stack([b, a])])  # a b / b a
    btf = BTF(abrdf, weave.light_dirs, weave.view_dirs, {})
    fitted = fit_pyramid(btf, FAST, keep_btf=True)
    assert len(fitted) == 2 and fitted[1].model.size == (1, 1)
    mean = (a.astype(np.float64) + b) / 2
    np.testing.assert_allclose(fitted[1].btf.abrdf[0, 0], mean, rtol=6e-8, atol=0)
    got = reconstruct(fitted[1].model)[0, 0]
    # The coarse level is the mean, not either texel: a nearest or first-texel level would
    # be within its own texel, 30 dB or more away from the mean.
    assert psnr(got, mean) > 60
    assert psnr(got, a.astype(np.float64)) < 35 and psnr(got, b.astype(np.float64)) < 35
    # The report lists both levels with their size, schedule and PSNR against the filtered BTF.
    report = pyramid_report(fitted)
    assert [(e["level"], e["width"], e["height"]) for e in report] == [(0, 2, 2), (1, 1, 1)]
    assert report[1]["clusters"] == 1 and report[1]["lpca"] == 1 and report[1]["max_lobes"] == 1
    assert report[1]["measured"]["psnr_db"] > 60
