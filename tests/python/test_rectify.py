"""Rectification (issue 14, spmm.core.rectify): exact for a flat material, exactly a whole-texel
np.roll for a constant height whose shifts are whole texels, bilinear with wrap in between, and
the synthetic parallax BTF of tests/support/parallax_synthetic.py made view-independent by its
true height."""

import numpy as np
import pytest
from parallax_synthetic import ALBEDO_TINT, synthetic_btf

from spmm.core.btf import BTF
from spmm.core.rectify import rectify, sample_wrap, shift_field, view_shift
from spmm.errors import SPMMError


def random_btf(rows, cols, views, lights=2, seed=0):
    rng = np.random.default_rng(seed)
    views = np.asarray(views, dtype=np.float64)
    light_dirs = np.tile([[0.0, 0.0, 1.0]], (lights, 1))
    abrdf = rng.random((rows, cols, lights, len(views), 3), dtype=np.float32)
    return BTF(abrdf, light_dirs, views, {"source": "test"})


# Views whose x/z and y/z are exact in binary: (2/3, 1/3, 2/3) has x/z = 1 and y/z = 1/2 exactly
# (2/3 rounds to exactly twice the rounding of 1/3), (s, 0, s) and (0, −s, s) give ±1.
S = 1.0 / np.sqrt(2.0)
EXACT_VIEWS = [(0.0, 0.0, 1.0), (2 / 3, 1 / 3, 2 / 3), (S, 0.0, S), (0.0, -S, S), (-S, 0.0, S)]


def test_flat_height_gives_an_identical_array_and_marks_the_meta():
    btf = random_btf(6, 5, EXACT_VIEWS)
    out = rectify(btf, np.zeros((6, 5)))
    assert out.abrdf.dtype == np.float32
    assert np.array_equal(out.abrdf, btf.abrdf)
    assert out.meta["rectified"] is True and out.meta["source"] == "test"
    assert "rectified" not in btf.meta  # the input's meta is not changed


def test_constant_height_with_whole_texel_shifts_is_np_roll_of_each_view():
    c = 2.0  # shifts c·t: (0, 0), (2, 1), (2, 0), (0, −2), (−2, 0) texels (columns, rows)
    btf = random_btf(7, 6, EXACT_VIEWS, seed=1)
    out = rectify(btf, np.full((7, 6), c)).abrdf
    for v, wo in enumerate(EXACT_VIEWS):
        tx, ty = wo[0] / wo[2], wo[1] / wo[2]
        dx, dy = round(c * tx), round(c * ty)
        assert (dx, dy) == (c * tx, c * ty)  # the choice of views: whole texels exactly
        # R(s) = B(s − c·t): the texel dx columns and dy rows before s, i.e. np.roll by +d
        expected = np.roll(btf.abrdf[:, :, :, v, :], (dy, dx), axis=(0, 1))
        assert np.array_equal(out[:, :, :, v, :], expected), f"view {v}"


def test_fractional_shift_is_the_bilinear_blend_of_the_two_neighbours():
    wo = (S, 0.0, S)  # t = (1, 0): a height of 0.25 reads a quarter texel to the left
    btf = random_btf(4, 8, [wo], seed=2)
    out = rectify(btf, np.full((4, 8), 0.25)).abrdf[:, :, :, 0]
    b = btf.abrdf[:, :, :, 0]
    expected = 0.75 * b + 0.25 * np.roll(b, 1, axis=1)  # wraps at column 0
    np.testing.assert_allclose(out, expected, rtol=1e-6, atol=1e-7)


def test_views_at_or_below_the_horizon_are_copied_unchanged():
    views = [(0.6, 0.0, 0.8), (1.0, 0.0, 0.0), (0.0, 0.6, -0.8)]
    btf = random_btf(5, 5, views, seed=3)
    height = np.random.default_rng(4).random((5, 5)) * 3
    out = rectify(btf, height).abrdf
    assert not np.array_equal(out[:, :, :, 0], btf.abrdf[:, :, :, 0])
    assert np.array_equal(out[:, :, :, 1:], btf.abrdf[:, :, :, 1:])
    assert view_shift((1.0, 0.0, 0.0)) == (0.0, 0.0)


