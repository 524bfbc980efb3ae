"""`spmm eval` with the texture filters of issue 13 (nearest, bilinear, stochastic over the
pyramid): the numpy reference of what the viewer's accumulation converges to at a pixel, on the
four-level material of tests/support/pyramid_material.py."""

import json
import re

import numpy as np
import pytest
from pyramid_material import write_pyramid_material

from spmm.cli import main
from spmm.core.evaluate import Knobs, evaluate_spmm, spmm_light, spmm_prepare_texel
from spmm.io.packed_reader import load_packed

WI = [0.3, -0.2, float(np.sqrt(1 - 0.13))]
WO = [0.0, 0.6, 0.8]


def directions(n):
    """(wi, wo), each (n, 3): the probes' directions as the command reads them."""
    return np.tile(WI, (n, 1)), np.tile(WO, (n, 1))


@pytest.fixture(scope="module")
def material(tmp_path_factory):
    out = tmp_path_factory.mktemp("eval") / "pyramid"
    write_pyramid_material(out)
    return out


def run_eval(capsys, tmp_path, material, doc):
    path = tmp_path / "probes.json"
    path.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["eval", str(material), str(path)]) == 0
    return np.array(json.loads(capsys.readouterr().out)["values"])


def probes(uvs, **fields):
    return [{"uv": list(uv), "wi": WI, "wo": WO, **fields} for uv in uvs]


def test_nearest_is_the_default_and_the_level0_texel_under_uv(material, tmp_path, capsys):
    uvs = np.random.default_rng(3).uniform(0, 1, (20, 2))
    values = run_eval(capsys, tmp_path, material, {"probes": probes(uvs)})
    data, _ = load_packed(material)
    assert np.array_equal(values, evaluate_spmm(data, uvs, *directions(len(uvs)), Knobs()))
    named = run_eval(capsys, tmp_path, material, {"probes": probes(uvs), "filter": "nearest"})
    assert np.array_equal(named, values)


def test_infinite_derivatives_read_the_coarsest_level_and_no_pyramid_level0(
    material, tmp_path, capsys
):
    data, _ = load_packed(material)
    coarsest = data.material.pyramid[-1]
    assert coarsest.width == coarsest.height == 1  # one texel: the value cannot depend on the draw
    uvs = np.random.default_rng(4).uniform(0, 1, (6, 2))
    far = {"dx": [float("inf"), 0], "dy": [0, float("inf")]}
    doc = {"probes": probes(uvs, **far), "filter": "stochastic", "samples": 4}
    # JSON has no infinity; Python's reader takes its Infinity, which json.dumps writes.
    values = run_eval(capsys, tmp_path, material, doc)
    wi, wo = directions(len(uvs))
    texel = np.tile([coarsest.x, coarsest.y, coarsest.level], (len(uvs), 1))
    want = spmm_light(data, spmm_prepare_texel(data, texel, wo, Knobs()), wi, Knobs())
    assert np.allclose(values, want, rtol=1e-12, atol=0)
    assert np.ptp(want, axis=0).max() == 0  # one texel: one value
    assert np.ptp(evaluate_spmm(data, uvs, wi, wo, Knobs()), axis=0).max() > 0  # uv matters at 0

    level0 = run_eval(capsys, tmp_path, material, {**doc, "pyramid": False})
    assert not np.allclose(level0, values)  # one level only: its own texels


def test_stochastic_at_magnification_converges_to_bilinear(material, tmp_path, capsys):
    # Zero derivatives: level 0, stochastic bilinear; the draws' frequencies are the bilinear
    # weights, so the mean of N samples is the bilinear blend within its Monte Carlo error. The
    # bound: 5 standard errors, the spread of the four texel values over sqrt(N).
    uvs = np.random.default_rng(5).uniform(0, 1, (12, 2))
    n = 512
    doc = {"probes": probes(uvs, pixel=[7, 9]), "filter": "stochastic", "samples": n}
    stochastic = run_eval(capsys, tmp_path, material, doc)
    bilinear = run_eval(capsys, tmp_path, material, {"probes": probes(uvs), "filter": "bilinear"})
    nearest = run_eval(capsys, tmp_path, material, {"probes": probes(uvs)})
    data, _ = load_packed(material)
    from spmm.core.texel_select import SelectionData, bilinear_texels

    texels, weights = bilinear_texels(SelectionData.of(data.material), uvs)
    wi, wo = directions(len(uvs))
    corners = np.stack(
        [
            spmm_light(data, spmm_prepare_texel(data, texels[:, j], wo, Knobs()), wi, Knobs())
            for j in range(4)
        ],
        axis=1,
    )
    assert np.allclose(bilinear, np.einsum("nj,njc->nc", weights, corners), rtol=1e-6)
    spread = np.ptp(corners, axis=1)
    assert np.all(np.abs(stochastic - bilinear) <= 5 * spread / np.sqrt(n) + 1e-12)
    # Not vacuous: nearest differs from bilinear by more than that bound somewhere.
    assert np.any(np.abs(nearest - bilinear) > 5 * spread / np.sqrt(n) + 1e-12)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"filter": "trilinear"}, r"field filter is \"trilinear\"; expected one of"),
        ({"samples": 0}, r"field samples is 0; expected 1 … 4096"),
        ({"samples": 2.5}, r"field samples is 2.5; expected 1 … 4096"),
        ({"pyramid": "yes"}, r"field pyramid is \"yes\"; expected true or false"),
    ],
    ids=["filter", "zero samples", "fractional samples", "pyramid"],
)
def test_bad_filter_fields_are_named(material, tmp_path, capsys, fields, message):
    path = tmp_path / "probes.json"
    path.write_text(json.dumps({"probes": probes([[0.5, 0.5]]), **fields}))
    capsys.readouterr()
    assert main(["eval", str(material), str(path)]) == 1
    err = capsys.readouterr().err
    assert "probes.json" in err
    assert re.search(message, err), err


@pytest.mark.parametrize(
    ("probe", "field"),
    [({"pixel": [-1, 0]}, "pixel"), ({"pixel": [0.5, 0]}, "pixel"), ({"dx": [0]}, "dx")],
    ids=["negative pixel", "fractional pixel", "short dx"],
)
def test_bad_probe_filter_fields_are_named(material, tmp_path, capsys, probe, field):
    path = tmp_path / "probes.json"
    doc = {"probes": probes([[0.5, 0.5]], **probe), "filter": "stochastic"}
    path.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["eval", str(material), str(path)]) == 1
    assert f"field probes/*/{field}" in capsys.readouterr().err
