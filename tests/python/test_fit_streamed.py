"""`spmm fit --memory` and `spmm synth --stream` (issue 18, memory that scales; docs/fit.md): the
factorised texel source against the decoded file, the streamed LPCA against the in-memory one, the
streamed fit against the in-memory fit with the same options, the refusals, and interruptions."""

import json
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from spmm.cli import main
from spmm.core import clustering
from spmm.core.dictionary import candidate_atoms
from spmm.core.directions import spherical_to_cartesian, ubo2003_directions, ubo2014_directions
from spmm.core.fit_spmm import FitOptions
from spmm.core.fit_streamed import (
    CLUSTER_SAMPLE,
    MIN_CHUNK,
    _cluster,
    _LobeProducts,
    chunk_bytes,
    fixed_bytes,
    streamed_lpca,
)
from spmm.core.lpca import lpca
from spmm.core.spmm_model import lobe_sum, lobe_table
from spmm.core.synthetic import tiny_weave
from spmm.core.texel_source import ArrayTexels
from spmm.io.archives import load_spmm_model, save_btf
from spmm.io.factorised_texels import FactorisedTexels
from spmm.io.ubo2014 import read_ubo2014, write_ubo2014

# The options every fit here uses: small, and without the relief (which --memory refuses).
OPTIONS = ["--clusters", "3", "--lpca", "2", "--max-lobes", "2", "--representatives", "2"]
OPTIONS += ["--families", "lambertian,blinn_phong", "--quiet"]


@pytest.fixture(scope="module")
def dirs():
    return ubo2014_directions()[::10]  # 16 of the 151 UBO2014 directions: 256 pairs


@pytest.fixture(scope="module")
def weave(dirs):
    return tiny_weave(16, dirs, dirs, seed=4)  # 256 texels


# --- the factorised source ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "options",
    [
        {"components": 4},
        {"components": 4, "colour_model": 11},
        {"components": 4, "fmf": True},
        {"colour_model": 11, "scalar": 2},
        {},
    ],
    ids=["rgb-k4", "ylog-k4", "fmf-k4", "ylog-half-exact", "rgb-exact"],
)
def test_factorised_rows_equal_the_decoded_file_clamped_at_zero(dirs, tmp_path, options):
    btf = tiny_weave(6, dirs, dirs, seed=2)
    path = tmp_path / "x.btf"
    write_ubo2014(btf, path, progress=False, **options)
    decoded = read_ubo2014(path, progress=False).abrdf.reshape(36, len(dirs) ** 2, 3)
    source = FactorisedTexels(path)
    assert source.size == (6, 6) and source.pairs == len(dirs) ** 2
    rows = source.rows(np.arange(36))
    # The same float32 products in another order: within 1e-6 of the value (at least 1), and a
    # truncated factorisation's negative ringing clamped at 0 (read_ubo2014 keeps it).
    expected = np.maximum(decoded, 0)
    assert np.all(np.abs(rows - expected) <= 1e-6 * np.maximum(1, np.abs(expected)))
    texels, pairs = np.array([3, 7, 30]), np.array([0, 5, 100, 255])
    assert np.abs(source.rows(texels, pairs) - rows[texels][:, pairs]).max() <= 1e-6
    assert source.held_bytes < decoded.nbytes or "components" not in options


def test_streamed_lpca_matches_the_exact_lpca_on_a_known_spectrum():
    rng = np.random.default_rng(1)
    n, d = 700, 400
    u = np.linalg.qr(rng.standard_normal((n, 40)))[0]
    v = np.linalg.qr(rng.standard_normal((d, 40)))[0]
    spectrum = np.array([50, 30, 20, 10] + [2 * 0.8**i for i in range(36)])
    rows = ((u * spectrum) @ v.T).astype(np.float32)
    parts = [np.arange(a, min(a + 64, n)) for a in range(0, n, 64)]  # 11 chunks
    basis, coefficients = streamed_lpca(lambda p: rows[p], parts, d, 4, seed=0)
    exact, _ = lpca(rows, 4, seed=0)  # an exact SVD at this size
    # The largest principal angle between the two 4-dimensional subspaces, below 1e-5 rad, and
    # the same sign convention: the same basis vectors within 1e-5.
    cosines = np.linalg.svd(basis @ exact.T, compute_uv=False)
    assert np.sqrt(max(0.0, 1 - cosines.min() ** 2)) < 1e-5
    assert np.abs(basis - exact).max() < 1e-5
    # Reconstruction within 1 + 1e-6 of the optimum (the spectrum's tail), coefficients the rows'
    # projections.
    optimum = np.sqrt(np.sum(spectrum[4:] ** 2))
    assert np.linalg.norm(rows - coefficients @ basis) <= optimum * (1 + 1e-6)
    assert np.abs(coefficients - rows @ basis.T).max() < 1e-4


