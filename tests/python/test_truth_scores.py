"""Scores against the exact values of a procedural preset (issue 14's truth column)."""

import numpy as np
import pytest

from spmm.core.baselines import nearest_pair, raw_interpolation
from spmm.core.novel_pairs import novel_pairs
from spmm.core.procedural import render_preset, render_preset_view
from spmm.core.truth_scores import novel_scores, procedural_exact, psnr
from spmm.errors import SPMMError


@pytest.fixture(scope="module")
def denim(bonn):
    """A 16² procedural denim at the Bonn directions: (abrdf, meta)."""
    return render_preset("denim", 16, bonn, bonn, seed=2)


def test_psnr_is_the_peak_over_the_rmse():
    exact = np.zeros((2, 3, 3))
    values = exact + 0.1
    assert psnr(values, exact, 1.0) == pytest.approx(20.0)
    assert psnr(exact, exact, 1.0) == float("inf")


def test_the_exact_function_is_the_btf_at_measured_pairs(denim, bonn, rng):
    abrdf, meta = denim
    exact = procedural_exact(meta)
    li, vi = rng.integers(0, 81, 200), rng.integers(0, 81, 200)
    got = exact(bonn[li], bonn[vi])
    assert got.shape == (256, 200, 3)
    assert np.array_equal(got, abrdf.reshape(256, 81, 81, 3)[:, li, vi].astype(np.float64))


def test_between_measured_pairs_it_is_render_preset_view(denim):
    _, meta = denim
    wi, wo = novel_pairs(seed=1, interior=4)["interior"]
    wi = np.r_[wi, wi[:1]]  # two pairs that share a light
    wo = np.r_[wo, wo[2:3]]  # and two that share a view
    got = procedural_exact(meta)(wi, wo)
    for n in range(len(wi)):
        want = render_preset_view("denim", 16, wi[n : n + 1], wo[n], seed=2).reshape(256, 3)
        assert np.array_equal(got[:, n], want), n


def test_raw_interpolation_is_exact_at_measured_pairs_and_finite_between(denim, bonn, rng):
    abrdf, meta = denim
    peak = float(abrdf.max())
    li, vi = rng.integers(0, 81, 40), rng.integers(0, 81, 40)
    pairs = {
        "measured": (bonn[li], bonn[vi]),
        **novel_pairs(seed=0, interior=60, beyond=20, mirror=12),
    }
    predictors = {
        "raw_interpolation": lambda wi, wo: raw_interpolation(abrdf, bonn, bonn, wi, wo),
        "nearest_pair": lambda wi, wo: nearest_pair(abrdf, bonn, bonn, wi, wo),
    }
    scores = novel_scores(procedural_exact(meta), predictors, pairs, peak)
    assert scores["peak"] == peak
    assert list(scores["categories"]) == ["measured", "interior", "beyond_75", "near_mirror"]
    measured = scores["categories"]["measured"]["scores"]
    assert measured["raw_interpolation"]["psnr_db"] == float("inf")
    assert measured["nearest_pair"]["psnr_db"] == float("inf")
    for category in ("interior", "beyond_75", "near_mirror"):
        entry = scores["categories"][category]
        assert entry["pairs"] == len(pairs[category][0])
        for name, s in entry["scores"].items():
            assert 5 < s["psnr_db"] < 60 and s["rmse"] > 0, (category, name)
    interior = scores["categories"]["interior"]["scores"]
    assert interior["raw_interpolation"]["psnr_db"] > interior["nearest_pair"]["psnr_db"]


def test_the_report_plots_and_prints_novel_scores(denim, bonn, tmp_path):
    import matplotlib

    from spmm.io.report_files import novel_lines, novel_plot

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    abrdf, meta = denim
    pairs = novel_pairs(seed=0, interior=10, beyond=4, mirror=4)
    predictors = {"raw_interpolation": lambda wi, wo: raw_interpolation(abrdf, bonn, bonn, wi, wo)}
    novel = novel_scores(procedural_exact(meta), predictors, pairs, float(abrdf.max()))
    fig = novel_plot(plt, novel)
    fig.savefig(tmp_path / "novel.png")
    plt.close(fig)
    assert (tmp_path / "novel.png").stat().st_size > 1000
    lines = novel_lines(novel)
    raw = novel["categories"]["near_mirror"]["scores"]["raw_interpolation"]["psnr_db"]
    assert any("near_mirror (4 pairs)" in line and f"{raw:6.2f} dB" in line for line in lines)


def test_only_procedural_inputs_have_exact_values():
    with pytest.raises(SPMMError, match="generator"):
        procedural_exact({"source": "ubo2003"})
    with pytest.raises(SPMMError, match="unknown procedural preset"):
        procedural_exact({"generator": "procedural", "preset": "velvet?", "size": 16})
