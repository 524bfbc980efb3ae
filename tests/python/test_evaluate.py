import numpy as np
import pytest

from spmm.core.evaluate import (
    EvaluationData,
    Knobs,
    evaluate_spmm,
    nearest_texel,
    shade_texel,
    spmm_light,
    spmm_prepare_texel,
    texel_index,
)
from spmm.core.packed_layout import measured_values, pack_material
from spmm.errors import SPMMError
from spmm.io.packed_reader import load_packed


def _grid(bonn, y, x, size=8):
    li, vi = np.meshgrid(np.arange(81), np.arange(81), indexing="ij")
    uv = np.broadcast_to([(x + 0.5) / size, (y + 0.5) / size], (81 * 81, 2))
    return uv, bonn[li].reshape(-1, 3), bonn[vi].reshape(-1, 3)


def test_at_measured_directions_the_evaluator_equals_the_packed_values(packed_dir, bonn):
    data, _ = load_packed(packed_dir)
    for y, x in [(0, 0), (3, 5), (7, 7)]:
        uv, wi, wo = _grid(bonn, y, x)
        want = np.maximum(measured_values(data.material, bonn, bonn, [y * 8 + x])[0], 0)
        assert np.allclose(evaluate_spmm(data, uv, wi, wo), want, atol=1e-7, rtol=1e-6)


def test_knobs_drop_lobes_residual_and_lpca_terms(packed_dir, bonn):
    data, _ = load_packed(packed_dir)
    uv, wi, wo = _grid(bonn, 3, 5)
    full = evaluate_spmm(data, uv, wi, wo)
    no_lpca = evaluate_spmm(data, uv, wi, wo, Knobs(residual="mean"))
    one_term = evaluate_spmm(data, uv, wi, wo, Knobs(lpca_components=1))
    lobes = evaluate_spmm(data, uv, wi, wo, Knobs(residual="none"))
    first = evaluate_spmm(data, uv, wi, wo, Knobs(max_lobes=1, residual="none"))
    assert not np.allclose(full, no_lpca) and not np.allclose(one_term, no_lpca)
    assert not np.allclose(full, one_term) and not np.allclose(no_lpca, lobes)
    assert np.all(first <= lobes + 1e-12)  # lobes are non-negative: fewer lobes, less light
    assert not np.allclose(first, lobes)


def test_texture_coordinates_repeat_and_below_horizon_is_black(packed_dir):
    data, _ = load_packed(packed_dir)
    y, x = texel_index([[0.0, 0.0], [1.0, 1.0], [-0.01, 2.99], [0.5, 0.25]], (8, 8))
    assert list(y) == [0, 0, 7, 2] and list(x) == [0, 0, 7, 4]
    up = [0.0, 0.0, 1.0]
    down = [0.6, 0.0, -0.8]
    horizon = [1.0, 0.0, 0.0]
    for wi, wo in ((down, up), (up, down), (horizon, up), (up, horizon)):
        assert np.all(evaluate_spmm(data, [[0.1, 0.1]], [wi], [wo]) == 0)
    assert np.all(evaluate_spmm(data, [[0.1, 0.1]], [up], [up]) > 0)


# --- the prefiltered pyramid (issue 13): level-aware evaluation through spmm_prepare_texel ----


@pytest.fixture(scope="module")
def pyramid(tmp_path_factory, bonn):
    """(EvaluationData of tests/support/pyramid_material.py as packed and read back, its models)."""
    from pyramid_material import pyramid_models, write_pyramid_material

    out = tmp_path_factory.mktemp("pyramid") / "pyramid"
    write_pyramid_material(out)
    data, _ = load_packed(out)
    return data, pyramid_models(bonn, bonn)


def test_a_level_of_the_atlas_evaluates_as_its_model_packed_alone(pyramid, bonn, rng):
    data, models = pyramid
    assert len(data.material.pyramid) == 4
    n = 300
    wi = bonn[rng.integers(0, 81, n)]
    wo = bonn[rng.integers(0, 81, n)]
    for level, model in zip(data.material.pyramid, models, strict=True):
        alone = EvaluationData(
            pack_material(model)[0], data.light_triangulation, data.view_triangulation
        )
        y, x = rng.integers(0, level.height, n), rng.integers(0, level.width, n)
        atlas = np.stack([level.x + x, level.y + y, np.full(n, level.level)], axis=-1)
        own = np.stack([x, y, np.zeros(n, np.int64)], axis=-1)
        for knobs in (Knobs(), Knobs(residual="mean"), Knobs(lpca_components=1)):
            got = spmm_light(data, spmm_prepare_texel(data, atlas, wo, knobs), wi, knobs)
            want = spmm_light(alone, spmm_prepare_texel(alone, own, wo, knobs), wi, knobs)
            assert np.array_equal(got, want), (level, knobs)
            assert np.count_nonzero(want.sum(-1) > 1e-4) > n / 4  # not vacuous: most are lit


def test_the_nearest_path_reads_level_0_of_the_atlas(pyramid, bonn):
    data, _ = pyramid
    uv = np.array([[0.01, 0.01], [0.99, 0.99], [-0.01, 1.0], [0.5, 0.25]])
    texel = nearest_texel(data, uv)
    assert texel.tolist() == [[0, 0, 0], [7, 7, 0], [7, 0, 0], [4, 2, 0]]
    wi, wo = bonn[[5, 30, 44, 60]], bonn[[0, 12, 70, 3]]
    assert np.array_equal(
        evaluate_spmm(data, uv, wi, wo), spmm_light(data, spmm_prepare_texel(data, texel, wo), wi)
    )


def test_a_texel_of_a_level_the_material_lacks_is_refused(pyramid):
    data, _ = pyramid
    with pytest.raises(SPMMError, match=r"\(x, y, level\) with levels 0…3"):
        spmm_prepare_texel(data, [[0, 0, 4]], [[0.0, 0.0, 1.0]])
    with pytest.raises(SPMMError, match="texel: expected"):
        spmm_prepare_texel(data, [[0, 0]], [[0.0, 0.0, 1.0]])


def test_shade_texel_sums_every_light_with_its_colour(pyramid, bonn, rng):
    # The shader's shade_texel: one spmm_prepare_texel, then each light's spmm_light · colour.
    data, _ = pyramid
    n = 200
    level = data.material.pyramid[1]
    x, y = level.x + rng.integers(0, level.width, n), level.y + rng.integers(0, level.height, n)
    texel = np.stack([x, y, np.ones(n, int)], axis=-1)
    wo = bonn[rng.integers(0, 81, n)]
    wi1, wi2 = bonn[rng.integers(0, 81, n)], bonn[rng.integers(0, 81, n)]
    c1, c2 = np.array([1.0, 0.5, 0.25]), np.array([0.2, 0.3, 2.0])
    assert np.array_equal(shade_texel(data, texel, wo, []), np.zeros((n, 3)))
    one = shade_texel(data, texel, wo, [(wi1, [1.0, 1.0, 1.0])])
    assert np.array_equal(one, spmm_light(data, spmm_prepare_texel(data, texel, wo), wi1))
    two = shade_texel(data, texel, wo, [(wi1, c1), (wi2, c2)])
    f = spmm_prepare_texel(data, texel, wo)
    want = spmm_light(data, f, wi1) * c1 + spmm_light(data, f, wi2) * c2
    assert np.allclose(two, want, rtol=1e-12)
    assert np.count_nonzero(one.sum(-1) > 1e-4) > n / 4  # not vacuous: most are lit
