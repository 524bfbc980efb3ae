"""spmm.core.texel_select, the twin of shaders/texel_select.glsl: the statistics of stochastic
texture filtering (Pharr et al. 2024; issue 13) and the special cases.

Statistics: over N = 2^18 numbers xi of spmm.core.random (the shader's own stream, one pixel
each), the frequency of each chosen texel and level is the bilinear / trilinear weight within
TOLERANCE = 5 binomial standard deviations, sqrt(w (1 − w) / N) ≤ 0.001 (so ≤ 0.005); the mean
chosen position along the major axis is the footprint's centre within 5 standard deviations of
the mean (the spread of a box of the footprint's length plus the bilinear tent).
"""

import numpy as np
import pytest

from spmm.core.packed_layout import PackedLevel
from spmm.core.random import spmm_random
from spmm.core.texel_select import (
    MAX_ANISOTROPY,
    SelectionData,
    bilinear_texels,
    is_nan,
    is_robust,
    not_finite,
    select_texel,
)

N = 2**18
SIGMAS = 5


def pyramid(width=32, height=32, count=6, lod_bias=0.0):
    """The levels of docs/format.md's atlas: level 0 at (0, 0), the others in a column at x = W."""
    levels, y = [PackedLevel(0, 0, 0, width, height, 1, 1, 0, 0)], 0
    for k in range(1, count):
        levels.append(PackedLevel(k, width, y, width >> k, height >> k, 1, 1, 0, 0))
        y += height >> k
    return SelectionData(tuple(levels), lod_bias)


