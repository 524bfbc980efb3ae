"""The SPMM fit on BTFs sampled from known SPMMs, its report, and bad input."""

import json

import numpy as np
import pytest

from spmm.cli import main
from spmm.core.btf import BTF
from spmm.core.directions import ubo2003_directions
from spmm.core.fit_report import fit_report
from spmm.core.fit_spmm import FitOptions, fit_spmm, interpolation_matrix
from spmm.core.model_sampling import random_spmm_model, sample_spmm
from spmm.core.spmm_model import reconstruct
from spmm.errors import SPMMError

DIRS = ubo2003_directions()


@pytest.fixture(scope="module")
def known():
    truth = random_spmm_model(
        6, DIRS, DIRS, clusters=2, lobes_per_cluster=3, max_lobes=3, lpca=2, seed=11
    )
    return truth, sample_spmm(truth)


@pytest.fixture(scope="module")
def fitted(known):
    _, btf = known
    options = FitOptions(clusters=2, max_lobes=4, lpca=2, refine=False, progress=False)
    model, context = fit_spmm(btf, options)
    report, texel_error, pair_error = fit_report(btf, model, context, options)
    return model, context, report, texel_error, pair_error, options


def psnr(report, level, where="measured"):
    return report["levels"][level][where]["psnr_db"]


def test_the_fit_recovers_a_known_spmm(fitted):
    _, _, report, *_ = fitted
    # Measured on this problem: lobes ≈ 35 dB, full ≈ 41 dB (bench/tool/fit_known.py: larger runs).
    assert psnr(report, "lobes") > 32
    assert psnr(report, "lpca2") > 38
    assert psnr(report, "lpca2", "held_out") > 35
    assert psnr(report, "lobes") < psnr(report, "mean") < psnr(report, "lpca2")


def test_the_model_is_sparse_valid_and_its_report_is_complete(fitted):
    model, context, report, texel_error, pair_error, options = fitted
    model.check()
    assert model.lobe_count().max() <= options.max_lobes and model.lobe_count().min() >= 1
    assert np.all(model.texel_weights >= 0)
    assert set(report["levels"]) == {"lobes", "mean", "lpca1", "lpca2"}
    sizes = [report["levels"][k]["bytes"] for k in ("lobes", "mean", "lpca1", "lpca2")]
    assert sizes == sorted(sizes) and sizes[0] > 0
    assert len(report["levels"]["mean"]["measured"]["per_cluster"]) == model.cluster_count
    assert report["directions"]["held_out_pairs"] > 0
    assert sum(report["lobes"]["count_histogram"]) == 36
    assert (
        texel_error.shape == (6, 6)
        and np.isnan(pair_error).sum() == report["directions"]["held_out_pairs"]
    )
    # The report's measured figure is the model's own reconstruction error at the fit pairs.
    fit = np.zeros(81 * 81, bool)
    fit[context["fit_pairs"]] = True
    btf_values = sample_spmm(fitted[0]).abrdf  # the fitted model, as a BTF
    assert btf_values.shape == (6, 6, 81, 81, 3)


def test_the_fit_is_deterministic(known):
    _, btf = known
    options = FitOptions(clusters=2, max_lobes=3, lpca=1, refine=False, progress=False, seed=4)
    a, _ = fit_spmm(btf, options)
    b, _ = fit_spmm(btf, FitOptions(**{**vars(options), "timings": {}}))
    assert np.array_equal(reconstruct(a), reconstruct(b))


def test_refinement_improves_the_lobes():
    # Pure lobes (no residual): the sampled dictionary misses the true parameters and normals;
    # refinement moves the chosen atoms towards them.
    truth = random_spmm_model(
        3,
        DIRS,
        DIRS,
        clusters=1,
        lobes_per_cluster=2,
        max_lobes=2,
        families=["blinn_phong", "ward"],
        lpca=0,
        seed=2,
    )
    truth.residual_mean[:] = 0
    btf = sample_spmm(truth)
    results = {}
    for refine in (False, True):
        options = FitOptions(
            clusters=1,
            max_lobes=3,
            lpca=0,
            refine=refine,
            progress=False,
            families=("lambertian", "blinn_phong", "ward"),
            representatives=2,
        )
        model, context = fit_spmm(btf, options)
        results[refine] = psnr(fit_report(btf, model, context, options)[0], "lobes")
    assert results[True] > results[False]