def test_the_lobe_products_equal_products_with_the_lobe_sums(known_model):
    table = lobe_table(known_model).reshape(len(known_model.lobe_family), -1)
    part = np.array([0, 5, 9, 33, 63])
    sums = lobe_sum(known_model, part, table).reshape(len(part), -1)
    rng = np.random.default_rng(2)
    m, x = rng.standard_normal((sums.shape[1], 4)), rng.standard_normal((len(part), 4))
    products = _LobeProducts(known_model, table)
    scale = np.abs(sums).max()
    assert np.abs(products.times(part, m) - sums @ m).max() < 1e-9 * scale * sums.shape[1]
    assert np.abs(products.transposed(part, x) - sums.T @ x).max() < 1e-9 * scale * len(part)


def test_above_the_sample_size_every_texel_goes_to_its_nearest_sampled_centre():
    few = ubo2014_directions()[::30]  # 6 directions: 36 pairs, cheap at 20736 texels
    btf = tiny_weave(144, few, few, seed=5)
    n = 144 * 144
    assert n > CLUSTER_SAMPLE
    source = ArrayTexels(btf)
    options = FitOptions(clusters=4, representatives=2, progress=False)
    fit_pairs = np.arange(source.pairs)
    labels, reps = _cluster(source, fit_pairs, options, chunk=1024)
    assert labels.shape == (n,) and set(np.unique(labels)) == set(reps)
    flat = btf.abrdf.reshape(n, -1, 3)
    features = clustering.texel_features(flat, fit_pairs, options.seed)
    centres = np.stack([features[labels == c].mean(axis=0) for c in np.unique(labels)])
    for c, members in reps.items():  # representatives are texels of their own cluster
        assert np.all(labels[members] == c)
    # Against k-means on every texel (the in-memory fit's clustering): the same partition for
    # at least 99 % of the texels (measured: all), matching clusters by their largest overlap.
    full = clustering.cluster_texels(features, 4, options.seed)
    overlap = np.zeros((4, 4), int)
    np.add.at(overlap, (labels, full), 1)
    assert overlap.max(axis=1).sum() >= 0.99 * n
    assert centres.shape[0] == 4


# --- the streamed fit through the command line ----------------------------------------------


def fitted(tmp_path, name, input_path, *extra):
    out = tmp_path / f"{name}.npz"
    assert main(["fit", str(input_path), str(out), *OPTIONS, *extra]) == 0
    model, _ = load_spmm_model(out)
    report = json.loads((tmp_path / f"{name}.report" / "report.json").read_text())
    return model, report


def psnr(report):
    return report["pyramid"][0]["measured"]["psnr_db"]


def minimum_budget(source, families=("lambertian", "blinn_phong")):
    """The budget at which the fit of OPTIONS plans MIN_CHUNK-texel chunks of a texel source."""
    options = FitOptions(clusters=3, max_lobes=2, lpca=2, families=families)
    atoms = len(candidate_atoms(families=families, seed=0))
    return fixed_bytes(source, options, atoms) + chunk_bytes(source, MIN_CHUNK)


def test_the_streamed_fit_of_an_npz_matches_the_in_memory_fit(weave, tmp_path, capsys):
    save_btf(tmp_path / "w.npz", weave)
    memory, memory_report = fitted(tmp_path, "streamed", tmp_path / "w.npz", "--memory", "8G")
    plain, plain_report = fitted(
        tmp_path, "plain", tmp_path / "w.npz", "--parallax", "off", "--levels", "1"
    )
    assert "1 pyramid level, --memory" in capsys.readouterr().out
    # 256 texels ≤ CLUSTER_SAMPLE: k-means runs on every texel, as in memory, so the labels are
    # identical; every cluster fits in one 1024-texel chunk, so its LPCA is the in-memory one.
    assert np.array_equal(memory.cluster, plain.cluster)
    assert memory_report["memory"]["chunk_texels"] == 1024
    assert abs(psnr(memory_report) - psnr(plain_report)) < 1e-6  # measured: equal
    assert memory_report["relief"]["reason"] == "--memory"
    assert 0 < memory_report["memory"]["peak_rss"] < 8 * 2**30  # getrusage, this process so far


