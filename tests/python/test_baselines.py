"""The truth column's baselines (issue 14): the raw BTF's 9-weight interpolation and the nearest
measured pair, against hand-built references."""

import numpy as np
import pytest

import spmm.core.baselines as baselines
from spmm.core.baselines import nearest_pair, raw_interpolation
from spmm.core.fit_spmm import interpolation_matrix
from spmm.core.novel_pairs import novel_pairs
from spmm.core.triangulation import triangulate


def containing_triangle(dirs, w):
    """(vertex ids (3,), barycentric weights (3,)) of the Delaunay triangle of dirs holding the
    projection of w, by a 3 × 3 solve per triangle (independent of the lookup under test)."""
    tri = triangulate(dirs)
    p = np.array([w[0], w[1], 1.0])
    for ids in tri.triangles:
        m = np.vstack([dirs[ids, 0], dirs[ids, 1], np.ones(3)])
        lam = np.linalg.solve(m, p)
        if lam.min() >= -1e-9:
            return ids, lam
    raise AssertionError("no triangle contains the point")


def test_at_measured_directions_the_interpolation_returns_the_samples(weave, bonn, rng):
    li, vi = rng.integers(0, 81, 60), rng.integers(0, 81, 60)
    got = raw_interpolation(weave.abrdf, bonn, bonn, bonn[li], bonn[vi])
    want = weave.abrdf.reshape(64, 81, 81, 3)[:, li, vi]
    assert got.shape == (64, 60, 3)
    assert np.array_equal(got, want.astype(np.float64))  # weight 1 at a measured direction
    near = nearest_pair(weave.abrdf, bonn, bonn, bonn[li], bonn[vi])
    assert np.array_equal(near, want.astype(np.float64))


def test_at_a_novel_pair_it_is_the_hand_built_nine_weight_sum(weave, bonn):
    wi, wo = novel_pairs(seed=2, interior=5)["interior"]
    keep = ~np.isin(np.arange(81), [5, 17, 40])  # fit directions only: a held-out split
    texels = np.array([0, 9, 63])
    got = raw_interpolation(weave.abrdf, bonn, bonn, wi, wo, texels, keep, keep)
    data = weave.abrdf.reshape(64, 81, 81, 3)[texels].astype(np.float64)
    fit = np.flatnonzero(keep)
    for n in range(len(wi)):
        il, lam_l = containing_triangle(bonn[fit], wi[n])
        iv, lam_v = containing_triangle(bonn[fit], wo[n])
        want = sum(
            lam_l[a] * lam_v[b] * data[:, fit[il[a]], fit[iv[b]]]
            for a in range(3)
            for b in range(3)
        )
        assert np.allclose(got[:, n], want, rtol=1e-9, atol=1e-12), n
    assert not np.allclose(got, raw_interpolation(weave.abrdf, bonn, bonn, wi, wo, texels))


def test_held_out_pairs_match_the_interpolation_matrix(weave, bonn):
    hold = np.zeros(81, bool)
    hold[[8, 22, 31, 47]] = True
    a = interpolation_matrix(bonn, ~hold)
    data = weave.abrdf.reshape(64, 81, 81, 3)[:4].astype(np.float64)
    want = np.einsum("al,tlvk,bv->tabk", a, data, a)
    li, vi = np.meshgrid(np.flatnonzero(hold), np.arange(81), indexing="ij")
    li, vi = li.ravel(), vi.ravel()
    got = raw_interpolation(weave.abrdf, bonn, bonn, bonn[li], bonn[vi], [0, 1, 2, 3], ~hold, ~hold)
    assert np.allclose(got, want[:, li, vi], rtol=1e-9, atol=1e-12)


def test_nearest_pair_picks_the_nearest_measured_light_and_view(weave, bonn):
    wi, wo = novel_pairs(seed=3, interior=40)["interior"]
    keep = np.ones(81, bool)
    keep[::3] = False
    fit = np.flatnonzero(keep)
    got = nearest_pair(weave.abrdf, bonn, bonn, wi, wo, None, keep, keep)
    angle_l = np.arccos(np.clip(wi @ bonn[fit].T, -1, 1))
    angle_v = np.arccos(np.clip(wo @ bonn[fit].T, -1, 1))
    li, vi = fit[angle_l.argmin(axis=1)], fit[angle_v.argmin(axis=1)]
    assert np.array_equal(got, weave.abrdf.reshape(64, 81, 81, 3)[:, li, vi].astype(np.float64))
    below = np.array([[0.6, 0.0, -0.8], [0.0, 0.0, 1.0]])
    zero = nearest_pair(weave.abrdf, bonn, bonn, below, below[::-1])
    assert np.all(zero == 0)
    assert np.all(raw_interpolation(weave.abrdf, bonn, bonn, below, below[::-1]) == 0)