def draws(n=N):
    side = int(np.sqrt(n))
    pixels = np.stack(np.meshgrid(np.arange(side), np.arange(n // side)), axis=-1).reshape(-1, 2)
    return spmm_random(pixels, 0)


def frequencies(data, uv, dx, dy, xi):
    texels = select_texel(data, np.broadcast_to(uv, (len(xi), 2)), dx, dy, xi)
    keys, counts = np.unique(texels, axis=0, return_counts=True)
    return {tuple(k): c / len(xi) for k, c in zip(keys.tolist(), counts, strict=True)}


def close(freq, want):
    """Every texel's frequency within SIGMAS binomial deviations of its weight, none other."""
    assert set(freq) == {k for k, w in want.items() if w > 0}, (freq, want)
    for key, w in want.items():
        bound = SIGMAS * np.sqrt(w * (1 - w) / N) + 1e-12
        assert abs(freq.get(key, 0.0) - w) <= bound, (key, freq.get(key), w, bound)


def test_magnification_picks_the_four_bilinear_texels_with_their_weights():
    data = pyramid()
    xi = draws()
    # Zero derivatives (a point footprint), uv (0.3, 0.55) of 32 × 32: p = uv · 32 − 0.5 =
    # (9.1, 17.1), so x 9 or 10 and y 17 or 18 with the bilinear weights. (A footprint of a
    # fraction of a texel adds its box along the major axis: see the anisotropic test.)
    freq = frequencies(data, [0.3, 0.55], [0.0, 0.0], [0.0, 0.0], xi)
    px, py = np.float32(0.3) * 32 - 0.5, np.float32(0.55) * 32 - 0.5
    fx, fy = px - np.floor(px), py - np.floor(py)
    x0, y0 = int(np.floor(px)), int(np.floor(py))
    want = {
        (x0, y0, 0): (1 - fx) * (1 - fy),
        (x0 + 1, y0, 0): fx * (1 - fy),
        (x0, y0 + 1, 0): (1 - fx) * fy,
        (x0 + 1, y0 + 1, 0): fx * fy,
    }
    close(freq, want)


def test_minification_picks_two_levels_with_the_trilinear_weights():
    data = pyramid()
    xi = draws()
    footprint = 2.0**2.3  # level-0 texels a pixel: lod 2.3, level 2 at 0.7, level 3 at 0.3
    texels = select_texel(data, [0.5, 0.5], [footprint / 32, 0], [0, footprint / 32], xi)
    levels = np.bincount(texels[:, 2], minlength=6) / N
    for level, w in enumerate([0, 0, 0.7, 0.3, 0, 0]):
        assert abs(levels[level] - w) <= SIGMAS * np.sqrt(w * (1 - w) / N) + 1e-12
    # Inside each level, the texels lie in that level's rectangle of the atlas.
    for level in (2, 3):
        lv = data.levels[level]
        at = texels[texels[:, 2] == level]
        assert np.all((at[:, 0] >= lv.x) & (at[:, 0] < lv.x + lv.width))
        assert np.all((at[:, 1] >= lv.y) & (at[:, 1] < lv.y + lv.height))
    # The lod bias shifts the levels: +1 gives lod 3.3.
    dx, dy = [footprint / 32, 0], [0, footprint / 32]
    biased = select_texel(pyramid(lod_bias=1.0), [0.5, 0.5], dx, dy, xi)
    assert abs(np.mean(biased[:, 2] == 4) - 0.3) <= SIGMAS * np.sqrt(0.21 / N)


@pytest.mark.parametrize("angle", [0.0, 30.0, 90.0, 135.0])
def test_anisotropic_footprints_spread_along_the_major_axis_around_the_centre(angle):
    data = pyramid(64, 64, 7)
    xi = draws()
    t = np.radians(angle)
    major, minor = 6.0, 1.5  # level-0 texels; lod log2(1.5) = 0.58: levels 0 and 1
    axis = np.array([np.cos(t), np.sin(t)])
    normal = np.array([-np.sin(t), np.cos(t)])
    uv = np.array([0.5, 0.5], np.float32)
    texels = select_texel(data, uv, axis * major / 64, normal * minor / 64, xi)
    lod = np.log2(np.float32(minor))
    assert abs(np.mean(texels[:, 2] == 1) - (lod - np.floor(lod))) <= SIGMAS * np.sqrt(0.25 / N)
    for level in (0, 1):
        at = texels[texels[:, 2] == level]
        lv = data.levels[level]
        scale = lv.width / 64
        # The chosen texel's centre in level-0 texels, relative to the footprint's centre.
        centre = (at[:, :2] - [lv.x, lv.y] + 0.5) / scale - uv * 64
        along, across = centre @ axis, centre @ normal
        # E[floor(p + U) + 0.5] = p + 0.5 for U uniform: the mean is the centre. Along the major
        # axis the spread is its box (variance major² / 12) plus the bilinear tent of a uniform
        # position (1 / 6 level texel², 1 / (6 scale²) in level-0 texels); across it at most the
        # tent of a fixed position, f (1 − f) ≤ 1 / 4 level texel².
        tent = 1 / (6 * scale**2)
        assert abs(along.mean()) <= SIGMAS * np.sqrt((major**2 / 12 + tent) / len(at))
        assert abs(across.mean()) <= SIGMAS * np.sqrt(0.25 / scale**2 / len(at))
        assert abs(along.var() - (major**2 / 12 + tent)) < 0.05 * major**2 / 12
        assert across.var() <= 0.25 / scale**2 + 0.01


def test_anisotropy_is_clamped_to_max_anisotropy():
    data = pyramid(64, 64, 7)
    xi = draws(4096)
    major = 64.0  # level-0 texels; minor 1: the lod comes from major / 8 = 8, lod 3
    texels = select_texel(data, [0.5, 0.5], [major / 64, 0], [0, 1 / 64], xi)
    assert MAX_ANISOTROPY == 8
    assert set(texels[:, 2].tolist()) == {3}


def test_special_derivatives_and_uv():
    data = pyramid()
    xi = draws(4096)
    uv = [0.3, 0.55]
    top = len(data.levels) - 1
    zero = select_texel(data, uv, [0, 0], [0, 0], xi)
    assert set(zero[:, 2].tolist()) == {0}
    big_bias = select_texel(pyramid(lod_bias=4.0), uv, [0, 0], [0, 0], xi)
    assert set(big_bias[:, 2].tolist()) == {0}  # zero derivatives are level 0 whatever the bias
    for inf in ([np.inf, 0], [0, -np.inf], [1e38, 0]):  # infinite, or a length that overflows
        texels = select_texel(data, uv, inf, [0, 0], xi)
        assert set(texels[:, 2].tolist()) == {top}
        assert set(map(tuple, texels[:, :2].tolist())) == {(32, 30)}  # the 1 × 1 level
    for nan in (([np.nan, 0], [0, 0]), ([0.1, 0], [0, np.nan]), ([np.inf, 0], [np.nan, 0])):
        texels = select_texel(data, uv, *nan, xi)
        assert set(texels[:, 2].tolist()) == {0}
        assert np.array_equal(texels, zero)  # level 0 and no jitter: bilinear
    for bad in ([np.nan, 0.5], [0.5, np.inf], [-np.inf, np.nan]):
        texels = select_texel(data, bad, [0.1, 0], [0, 0.1], xi)
        assert set(map(tuple, texels.tolist())) == {(0, 0, 0)}


def test_uv_wraps_at_every_level():
    data = pyramid()
    xi = np.array([[0.0, 0.0, 0.5, 0.0], [0.999, 0.999, 0.5, 0.0]], np.float32)
    z = [0.0, 0.0]
    # uv = 0 exactly: p = -0.5, floor(p + 0) = -1 wraps to the last texel, floor(p + 0.999) = 0.
    got = select_texel(data, [[0.0, 0.0]] * 2, z, z, xi)
    assert got.tolist() == [[31, 31, 0], [0, 0, 0]]
    # uv = 1, 3, -2 exactly are uv = 0; -1e-9 rounds to 1 in float32 (fract), so also the same.
    for uv in ([1.0, 1.0], [3.0, -2.0], [-1e-9, -1e-9]):
        assert select_texel(data, [uv] * 2, z, z, xi).tolist() == got.tolist()
    # Negative uv repeats: -0.25 is 0.75.
    negative = select_texel(data, [[-0.25, -1.25]] * 2, z, z, xi)
    assert np.array_equal(negative, select_texel(data, [[0.75, 0.75]] * 2, z, z, xi))
    # The last texel of level 3 (4 × 4 at (32, 24)): uv just below 1 and the wrap past it.
    lod3 = np.array([8 / 32, 0.0])
    xi3 = np.array([[0.0, 0.0, 0.5, 0.0], [0.99, 0.99, 0.5, 0.0]], np.float32)
    got = select_texel(data, [[0.99, 0.99]] * 2, lod3, lod3[::-1], xi3)
    assert got.tolist() == [[35, 27, 3], [32, 24, 3]]
    # The coarsest level (1 × 1) always gives its one texel.
    coarse = select_texel(data, [[0.1, 0.9]] * 2, [1.0, 0], [0, 1.0], xi)
    assert coarse.tolist() == [[32, 30, 5], [32, 30, 5]]


def test_bit_classification_and_robustness_flags():
    v = np.array([0.0, -0.0, 1.0, np.inf, -np.inf, np.nan, 3.4e38, 1e-45], np.float32)
    assert not_finite(v).tolist() == [False] * 3 + [True] * 3 + [False] * 2
    assert is_nan(v).tolist() == [False] * 5 + [True] + [False] * 2
    data = pyramid()
    # On a texel boundary (p + xi a whole number) the choice is not robust; away from it, it is.
    edge = np.array([[0.5, 0.5, 0.5, 0.5]], np.float32)  # p = 15.5 at uv 0.5: p + 0.5 = 16
    assert not is_robust(data, [0.5, 0.5], [0, 0], [0, 0], edge)[0]
    assert is_robust(data, [0.51, 0.51], [0, 0], [0, 0], edge)[0]
    # lod 1 exactly with xi.w = 0: level 1 + (0 < fract(1 ± δ)) flips: not robust.
    at = np.array([[0.3, 0.3, 0.5, 0.0]], np.float32)
    assert not is_robust(data, [0.5, 0.5], [2 / 32, 0], [0, 2 / 32], at)[0]


# --- the filter `bilinear` (SPMM_FILTER 2): the four texels the stochastic filter draws from ---


def test_bilinear_texels_are_the_stochastic_filters_expectation_at_magnification():
    # Up close (zero derivatives) the stochastic filter draws texel k of level 0 with the
    # bilinear weight k: bilinear_texels lists the same texels with those weights.
    data = pyramid(48, 20, 3)  # non-square, sizes that are no powers of two
    xi = draws()
    rng = np.random.default_rng(7)
    for uv in [*rng.uniform(-3, 3, (4, 2)), (0.0, 0.0), (0.999, 0.01), (-0.25, 1e4)]:
        texels, weights = bilinear_texels(data, uv)
        want = {}
        for t, w in zip(texels.tolist(), weights.tolist(), strict=True):
            want[tuple(t)] = want.get(tuple(t), 0.0) + w
        close(frequencies(data, uv, [0.0, 0.0], [0.0, 0.0], xi), want)


def test_bilinear_weights_sum_to_one_and_centre_on_the_uv():
    data = pyramid(48, 20, 3)
    size = np.array([48, 20])
    uv = np.random.default_rng(3).uniform(-2, 2, (2000, 2)).astype(np.float32)
    texels, weights = bilinear_texels(data, uv)
    assert texels.shape == (2000, 4, 3) and weights.shape == (2000, 4)
    assert np.all(weights >= 0) and np.allclose(weights.sum(-1), 1, atol=1e-6)
    assert np.all(texels[..., 2] == 0) and np.all((texels[..., :2] >= 0) & (texels[..., :2] < size))
    # The weighted mean of the texel centres is uv · size (mod size: the texels wrap).
    p = np.mod(uv.astype(np.float64), 1) * size - 0.5
    low = np.floor(p)
    unwrapped = low[:, None] + np.mod(texels[..., :2] - low[:, None], size)  # low or low + 1
    assert np.allclose(np.einsum("nk,nkc->nc", weights, unwrapped + 0.5), p + 0.5, atol=1e-4)


def test_bilinear_texels_wrap_and_special_uv():
    data = pyramid(8, 8, 4)
    # uv = 0: p = −0.5, half of the last column / row and half of the first.
    texels, weights = bilinear_texels(data, [0.0, 0.0])
    assert texels.tolist() == [[7, 7, 0], [0, 7, 0], [7, 0, 0], [0, 0, 0]]
    assert weights.tolist() == [0.25] * 4
    # uv just below 1 (1 − 2⁻²⁴ rounds to fract 1 − 2⁻²⁴: p = 7.5 − 2⁻²¹), −1e-9 (fract 1),
    # 1, 3, −2: the same four texels.
    for uv in ([1.0, 1.0], [3.0, -2.0], [-1e-9, -1e-9], [np.nextafter(1, 0, dtype=np.float32)] * 2):
        got, w = bilinear_texels(data, uv)
        assert got.tolist() == texels.tolist()
        assert np.allclose(w, 0.25, atol=1e-6)
    # A texel centre is that texel alone.
    got, w = bilinear_texels(data, [2.5 / 8, 6.5 / 8])
    assert got[0].tolist() == [2, 6, 0] and w.tolist() == [1, 0, 0, 0]
    # A one-texel level: every texel is it.
    got, w = bilinear_texels(pyramid(1, 1, 1), [0.3, 0.8])
    assert got.tolist() == [[0, 0, 0]] * 4 and abs(w.sum() - 1) < 1e-6
    for bad in ([np.nan, 0.5], [0.5, np.inf], [-np.inf, np.nan]):
        got, w = bilinear_texels(data, bad)  # texel (0, 0) alone, as select_texel chooses
        assert got[0].tolist() == [0, 0, 0] and w.tolist() == [1, 0, 0, 0]