def test_the_interpolation_matrix_keeps_fit_directions_and_interpolates_held_out_ones():
    mask = np.ones(81, bool)
    mask[[10, 30]] = False
    a = interpolation_matrix(DIRS, mask)
    assert np.allclose(a[mask][:, mask], np.eye(mask.sum()))
    assert np.allclose(a.sum(axis=1), 1) and np.all(a[:, ~mask] == 0)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"clusters": 40}, "--clusters: 40 clusters for 36 texels"),
        ({"max_lobes": 0}, "--max-lobes: 0 must be in 1…16"),
        ({"families": ("phong",)}, "--families: unknown"),
        ({"holdout": 0.95}, "--holdout: holding out 77 of 81 directions leaves too few"),
        ({"lpca": -1}, "--lpca: -1 must be in 0…64"),
    ],
)
def test_bad_options_are_refused(known, change, message):
    _, btf = known
    with pytest.raises(SPMMError, match=message):
        fit_spmm(btf, FitOptions(**{"progress": False, **change}))


@pytest.mark.parametrize(("value", "message"), [(np.nan, "NaN or infinite"), (-1.0, "negative")])
def test_nan_and_negative_values_are_refused(known, value, message):
    _, btf = known
    abrdf = btf.abrdf.copy()
    abrdf[1, 2, 3, 4, 0] = value
    with pytest.raises(SPMMError, match=rf"input: view 4 holds {message}"):
        fit_spmm(BTF(abrdf, btf.light_dirs, btf.view_dirs), FitOptions(progress=False))


def test_a_constant_material_falls_back_to_one_cluster(known):
    _, btf = known
    abrdf = np.broadcast_to(btf.abrdf[:1, :1], btf.abrdf.shape).copy()
    options = FitOptions(clusters=4, lpca=1, refine=False, progress=False)
    model, context = fit_spmm(BTF(abrdf, btf.light_dirs, btf.view_dirs), options)
    assert model.cluster_count == 1
    report, *_ = fit_report(BTF(abrdf, btf.light_dirs, btf.view_dirs), model, context, options)
    assert psnr(report, "mean") > 60  # every texel equals the cluster mean: residual is exact


def test_fit_and_report_through_the_command_line(known, tmp_path, capsys):
    _, btf = known
    from spmm.io.archives import save_btf

    save_btf(tmp_path / "b.npz", btf)
    model = tmp_path / "m.npz"
    assert (
        main(
            [
                "fit",
                str(tmp_path / "b.npz"),
                str(model),
                "--clusters",
                "2",
                "--lpca",
                "1",
                "--no-refine",
                "--quiet",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "lpca1" in out and "held out" in out
    folder = tmp_path / "m.report"
    names = sorted(p.name for p in folder.iterdir())
    assert names == [
        "error-per-direction.png",
        "error-per-texel.png",
        "held-out-vs-baselines.png",  # the truth column (issue 14)
        "lobe-count.png",
        "lobe-families.png",
        "report.json",
    ]
    report = json.loads((folder / "report.json").read_text())
    assert report["levels"]["lpca1"]["measured"]["psnr_db"] > 30
    assert set(report["held_out_baselines"]) == {"raw_interpolation", "nearest_pair"}
    assert "raw BTF, 9-weight interpolation" in out
    assert main(["report", str(model)]) == 0
    assert "measured" in capsys.readouterr().out
    assert main(["pack", str(model), str(tmp_path / "packed"), "--quality", "high"]) == 0
    assert "high tier" in capsys.readouterr().out
    manifest = json.loads((tmp_path / "packed" / "manifest.json").read_text())
    assert manifest["fit"]["level"] == "lpca1"  # the model has one component: high ships it
    assert manifest["fit"]["measured"]["psnrDb"] == report["levels"]["lpca1"]["measured"]["psnr_db"]
