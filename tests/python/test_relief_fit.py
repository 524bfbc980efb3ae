"""Relief through the command line (issue 14, docs/parallax.md): `spmm fit --parallax` and
`--shadowing`, the decision in the report, the archive fields, the packed height and horizon
textures read back exactly as halves, the numpy evaluator's march and visibility on them, and a
BTF whose views do not register (noise) fitted flat with the reason, not failed."""

import json

import numpy as np
import pytest

from spmm.cli import main
from spmm.core.btf import BTF
from spmm.core.evaluate import Knobs, evaluate_spmm, spmm_light, spmm_prepare
from spmm.core.parallax import parallax_uv
from spmm.io.archives import load_relief, save_btf
from spmm.io.packed_reader import load_packed

FIT = ["--clusters", "2", "--lpca", "1", "--max-lobes", "2", "--no-refine", "--levels", "1"]


@pytest.fixture(scope="module")
def relief_fit(tmp_path_factory):
    """corduroy at 16² (ridges 2 texels tall at the top of its range), fitted with parallax and
    shadowing forced on, and packed."""
    root = tmp_path_factory.mktemp("relief")
    btf, model, packed = root / "c.npz", root / "m.npz", root / "packed"
    assert main(["synth", "corduroy", str(btf), "--size", "16", "--seed", "0", "--quiet"]) == 0
    argv = ["fit", str(btf), str(model), *FIT, "--parallax", "on", "--shadowing", "on"]
    assert main([*argv, "--quiet"]) == 0
    assert main(["pack", str(model), str(packed), "--quality", "full"]) == 0
    return root, model, packed


def test_the_report_records_the_decision_and_observed_figures(relief_fit):
    root, _, _ = relief_fit
    report = json.loads((root / "m.report" / "report.json").read_text())
    relief = report["relief"]
    assert relief["parallax"] and relief["shadowing"]
    assert relief["height"]["registered"]
    assert relief["modes"] == ["on", "on"]
    observed = relief["observed"]
    for name in ("measured", "held_out", "held_out_raw_interpolation", "held_out_nearest_pair"):
        assert np.isfinite(observed[name]["psnr_db"]) and observed[name]["psnr_db"] > 10
    scores = relief["held_out_proxy_psnr_db"]
    assert set(scores) == {"flat", "parallax", "reprojection", "shadowing"}
    assert relief["method"] == "rectified"  # --shadowing on needs the rectified fit


def test_a_procedural_input_is_scored_at_novel_directions(relief_fit):
    """The report's novel section: every category of spmm.core.novel_pairs, the model as
    rendered and both baselines, finite, and its plot beside the report."""
    root, _, _ = relief_fit
    report = json.loads((root / "m.report" / "report.json").read_text())
    novel = report["novel"]
    assert list(novel["categories"]) == ["interior", "beyond_75", "near_mirror"]
    for entry in novel["categories"].values():
        assert set(entry["scores"]) == {"spmm", "raw_interpolation", "nearest_pair"}
        assert all(np.isfinite(s["psnr_db"]) for s in entry["scores"].values())
    assert (root / "m.report" / "novel-directions.png").stat().st_size > 1000


def test_the_archive_holds_the_relief(relief_fit):
    _, model, _ = relief_fit
    relief = load_relief(model)
    assert relief.height.shape == (16, 16) and relief.height.min() == 0
    assert relief.horizon.shape == (16, 16, 8) and 0 < relief.softness < 1


def test_the_packed_relief_reads_back_as_its_halves(relief_fit):
    _, model, packed = relief_fit
    relief = load_relief(model)
    data, manifest = load_packed(packed)
    spec = manifest["relief"]
    assert spec["shadowing"] is True and spec["steps"] == 8 and spec["refinements"] == 4
    np.testing.assert_array_equal(data.relief.height, relief.height.astype(np.float16))
    np.testing.assert_array_equal(data.relief.horizon, relief.horizon.astype(np.float16))
    assert spec["heightMax"] == float(data.relief.height.max())
    assert manifest["textures"]["height"]["format"] == "r16f"
    assert manifest["textures"]["horizon"]["layers"] == 2


def test_the_evaluator_marches_and_shadows_as_specified(relief_fit):
    """evaluate_spmm with relief = the flat evaluation at the marched uv times the visibility
    at the level-0 texel there; parallax_steps 0 is the flat evaluation itself."""
    from spmm.core.horizon_visibility import horizon_visibility

    _, _, packed = relief_fit
    data, _ = load_packed(packed)
    rng = np.random.default_rng(3)
    n = 64
    uv = rng.random((n, 2))
    wo = np.array([0.6, 0.2, 0.0]) + np.array([0, 0, 0.5])
    wo = np.broadcast_to(wo / np.linalg.norm(wo), (n, 3))
    wi = np.broadcast_to(np.array([-0.7, 0.1, 0.7]) / np.linalg.norm([-0.7, 0.1, 0.7]), (n, 3))
    off = Knobs(parallax_steps=0)
    flat = evaluate_spmm(data, uv, wi, wo, off)
    np.testing.assert_array_equal(flat, spmm_light(data, spmm_prepare(data, uv, wo, off), wi, off))
    marched = np.asarray(
        parallax_uv(data.relief.height, uv, wo, data.relief.height_max, 8, 4), np.float64
    )
    assert np.abs(marched - uv).max() > 1 / 16  # the ridges move the surface point
    f = marched - np.floor(marched)
    y, x = (f[:, 1] * 16).astype(int), (f[:, 0] * 16).astype(int)
    vis = horizon_visibility(data.relief.horizon[y, x], wi, data.relief.softness)
    expected = spmm_light(data, spmm_prepare(data, marched, wo), wi) * vis[:, None]
    np.testing.assert_allclose(evaluate_spmm(data, uv, wi, wo), expected, rtol=0, atol=1e-12)
    no_shadow = evaluate_spmm(data, uv, wi, wo, Knobs(shadowing=False))
    np.testing.assert_allclose(no_shadow * vis[:, None], expected, rtol=0, atol=1e-12)