def test_the_streamed_fit_of_a_btf_in_small_chunks_matches_the_in_memory_fit(weave, tmp_path):
    path = tmp_path / "w.btf"
    write_ubo2014(weave, path, progress=False)  # exact factorisation: no negative values
    source = FactorisedTexels(path)
    budget = minimum_budget(source) + 4 * chunk_bytes(source, 1)
    memory, memory_report = fitted(tmp_path, "streamed", path, "--memory", str(budget))
    plain, plain_report = fitted(tmp_path, "plain", path, "--parallax", "off", "--levels", "1")
    chunk = memory_report["memory"]["chunk_texels"]
    sizes = np.bincount(memory.cluster.ravel())
    assert chunk == MIN_CHUNK + 4 and sizes.max() > chunk  # the streamed randomised SVD ran
    assert np.array_equal(memory.cluster, plain.cluster)
    # The streamed randomised SVD in 20-texel chunks against the exact SVD: within 10⁻⁴ dB
    # (measured: 8.5·10⁻⁸ dB).
    assert abs(psnr(memory_report) - psnr(plain_report)) < 1e-4
    assert memory_report["novel"] == {"skipped": "--memory with a factorised .btf: no exact values"}


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--memory", "lots"], "--memory: 'lots' is not a size such as 8G, 512M or 1000000"),
        (["--memory", "1M"], r"--memory: 1.00 MiB is below the \d+\.\d\d MiB this fit needs at"),
        (["--memory", "8G", "--levels", "2"], "--levels 2 with --memory: pyramid levels above 0"),
        (["--memory", "8G", "--parallax", "on"], "--parallax on with --memory: the relief"),
        (["--memory", "8G", "--parallax", "auto"], "--parallax auto with --memory: the relief"),
    ],
    ids=["unparsable", "below-minimum", "levels", "parallax-on", "parallax-auto"],
)
def test_what_the_streamed_fit_cannot_do_is_refused_by_name(
    weave, tmp_path, capsys, extra, message
):
    save_btf(tmp_path / "w.npz", weave)
    assert main(["fit", str(tmp_path / "w.npz"), str(tmp_path / "m.npz"), *OPTIONS, *extra]) == 1
    err = capsys.readouterr().err
    assert re.search(f"spmm fit: error: {message}", err), err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["w.npz"]


def test_the_minimum_budget_is_the_one_the_refusal_names(weave, tmp_path, capsys):
    save_btf(tmp_path / "w.npz", weave)
    least = minimum_budget(ArrayTexels(weave))
    argv = ["fit", str(tmp_path / "w.npz"), str(tmp_path / "m.npz"), *OPTIONS, "--memory"]
    assert main([*argv, str(least - 1)]) == 1
    assert "this fit needs at least" in capsys.readouterr().err
    assert main([*argv, str(least)]) == 0
    report = json.loads((tmp_path / "m.report" / "report.json").read_text())
    assert report["memory"]["chunk_texels"] == MIN_CHUNK


# --- spmm synth --stream ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("preset", "out", "extra", "message"),
    [
        ("corduroy", "x.npz", ["--components", "4"], "--stream on: writes a factorised .btf only"),
        ("corduroy", "x.btf", [], "--stream on: needs --components K"),
        ("tiny-weave", "x.btf", ["--components", "4"], "--stream on: renders view by view"),
    ],
    ids=["npz-layout", "no-components", "tiny-weave"],
)
def test_synth_stream_refusals(tmp_path, capsys, preset, out, extra, message):
    argv = ["synth", preset, str(tmp_path / out), "--size", "8", "--stream", "on", *extra]
    assert main([*argv, "--quiet"]) == 1
    assert f"spmm synth: error: {message}" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_streamed_synth_reads_back_and_approximates_the_in_memory_truncation(tmp_path, capsys):
    common = ["--size", "16", "--seed", "1", "--quiet"]
    for name, extra in (
        ("streamed", ["--components", "2", "--stream", "on"]),
        ("memory", ["--components", "2", "--stream", "off"]),
        ("exact", ["--stream", "off"]),
    ):
        assert main(["synth", "corduroy", str(tmp_path / f"{name}.btf"), *common, *extra]) == 0
    assert "streamed, K = 2" in capsys.readouterr().out
    exact = read_ubo2014(tmp_path / "exact.btf", progress=False).abrdf
    streamed = read_ubo2014(tmp_path / "streamed.btf", progress=False)
    memory = read_ubo2014(tmp_path / "memory.btf", progress=False).abrdf
    assert streamed.abrdf.shape == exact.shape and streamed.meta["signature"] == "!DFMF08FC"

    def rmse(a):
        return float(np.sqrt(np.mean((a - exact) ** 2)))

    # 256 texels ≤ SAMPLE_TEXELS: the basis is every texel's SVD basis, as the in-memory
    # truncation's (a randomised SVD there): the same error within 1 %. (Corduroy is nearly of
    # low rank: at K = 2 the error is still well above float32's.)
    assert 1e-6 < rmse(streamed.abrdf) <= 1.01 * rmse(memory)
    assert rmse(streamed.abrdf) < 0.05 * exact.max()  # measured: 2.3 %


