"""An SPMM evaluated at arbitrary directions (spmm.core.model_at) against the model's own
reconstruction at measured directions and the packed evaluator at novel ones."""

import numpy as np
import pytest

import spmm.core.model_at as model_at
from spmm.core.evaluate import Knobs, evaluate_spmm
from spmm.core.model_at import evaluate_model
from spmm.core.novel_pairs import novel_pairs
from spmm.core.spmm_model import reconstruct
from spmm.errors import SPMMError
from spmm.io.packed_reader import load_packed

LEVELS = {"lobes": "lobes", "mean": "mean", "lpca2": 2, "full": "full"}


@pytest.mark.parametrize("level", list(LEVELS))
def test_at_measured_directions_it_is_the_reconstruction(known_model, bonn, rng, level):
    n = 4000
    texel = rng.integers(0, 64, n)
    li, vi = rng.integers(0, 81, n), rng.integers(0, 81, n)
    got = evaluate_model(known_model, texel, bonn[li], bonn[vi], level)
    want = np.maximum(reconstruct(known_model, LEVELS[level]), 0).reshape(64, 81, 81, 3)
    want = want[texel, li, vi]
    assert np.allclose(got, want, rtol=1e-5, atol=1e-5 * want.max())
    assert np.count_nonzero(got.sum(-1) > 1e-4) > n / 4  # not vacuous: most are lit


def test_levels_add_their_terms(known_model, rng):
    wi, wo = novel_pairs(seed=3, interior=300)["interior"]
    texel = rng.integers(0, 64, 300)
    values = {k: evaluate_model(known_model, texel, wi, wo, k) for k in LEVELS}
    for a, b in (("lobes", "mean"), ("mean", "lpca2"), ("lpca2", "full")):
        assert not np.allclose(values[a], values[b]), (a, b)
    assert np.array_equal(values["full"], evaluate_model(known_model, texel, wi, wo, "lpca3"))


def test_at_novel_directions_it_matches_the_packed_evaluator(known_model, packed_dir, rng):
    data, _ = load_packed(packed_dir)
    for category, (wi, wo) in novel_pairs(seed=9).items():
        texel = rng.integers(0, 64, len(wi))
        y, x = np.divmod(texel, 8)
        uv = np.stack([(x + 0.5) / 8, (y + 0.5) / 8], axis=-1)
        for level, knobs in (
            ("lobes", Knobs(residual="none")),
            ("mean", Knobs(residual="mean")),
            ("lpca1", Knobs(lpca_components=1)),
            ("full", Knobs()),
        ):
            got = evaluate_model(known_model, texel, wi, wo, level)
            want = evaluate_spmm(data, uv, wi, wo, knobs)
            # Half precision: 11-bit significands of weights, parameters, normals and residuals.
            assert np.max(np.abs(got - want)) < 2e-3 * want.max(), (category, level)
            assert want.max() > 0


def test_below_either_horizon_it_is_black_and_chunks_do_not_matter(known_model, monkeypatch):
    wi, wo = novel_pairs(seed=1, interior=50)["interior"]
    texel = np.arange(50) % 64
    whole = evaluate_model(known_model, texel, wi, wo)
    monkeypatch.setattr(model_at, "CHUNK", 7)
    assert np.array_equal(evaluate_model(known_model, texel, wi, wo), whole)
    down = wi * [1, 1, -1]
    assert np.all(evaluate_model(known_model, texel, down, wo) == 0)
    assert np.all(evaluate_model(known_model, texel, wi, down) == 0)
    assert np.all(whole >= 0) and whole.max() > 0


def test_bad_levels_and_shapes_are_refused(known_model):
    up = np.array([[0.0, 0.0, 1.0]])
    with pytest.raises(SPMMError, match="lpca1…lpca3"):
        evaluate_model(known_model, [0], up, up, "lpca4")
    with pytest.raises(SPMMError, match="one row per element"):
        evaluate_model(known_model, [0, 1], up, up)
    with pytest.raises(SPMMError, match="0…63"):
        evaluate_model(known_model, [64], up, up)
