"""The prefiltered pyramid through the command line and the packed files (issue 13,
docs/format.md): `spmm fit --levels`, one level packing as a model without a pyramid, every
level of a packed pyramid read back as its model, bad manifest `levels` refused by field, and
`spmm info` listing the levels."""

import json
import shutil
import zipfile

import numpy as np
import pytest

from spmm.cli import main
from spmm.core.fit_report import fit_report
from spmm.core.fit_spmm import FitOptions, fit_spmm
from spmm.errors import SPMMError
from spmm.io.archives import load_spmm_levels, save_spmm_model
from spmm.io.btf_files import read_btf
from spmm.io.packed_reader import load_packed

FIT = ["--clusters", "2", "--lpca", "1", "--max-lobes", "2", "--no-refine"]
FAMILIES = ("lambertian", "blinn_phong")
TEXTURES = ("texels.ktx2", "lobes.ktx2", "lobe-table.ktx2", "residual.ktx2", "lpca.ktx2")


def half(values):
    return np.asarray(values, np.float64).astype(np.float16)


@pytest.fixture(scope="module")
def btf_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("btf") / "weave.npz"
    assert main(["synth", "tiny-weave", str(path), "--size", "4", "--seed", "1", "--quiet"]) == 0
    return path


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("0", "--levels: 0; a 4×4 material allows 1…3"),
        ("4", "--levels: 4; a 4×4 material allows 1…3"),
        ("-2", "--levels: -2; a 4×4 material allows 1…3"),
    ],
)
def test_fit_refuses_a_level_count_the_size_does_not_allow(
    btf_file, tmp_path, capsys, value, message
):
    out = tmp_path / "m.npz"
    assert main(["fit", str(btf_file), str(out), "--levels", value, "--quiet"]) == 1
    assert f"spmm fit: error: {message}" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # neither the model nor its report