def test_a_memory_map_read_in_chunks_gives_the_same_values(weave, bonn, tmp_path, monkeypatch):
    path = tmp_path / "abrdf.f32"
    mapped = np.memmap(path, np.float32, "w+", shape=weave.abrdf.shape)
    mapped[:] = weave.abrdf
    mapped.flush()
    mapped = np.memmap(path, np.float32, "r", shape=weave.abrdf.shape)
    wi, wo = novel_pairs(seed=5, interior=30)["interior"]
    whole = raw_interpolation(weave.abrdf, bonn, bonn, wi, wo)
    monkeypatch.setattr(baselines, "READ_ELEMENTS", 500)  # a few texels a block
    assert np.array_equal(raw_interpolation(mapped, bonn, bonn, wi, wo), whole)
    texels = np.array([63, 2, 2, 40])
    assert np.array_equal(raw_interpolation(mapped, bonn, bonn, wi, wo, texels), whole[texels])


@pytest.mark.parametrize("fn", [raw_interpolation, nearest_pair])
def test_every_texel_is_row_major(fn, weave, bonn):
    wi, wo = novel_pairs(seed=6, interior=4)["interior"]
    all_texels = fn(weave.abrdf, bonn, bonn, wi, wo)
    one = fn(weave.abrdf, bonn, bonn, wi, wo, [3 * 8 + 5])
    assert np.array_equal(all_texels[29], one[0]) and all_texels.shape == (64, 4, 3)


@pytest.fixture(scope="module")
def truth_report(weave, known_model):
    """fit_report of known_model against the weave BTF with a held-out split (the baselines
    depend on the BTF and the split only), and the split."""
    from spmm.core.fit_report import fit_report
    from spmm.core.fit_spmm import FitOptions
    from spmm.core.holdout import holdout_mask

    hold = holdout_mask(weave.light_dirs, 0.1, seed=3)
    context = {
        "hold_light": hold,
        "hold_view": hold,
        "fit_pairs": np.flatnonzero((~hold[:, None] & ~hold[None, :]).ravel()),
    }
    options = FitOptions(max_lobes=4, lpca=3)
    return fit_report(weave, known_model, context, options, chunk=5)[0], hold


def test_the_fit_report_scores_both_baselines_at_the_held_out_pairs(truth_report, weave, bonn):
    report, hold = truth_report
    held = np.flatnonzero(~(~hold[:, None] & ~hold[None, :]).ravel())
    assert len(held) == report["directions"]["held_out_pairs"] > 0
    wi, wo = bonn[held // 81], bonn[held % 81]
    exact = weave.abrdf.reshape(64, 81 * 81, 3)[:, held].astype(np.float64)
    peak = float(weave.abrdf.max())
    for name, fn in (("raw_interpolation", raw_interpolation), ("nearest_pair", nearest_pair)):
        value = fn(weave.abrdf, bonn, bonn, wi, wo, None, ~hold, ~hold)
        rmse = np.sqrt(np.mean((value - exact) ** 2))
        got = report["held_out_baselines"][name]
        assert got["rmse"] == pytest.approx(rmse, rel=1e-5)
        assert got["psnr_db"] == pytest.approx(20 * np.log10(peak / rmse), abs=1e-4)
    raw = report["held_out_baselines"]["raw_interpolation"]["psnr_db"]
    near = report["held_out_baselines"]["nearest_pair"]["psnr_db"]
    assert raw > near  # interpolating beats the nearest sample on this smooth weave
    for entry in report["levels"].values():
        held_out = entry["held_out"]
        assert held_out["gain_over_raw_db"] == pytest.approx(held_out["psnr_db"] - raw)


def test_the_report_plots_and_prints_the_baselines(truth_report, tmp_path):
    from spmm.io.report_files import summary_lines, write_report

    report, _ = truth_report
    write_report(tmp_path / "r", report, np.zeros((8, 8)), np.zeros((81, 81)))
    assert (tmp_path / "r" / "held-out-vs-baselines.png").stat().st_size > 1000
    assert not (tmp_path / "r" / "novel-directions.png").exists()  # no "novel" in the report
    text = "\n".join(summary_lines(report))
    raw = report["held_out_baselines"]["raw_interpolation"]["psnr_db"]
    assert f"raw BTF, 9-weight interpolation: {raw:6.2f} dB" in text
    assert "nearest measured pair" in text and "over raw interpolation" in text
