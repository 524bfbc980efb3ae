"""Bad inputs give `spmm COMMAND: error: …` naming the file or field, exit 1, print no
traceback, write nothing and stay within a fixed memory bound (the corpus: tests/support/
bad_inputs.py, built at test time). Every command runs as a separate process, so that its exit
status, its standard error and its own peak memory are what a user would see."""

import json

import numpy as np
import pytest
from bad_inputs import (
    btf_arrays,
    generic_set,
    model_arrays,
    refused,
    run_tool,
    write_npz,
    zip_with_corrupt_deflate,
    zip_with_corrupt_header,
)

from spmm.cli import main


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    """The valid fields of a BTF archive and a model archive, to be broken one at a time."""
    tmp = tmp_path_factory.mktemp("corpus")
    return tmp, btf_arrays(), model_arrays(tmp)


@pytest.fixture(scope="module")
def packed(corpus):
    """A packed material of the corpus model (for `spmm eval`)."""
    tmp, _, model = corpus
    write_npz(tmp / "model.npz", model)
    assert main(["pack", str(tmp / "model.npz"), str(tmp / "packed")]) == 0
    return tmp / "packed"


# --- zip members --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (zip_with_corrupt_header, "corrupt zip member .*Bad magic number"),
        (zip_with_corrupt_deflate, "corrupt zip member .*(CRC|invalid|Error)"),
    ],
    ids=["corrupt header", "corrupt deflate data"],
)
def test_a_corrupt_zip_member_is_named(tmp_path, make, message):
    make(tmp_path / "set.zip")
    sheet = tmp_path / "sheet.png"
    refused(
        ["info", tmp_path / "set.zip", "--thumbnail", sheet, "--quiet"],
        rf"set\.zip:tl\d+ pl\d+ tv\d+ pv\d+\.png: {message}",
        [sheet],
    )


# --- BTF archives -------------------------------------------------------------------------------


def _nan_direction(a):
    d = a["light_dirs"].copy()
    d[1, 0] = np.nan
    return {"light_dirs": d}


def _non_unit(a):
    d = a["view_dirs"].copy()
    d[3] *= 1.01
    return {"view_dirs": d}


def _below_horizon(a):
    d = a["light_dirs"].copy()
    d[2, 2] = -d[2, 2]
    return {"light_dirs": d}


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (_nan_direction, r"field light_dirs\[1, 0\] is nan"),
        (lambda a: {"meta": np.array("{not json")}, "field meta is not valid JSON"),
        (lambda a: {"abrdf": None}, "field abrdf is missing"),
        (
            lambda a: {"view_dirs": np.array(a["view_dirs"].tolist(), dtype=object)},
            "field view_dirs: an object array",
        ),
        (
            lambda a: {"abrdf": a["abrdf"].astype(np.complex64)},
            "field abrdf has dtype complex64; expected floating-point",
        ),
        (
            lambda a: {"abrdf": (a["abrdf"] * 255).astype(np.uint8)},
            "field abrdf has dtype uint8; expected floating-point",
        ),
        (_non_unit, r"field view_dirs\[3\] has length 1\.01; directions must be unit vectors"),
        (_below_horizon, r"field light_dirs\[2\] = .* is on or below the horizon"),
        (lambda a: {"format": np.array("spmm-mystery")}, "field format is 'spmm-mystery'"),
    ],
    ids=[
        "NaN direction",
        "meta not JSON",
        "no abrdf",
        "object array",
        "complex",
        "integer",
        "non-unit direction",
        "below the horizon",
        "wrong format",
    ],
)
def test_a_bad_btf_archive_is_refused_naming_the_file_and_field(corpus, tmp_path, change, message):
    _, btf, _ = corpus
    path = write_npz(tmp_path / "btf.npz", btf, **change(btf))
    refused(["info", path, "--quiet"], rf"btf\.npz: {message}")
    model = tmp_path / "m.npz"
    refused(["fit", path, model, "--quiet"], rf"btf\.npz: {message}", [model])