def test_fit_refuses_a_level_count_that_is_not_a_number(btf_file, tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["fit", str(btf_file), str(tmp_path / "m.npz"), "--levels", "two"])
    assert stop.value.code == 2
    assert "--levels: invalid int value: 'two'" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def without_pyramid_field(path):
    """The archive with its pyramid_levels field removed: a model as fitted before the
    pyramid existed."""
    old = path.with_name("old-" + path.name)
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(old, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            if info.filename != "pyramid_levels.npy":
                dst.writestr(info, src.read(info))
    return old


def test_one_level_packs_exactly_as_a_model_without_a_pyramid(btf_file, tmp_path, capsys):
    one = tmp_path / "one.npz"
    families = ",".join(FAMILIES)
    assert main(["fit", str(btf_file), str(one), *FIT, "--families", families, "--levels", "1",
                 "--quiet"]) == 0  # fmt: skip
    models, report = load_spmm_levels(one)
    assert len(models) == 1 and [e["level"] for e in report["pyramid"]] == [0]
    # The same fit without the pyramid code: fit_spmm alone, saved with no levels.
    btf = read_btf(btf_file, progress=False)
    options = FitOptions(clusters=2, max_lobes=2, lpca=1, families=FAMILIES, refine=False,
                         progress=False)  # fmt: skip
    model, context = fit_spmm(btf, options)
    plain = tmp_path / "plain.npz"
    save_spmm_model(plain, model, fit_report(btf, model, context, options)[0])
    plain = without_pyramid_field(plain)
    for name, path in (("one", one), ("plain", plain)):
        assert main(["pack", str(path), str(tmp_path / name)]) == 0
    capsys.readouterr()
    for file in (*TEXTURES, "directions.json"):
        one_bytes, plain_bytes = ((tmp_path / n / file).read_bytes() for n in ("one", "plain"))
        assert one_bytes == plain_bytes, file
    a, b = (json.loads((tmp_path / n / "manifest.json").read_text()) for n in ("one", "plain"))
    assert a["textures"] == b["textures"] and a["textures"]["texels"]["width"] == 4  # no atlas
    level = {"level": 0, "x": 0, "y": 0, "width": 4, "height": 4, "clusters": b["clusters"],
             "maxLobes": b["model"]["maxLobes"], "lpcaComponents": 1,
             "residualLayer": 0}  # fmt: skip
    assert b["levels"] == [level]
    assert {k: v for k, v in a["levels"][0].items() if k != "psnrDb"} == level
    fitted = report["pyramid"][0]["levels"]["lpca1"]["measured"]["psnr_db"]
    assert a["levels"][0]["psnrDb"] == fitted


@pytest.fixture(scope="module")
def pyramid_model(tmp_path_factory, bonn):
    """(archive, models) of the four known levels of tests/support/pyramid_material.py."""
    from pyramid_material import pyramid_models

    models = pyramid_models(bonn, bonn)
    path = tmp_path_factory.mktemp("pyramid") / "pyramid.npz"
    save_spmm_model(path, models[0], {}, models[1:])
    return path, models


@pytest.fixture(scope="module")
def packed_pyramid(pyramid_model, tmp_path_factory):
    path, _ = pyramid_model
    out = tmp_path_factory.mktemp("packed") / "pyramid"
    assert main(["pack", str(path), str(out)]) == 0
    return out


def test_every_level_of_a_packed_pyramid_reads_back_as_its_model(pyramid_model, packed_pyramid):
    _, models = pyramid_model
    data, manifest = load_packed(packed_pyramid)
    p = data.material
    assert len(p.pyramid) == len(manifest["levels"]) == 4
    inside = np.zeros(p.atlas_size, bool)
    offset = layer = 0  # the levels' lobes and residual layers, one level after the other
    for k, (level, model) in enumerate(zip(p.pyramid, models, strict=True)):
        h, w = model.size
        assert (level.level, level.width, level.height) == (k, w, h)
        rows, cols = slice(level.y, level.y + h), slice(level.x, level.x + w)
        inside[rows, cols] = True
        texels = p.texels[rows, cols]
        assert np.array_equal(texels[..., 0], model.cluster)  # level-local cluster ids
        assert np.array_equal(texels[..., 1], model.lobe_count())
        indices, weights = p.lobe_indices()[:, rows, cols], p.lobe_weights()[:, rows, cols]
        for y in range(h):
            for x in range(w):
                got = {
                    int(indices[j, y, x]) - offset: tuple(weights[j, y, x].astype(np.float16))
                    for j in range(texels[y, x, 1])
                }
                want = {
                    int(i): tuple(half(model.texel_weights[y, x, j]))
                    for j, i in enumerate(model.texel_lobes[y, x])
                    if i >= 0
                }
                assert got == want, (k, y, x)
        for j in range(len(model.lobe_family)):
            family, params, normal, twist = p.table_entry(offset + j)
            n = len(model.lobe_params_of(j))
            assert family == model.lobe_family[j]
            assert np.array_equal(params[:n], half(model.lobe_params_of(j)))
            assert np.array_equal(normal, half(model.lobe_normal[j]))
            assert twist == half(model.lobe_twist[j])
        assert level.residual_layer == layer
        for c in range(model.cluster_count):
            mean = p.residual[p.residual_layer(c, 0, k)]
            assert np.array_equal(mean, half(model.residual_mean[c]))
            for i in range(model.lpca_components):
                got = p.residual[p.residual_layer(c, i + 1, k)]
                assert np.array_equal(got, half(model.lpca_basis[c, i]))
        coeff = p.lpca_coefficients()[rows, cols]
        assert np.array_equal(coeff[..., : model.lpca_components], half(model.lpca_coeff))
        assert not coeff[..., model.lpca_components :].any()
        offset += len(model.lobe_family)
        layer += model.cluster_count * (1 + model.lpca_components)
    assert p.lobe_count == offset and len(p.residual) == layer
    assert not p.texels[~inside].any() and not p.lobes[:, ~inside].any()


def edited(packed, tmp_path, edit):
    """A copy of the packed folder whose manifest.json went through edit(manifest)."""
    out = tmp_path / "edited"
    shutil.copytree(packed, out)
    manifest = json.loads((out / "manifest.json").read_text())
    edit(manifest)
    (out / "manifest.json").write_text(json.dumps(manifest))
    return out


def set_field(level, name, value):
    def edit(manifest):
        manifest["levels"][level][name] = value

    return edit


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        # Level 2 moved onto level 1's rectangle (8, 0): overlapping.
        (set_field(2, "y", 0), r"field levels/2/y is 0; level 2 lies at \(8, 4\)"),
        # Level 1 moved past the 12 × 8 atlas's right edge.
        (set_field(1, "x", 12), r"field levels/1/x is 12; level 1 lies at \(8, 0\)"),
        (set_field(3, "width", 2), r"field levels/3/width is 2; level 3 of a 8×8 .* is 1×1"),
        # The levels' layers: 3·(1 + 3) + 2·(1 + 2) + 2·(1 + 1) + 1 = 23, so 23 is past the end.
        (set_field(3, "residualLayer", 23), r"field levels/3/residualLayer: layers 23…23 of"),
        (set_field(2, "level", 3), r"field levels/2/level is 3; expected 2"),
        (set_field(0, "level", 1), r"field levels/0/level is 1; expected 0"),
        (set_field(0, "clusters", 2), r"field levels/0/clusters is 2; expected equal to the model"),
        (set_field(1, "clusters", 4), r"field levels/1/clusters is 4; expected at most the model"),
        # Level 1's texels hold cluster ids 0 and 1.
        (set_field(1, "clusters", 1), r"cluster ids up to 1.*field levels/1/clusters"),
        # Three clusters for level 1 would need 3 more residual layers than the texture has.
        (set_field(1, "clusters", 3), r"expected 26 layers .*manifest field levels"),
        (set_field(2, "maxLobes", 1), r"lobe counts up to 2.*field levels/2/maxLobes"),
    ],
)
def test_the_reader_refuses_bad_levels_by_field(packed_pyramid, tmp_path, edit, message):
    folder = edited(packed_pyramid, tmp_path, edit)
    with pytest.raises(SPMMError, match=message):
        load_packed(folder)