def test_rectify_writes_into_out_and_reads_float16():
    btf = random_btf(4, 4, EXACT_VIEWS, seed=5)
    half = BTF(btf.abrdf.astype(np.float16), btf.light_dirs, btf.view_dirs, {})
    out = np.zeros(btf.abrdf.shape, np.float32)
    result = rectify(half, np.full((4, 4), 2.0), out=out)
    assert result.abrdf is out
    widened = BTF(half.abrdf.astype(np.float32), btf.light_dirs, btf.view_dirs, {})
    assert np.array_equal(out, rectify(widened, np.full((4, 4), 2.0)).abrdf)


def test_sample_wrap_matches_the_conventions_height_at():
    # height_at(uv): gx = fract(u)·W − 0.5, x0 = floor(gx), … written out per point.
    rng = np.random.default_rng(6)
    grid = rng.random((5, 7))
    u, v = rng.uniform(-2, 3, 50), rng.uniform(-2, 3, 50)
    rows, cols = 5, 7
    want = []
    for uu, vv in zip(u, v, strict=True):
        gx, gy = (uu % 1.0) * cols - 0.5, (vv % 1.0) * rows - 0.5
        x0, y0 = int(np.floor(gx)), int(np.floor(gy))
        fx, fy = gx - x0, gy - y0
        x0, y0, x1, y1 = x0 % cols, y0 % rows, (x0 + 1) % cols, (y0 + 1) % rows
        top = grid[y0, x0] + fx * (grid[y0, x1] - grid[y0, x0])
        bottom = grid[y1, x0] + fx * (grid[y1, x1] - grid[y1, x0])
        want.append(top + fy * (bottom - top))
    got = sample_wrap(grid, v * rows - 0.5, u * cols - 0.5)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_shift_field_is_s_minus_h_t():
    h = np.arange(6.0).reshape(2, 3)
    rows, cols = shift_field(h, (0.6, -0.48, 0.64))  # t = (0.9375, −0.75)
    i, j = np.indices((2, 3))
    np.testing.assert_allclose(rows, i + 0.75 * h)
    np.testing.assert_allclose(cols, j - 0.9375 * h)


def test_true_height_makes_the_synthetic_parallax_btf_view_independent():
    btf, true_height, albedo = synthetic_btf(32)
    out = rectify(btf, true_height).abrdf
    # Each texel should now hold A(s)·cos θ_l·tint in every view. What remains is the bilinear
    # resampling of a 32² pattern (up to 6 cycles across) and, at 75°, the points the relief hides.
    # Measured RMS after / before, per ring θ = 15…75°: 0.0095/0.035, 0.010/0.072, 0.010/0.114,
    # 0.012/0.155, 0.052/0.170 (values up to 0.92).
    expected = albedo[:, :, None, None, None] * btf.light_dirs[:, 2][None, None, :, None, None]
    expected = expected * ALBEDO_TINT
    theta = np.round(np.degrees(np.arccos(btf.view_dirs[:, 2])))
    for ring in (15.0, 30.0, 45.0, 60.0, 75.0):
        m = theta == ring
        before = np.sqrt(np.mean((btf.abrdf[:, :, :, m] - expected) ** 2))
        after = np.sqrt(np.mean((out[:, :, :, m] - expected) ** 2))
        assert before > 0.03, ring  # the parallax is real
        bound = 0.02 if ring <= 60 else 0.5 * before  # resampling only; occlusion at 75°
        assert after < bound, (ring, after, before)
    assert np.array_equal(out[:, :, :, theta == 0], btf.abrdf[:, :, :, theta == 0])  # t = 0


def test_bad_heights_are_refused_with_their_field_named():
    btf = random_btf(4, 4, EXACT_VIEWS)
    with pytest.raises(SPMMError, match=r"height has shape \(4, 5\), expected \(4, 4\)"):
        rectify(btf, np.zeros((4, 5)))
    with pytest.raises(SPMMError, match="height has non-finite values"):
        rectify(btf, np.full((4, 4), np.nan))
    with pytest.raises(SPMMError, match="height has dtype int64"):
        rectify(btf, np.zeros((4, 4), np.int64))
    with pytest.raises(SPMMError, match="out has shape"):
        rectify(btf, np.zeros((4, 4)), out=np.zeros((4, 4, 1, 1, 3), np.float32))