def test_integer_directions_are_converted_exactly(corpus, tmp_path):
    _, btf, _ = corpus
    dirs = np.array([[0, 0, 1]] * len(btf["light_dirs"]), np.int64)
    path = write_npz(tmp_path / "btf.npz", btf, light_dirs=dirs)
    status, out, err, _, _ = run_tool(["info", path, "--json", "--quiet"])
    assert status == 0, err
    assert json.loads(out)["lights"]["theta_max_deg"] == 0.0


# --- model archives -----------------------------------------------------------------------------


def _set(name, index, value, dtype=None):
    def change(m):
        a = m[name].astype(dtype or m[name].dtype, copy=True)
        a[index] = value
        return {name: a}

    return change


MODEL_CASES = [
    (_set("lobe_family", 0, 99), r"field lobe_family\[0\] is 99, outside 0…6"),
    (_set("lobe_family", 1, -1), r"field lobe_family\[1\] is -1, outside 0…6"),
    (
        lambda m: {"lobe_family": m["lobe_family"].astype(np.float64) + 0.5},
        "field lobe_family has dtype float64; expected integers",
    ),
    (_set("cluster", (0, 0), -1), r"field cluster\[0, 0\] is -1, outside 0…1"),
    (lambda m: {"lobe_twist": m["lobe_twist"][:-1]}, r"field lobe_twist has shape \(5,\)"),
    (lambda m: {"texel_weights": m["texel_weights"][:, :2]}, "field texel_weights has shape"),
    (lambda m: {"report": np.array("{not json")}, "field report is not valid JSON"),
    (lambda m: {"version": np.array(3)}, "field version is 3; this tool reads model version 2"),
    (lambda m: {"version": None}, "field version is missing"),
    (_set("lobe_normal", (0, 2), np.nan), r"field lobe_normal\[0, 2\] is nan"),
    (_set("light_dirs", (4, 0), 2.0), r"field light_dirs\[4\] has length"),
    (_set("texel_lobes", (0, 0, 0), 99), r"field texel_lobes\[0, 0, 0\] is 99"),
]
MODEL_IDS = [
    "family 99",
    "family -1",
    "float family",
    "cluster -1",
    "short lobe_twist",
    "short texel_weights",
    "report not JSON",
    "version 3",
    "no version",
    "NaN normal",
    "non-unit light",
    "lobe index 99",
]


@pytest.mark.parametrize(("change", "message"), MODEL_CASES, ids=MODEL_IDS)
def test_a_bad_model_is_refused_by_pack_and_report(corpus, tmp_path, change, message):
    _, _, model = corpus
    path = write_npz(tmp_path / "model.npz", model, **change(model))
    out = tmp_path / "packed"
    refused(["pack", path, out], rf"model\.npz: {message}", [out])
    refused(["report", path], rf"model\.npz: {message}")


def test_a_report_without_fit_figures_is_named(corpus, tmp_path):
    _, _, model = corpus
    path = write_npz(tmp_path / "model.npz", model, report=np.array('{"seed": 1}'))
    refused(["report", path], r"model\.npz: field report holds no fit figures")


def test_a_nan_in_the_report_is_refused_and_an_exact_psnr_is_written_as_null(corpus, tmp_path):
    _, _, model = corpus
    levels = {"levels": {"full": {"measured": {"rmse": float("nan"), "psnr_db": 3.0}}}}
    path = write_npz(tmp_path / "nan.npz", model, report=np.array(json.dumps(levels)))
    out = tmp_path / "packed"
    refused(["pack", path, out], r"nan\.npz: field report/levels/full/measured/rmse is nan", [out])
    levels = {"levels": {"lpca1": {"measured": {"rmse": 0.0, "psnr_db": float("inf")}}}}
    path = write_npz(tmp_path / "exact.npz", model, report=np.array(json.dumps(levels)))
    assert run_tool(["pack", path, out])[0] == 0

    def no_constants(name):
        raise AssertionError(f"manifest.json holds {name}, which is not JSON")

    manifest = json.loads((out / "manifest.json").read_text(), parse_constant=no_constants)
    assert manifest["fit"]["measured"]["psnrDb"] is None