def test_a_sampled_basis_stays_close_to_the_full_truncation(tmp_path):
    from spmm.core.procedural.render import render_preset_view
    from spmm.io.ubo2014_stream import write_ubo2014_streamed

    angles = ubo2003_directions()[::3]  # 27 directions
    dirs = spherical_to_cartesian(angles[:, 0], angles[:, 1])

    def view(v):
        return render_preset_view("corduroy", 24, dirs, dirs[v], seed=1)

    for name, sample in (("sampled", 96), ("all", 576)):
        write_ubo2014_streamed(
            tmp_path / f"{name}.btf", view, 24, dirs, dirs, {}, 2, sample=sample, progress=False
        )
    truth = np.stack([view(v) for v in range(len(dirs))], axis=3)
    all_texels = read_ubo2014(tmp_path / "all.btf", progress=False).abrdf
    sampled = read_ubo2014(tmp_path / "sampled.btf", progress=False).abrdf

    def rmse(a):
        return float(np.sqrt(np.mean((a - truth) ** 2)))

    # A K = 2 basis from 96 of the 576 texels (1/6, as 2048 is of a 110² material): within 1.05×
    # the error of the basis of every texel (measured: 1.0014×).
    assert 1e-6 < rmse(all_texels) <= rmse(sampled) <= 1.05 * rmse(all_texels)


# --- interruptions ------------------------------------------------------------------------------

DRIVER = (
    "import signal, sys\n"
    "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
    "from spmm.cli import main\n"
    "sys.exit(main(sys.argv[1:]))\n"
)


def interrupted(tmp_path, argv, bar):
    """Run the CLI in tmp_path/work, send SIGINT once its stderr shows `bar`; (status, stderr)."""
    work = tmp_path / "work"
    log = tmp_path / "stderr.txt"
    with open(log, "w") as err:
        process = subprocess.Popen(
            [sys.executable, "-c", DRIVER, *argv], cwd=work, stdout=subprocess.DEVNULL, stderr=err
        )
        deadline = time.monotonic() + 120
        try:
            while time.monotonic() < deadline and process.poll() is None:
                if bar in log.read_text(errors="replace"):
                    break
                time.sleep(0.02)
            assert process.poll() is None, f"ended before {bar!r}: {log.read_text()}"
            process.send_signal(signal.SIGINT)
            process.wait(timeout=120)
        finally:
            if process.poll() is None:
                process.kill()
                process.wait()
    return process.returncode, log.read_text(errors="replace")


def test_an_interrupted_streamed_fit_leaves_neither_model_nor_report(weave, tmp_path):
    (tmp_path / "work").mkdir()
    write_ubo2014(weave, tmp_path / "work" / "w.btf", progress=False)
    argv = ["fit", "w.btf", "m.npz", *OPTIONS[:-1], "--memory", "8G"]
    status, err = interrupted(tmp_path, argv, "lobes per cluster")
    assert status == 130, err
    assert "spmm fit: interrupted (SIGINT)" in err and "Traceback" not in err
    assert [p.name for p in (tmp_path / "work").iterdir()] == ["w.btf"]


def test_an_interrupted_streamed_synth_leaves_no_file(tmp_path):
    (tmp_path / "work").mkdir()
    argv = ["synth", "corduroy", "x.btf", "--size", "24", "--components", "4", "--stream", "on"]
    status, err = interrupted(tmp_path, argv, "streaming views")
    assert status == 130, err
    assert "spmm synth: interrupted (SIGINT)" in err and "Traceback" not in err
    assert list((tmp_path / "work").iterdir()) == []


def test_stream_auto_keeps_the_bytes_of_every_btf_that_fits_in_memory(tmp_path, capsys):
    common = ["corduroy", "--size", "8", "--components", "2", "--quiet"]
    assert main(["synth", common[0], str(tmp_path / "auto.btf"), *common[1:]]) == 0
    argv = ["synth", common[0], str(tmp_path / "off.btf"), *common[1:], "--stream", "off"]
    assert main(argv) == 0
    assert "streamed" not in capsys.readouterr().out
    assert (tmp_path / "auto.btf").read_bytes() == (tmp_path / "off.btf").read_bytes()