@pytest.fixture(scope="module")
def reprojection_fit(relief_fit):
    """The same corduroy fitted with relief method reprojection (the BTF as measured)."""
    root, _, _ = relief_fit
    model, packed = root / "r.npz", root / "r-packed"
    argv = ["fit", str(root / "c.npz"), str(model), *FIT, "--parallax", "on"]
    assert main([*argv, "--relief-method", "reprojection", "--quiet"]) == 0
    assert main(["pack", str(model), str(packed), "--quality", "full"]) == 0
    return root, model, packed


def test_reprojection_is_recorded_and_packed_without_a_horizon(reprojection_fit):
    root, model, packed = reprojection_fit
    report = json.loads((root / "r.report" / "report.json").read_text())
    assert report["relief"]["method"] == "reprojection" and not report["relief"]["shadowing"]
    assert report["relief"]["reason"] == "kept: parallax (reprojection)"
    relief = load_relief(model)
    assert relief.method == "reprojection" and relief.horizon is None
    data, manifest = load_packed(packed)
    assert manifest["relief"]["method"] == "reprojection"
    assert "horizon" not in manifest["textures"] and data.relief_method == "reprojection"


def test_reprojection_returns_the_measured_view_unchanged(reprojection_fit, bonn):
    """At a measured view each pixel's surface point appears at its own uv in that view's
    images (up to the march's bracket), so the reprojected value is the flat one: equal at
    ≥ 95 % of the texel centres (the rest sit where the bracket crosses a texel edge); between
    the measured views it differs."""
    _, _, packed = reprojection_fit
    data, _ = load_packed(packed)
    uv = np.stack(np.meshgrid((np.arange(16) + 0.5) / 16, (np.arange(16) + 0.5) / 16), -1)
    uv = uv.reshape(-1, 2)
    wi = np.broadcast_to(bonn[5], (len(uv), 3))
    for view in (bonn[40], bonn[70]):
        wo = np.broadcast_to(view, (len(uv), 3))
        flat = evaluate_spmm(data, uv, wi, wo, Knobs(parallax_steps=0))
        moved = evaluate_spmm(data, uv, wi, wo)
        same = np.all(np.abs(moved - flat) <= 1e-6 * (1 + np.abs(flat)), axis=1)
        assert same.mean() >= 0.95
    between = (bonn[70] + bonn[71]) / np.linalg.norm(bonn[70] + bonn[71])
    wo = np.broadcast_to(between, (len(uv), 3))
    flat = evaluate_spmm(data, uv, wi, wo, Knobs(parallax_steps=0))
    assert np.abs(evaluate_spmm(data, uv, wi, wo) - flat).max() > 1e-3


def test_noise_is_fitted_flat_with_the_reason(tmp_path, bonn):
    """A BTF of noise does not register: the fit reports that and fits without relief (the
    issue's bad input), with no NaN anywhere."""
    rng = np.random.default_rng(0)
    abrdf = rng.random((8, 8, len(bonn), len(bonn), 3)).astype(np.float32)
    path, model = tmp_path / "noise.npz", tmp_path / "m.npz"
    save_btf(path, BTF(abrdf, bonn, bonn, {"source": "noise"}))
    assert main(["fit", str(path), str(model), *FIT, "--parallax", "on", "--quiet"]) == 0
    report = json.loads((tmp_path / "m.report" / "report.json").read_text())
    assert report["relief"]["parallax"] is False
    assert report["relief"]["reason"].startswith("height 0: ")
    assert report["relief"]["height"]["registered"] is False
    assert load_relief(model) is None
    assert "skipped" in report["novel"]  # noise is not procedural: no exact values
    full = report["levels"][list(report["levels"])[-1]]
    assert np.isfinite(full["measured"]["psnr_db"])


def test_off_skips_the_estimate(tmp_path, bonn):
    rng = np.random.default_rng(1)
    abrdf = rng.random((4, 4, len(bonn), len(bonn), 3)).astype(np.float32)
    path, model = tmp_path / "b.npz", tmp_path / "m.npz"
    save_btf(path, BTF(abrdf, bonn, bonn, {"source": "noise"}))
    assert main(["fit", str(path), str(model), *FIT, "--parallax", "off", "--quiet"]) == 0
    report = json.loads((tmp_path / "m.report" / "report.json").read_text())
    assert report["relief"] == {
        "parallax": False,
        "shadowing": False,
        "modes": ["off", "auto"],
        "reason": "--parallax off",
    }


def test_info_lists_the_relief(relief_fit, capsys):
    """`spmm info` of the model and of the packed material: the relief's heights, shadowing and
    (packed) march steps; a material without relief says so."""
    _, model, packed = relief_fit
    relief = load_relief(model)
    assert main(["info", str(model)]) == 0
    line = capsys.readouterr().out.splitlines()[-1]
    assert line.startswith(f"  relief: heights up to {relief.height_max:.3g} texel widths")
    assert f"shadowing (softness {relief.softness:g} rad)" in line
    assert main(["info", str(packed)]) == 0
    assert capsys.readouterr().out.splitlines()[-1].endswith(", 8 march steps")
    assert main(["info", str(packed), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["relief"]["steps"] == 8


def test_info_of_a_flat_material_says_so(packed_dir, capsys):
    assert main(["info", str(packed_dir)]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "  relief: none (flat)"