# --- options ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--size-mm", "nan", "nan"], "--size-mm: nan nan must be finite and positive"),
        (["--size-mm", "inf", "4"], "--size-mm: inf 4 must be finite and positive"),
        (["--size-mm", "0", "4"], "--size-mm: 0 4 must be finite and positive"),
        (["--mm-per-texel", "-1"], "--mm-per-texel: -1 must be finite and positive"),
    ],
    ids=["nan", "inf", "zero", "negative"],
)
def test_pack_refuses_sizes_that_are_not_finite_and_positive(corpus, tmp_path, extra, message):
    _, _, model = corpus
    path = write_npz(tmp_path / "model.npz", model)
    out = tmp_path / "packed"
    refused(["pack", path, out, *extra], message, [out])


def test_a_negative_seed_and_zero_clusters_are_refused(corpus, tmp_path):
    _, btf, _ = corpus
    out = tmp_path / "out.npz"
    refused(["synth", "tiny-weave", out, "--size", "4", "--seed", "-1"], "--seed: -1", [out])
    path = write_npz(tmp_path / "btf.npz", btf)
    refused(["fit", path, out, "--seed", "-1", "--quiet"], "--seed: -1 must be 0 or more", [out])
    refused(
        ["synth", "spmm-model", out, "--size", "4", "--clusters", "0"],
        r"--clusters: 0 is outside 1…255",
        [out],
    )


@pytest.mark.parametrize(
    ("probe", "message"),
    [
        ({"uv": [float("nan"), 0.5]}, r"field probes/\*/uv\[1, 0\] is nan"),
        ({"wi": [0.0, 0.0, 2.0]}, r"field probes/\*/wi\[1\] has length 2"),
        ({"wo": [0.0, 0.0]}, r"expected \{'probes': \[\{uv, wi, wo\}"),
    ],
    ids=["NaN uv", "non-unit wi", "short wo"],
)
def test_eval_refuses_bad_probes_by_field(packed, tmp_path, probe, message):
    good = {"uv": [0.25, 0.25], "wi": [0.0, 0.0, 1.0], "wo": [0.0, 0.6, 0.8]}
    doc = {"probes": [good, {**good, **probe}]}
    path = tmp_path / "probes.json"
    path.write_text(json.dumps(doc))  # json writes NaN as NaN, which Python's reader accepts
    refused(["eval", packed, path], rf"probes\.json: {message}")


def test_eval_refuses_bad_knobs_by_field(packed, tmp_path):
    good = {"uv": [0.25, 0.25], "wi": [0.0, 0.0, 1.0], "wo": [0.0, 0.6, 0.8]}
    path = tmp_path / "probes.json"
    path.write_text(json.dumps({"probes": [good], "knobs": {"max_lobes": 1.5}}))
    refused(["eval", packed, path], r"field knobs/max_lobes is 1\.5; expected an integer")


# --- generic image sets -------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d["images"][0].__setitem__("light", 0.7), r"images/0/light is 0\.7"),
        (lambda d: d["images"][3].__setitem__("view", True), r"images/3/view is true"),
        (lambda d: d["lights"][2].__setitem__(2, -0.5), r"lights\[2\] has length"),
    ],
    ids=["fractional index", "boolean index", "non-unit light"],
)
def test_a_bad_generic_index_is_refused_by_field(tmp_path, edit, message):
    folder = generic_set(tmp_path / "set", edit)
    refused(["info", folder, "--quiet"], rf"btf-images\.json: field {message}")


def test_fit_names_the_file_of_a_btf_with_nan_or_negative_values(corpus, tmp_path):
    _, btf, _ = corpus
    model = tmp_path / "m.npz"
    for name, value, message in (
        ("nan.npz", np.nan, "holds NaN or infinite values"),
        ("negative.npz", -1.0, "holds negative values"),
    ):
        abrdf = np.array(btf["abrdf"], np.float32)
        abrdf[0, 0, 0, 1] = value
        path = write_npz(tmp_path / name, btf, abrdf=abrdf)
        args = ["fit", path, model, "--clusters", "2", "--quiet"]
        line = refused(args, rf"{name}: view 1 {message}", [model])
        assert "input:" not in line