def test_the_reader_refuses_levels_that_do_not_fill_the_atlas(packed_pyramid, tmp_path):
    folder = edited(packed_pyramid, tmp_path, lambda m: m["levels"].pop())
    with pytest.raises(SPMMError, match=r"non-zero texels outside every level"):
        load_packed(folder)


def test_info_lists_the_levels_of_a_model_and_of_its_packed_material(
    pyramid_model, packed_pyramid, capsys
):
    path, models = pyramid_model
    assert main(["info", str(path), "--json"]) == 0
    model_info = json.loads(capsys.readouterr().out)
    assert main(["info", str(packed_pyramid), "--json"]) == 0
    packed_info = json.loads(capsys.readouterr().out)
    manifest = json.loads((packed_pyramid / "manifest.json").read_text())
    assert model_info["atlas"] == packed_info["atlas"] == {"width": 12, "height": 8}
    for k, (a, b, model) in enumerate(
        zip(model_info["levels"], packed_info["levels"], models, strict=True)
    ):
        fields = ("level", "x", "y", "width", "height", "clusters", "lpcaComponents")
        assert {f: a[f] for f in fields} == {f: b[f] for f in fields}
        assert {f: b[f] for f in manifest["levels"][k]} == manifest["levels"][k]
        assert (a["clusters"], a["lobeTableSize"]) == (model.cluster_count, len(model.lobe_family))
        assert a["maxLobes"] == b["maxLobes"] == model.lobe_count().max()
        used = model.texel_lobes[model.texel_lobes >= 0]
        assert b["lobesUsed"] == len(np.unique(used))
    assert main(["info", str(packed_pyramid)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "4 pyramid level(s) in a 12×8 atlas" in lines[1]
    assert lines[3].startswith("  level 1: 4×4 at (8, 0), 2 clusters")
    thumbnail = packed_pyramid.parent / "sheet.png"
    assert main(["info", str(packed_pyramid), "--thumbnail", str(thumbnail)]) == 1
    err = capsys.readouterr().err
    assert f"--thumbnail: {packed_pyramid} is a packed material; contact sheets are of BTFs" in err
    assert not thumbnail.exists()
