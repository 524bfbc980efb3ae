"""The novel (light, view) pairs of issue 14's truth column: their angles and reproducibility."""

import numpy as np
import pytest

from spmm.core.novel_pairs import novel_pairs, theta_degrees


def test_each_category_keeps_its_angles_within_bounds():
    pairs = novel_pairs(seed=4)
    assert {k: len(v[0]) for k, v in pairs.items()} == {
        "interior": 200,
        "beyond_75": 50,
        "near_mirror": 30,
    }
    for wi, wo in pairs.values():
        assert wi.dtype == wo.dtype == np.float64
        assert np.allclose(np.linalg.norm(wi, axis=1), 1, atol=1e-12)
        assert np.allclose(np.linalg.norm(wo, axis=1), 1, atol=1e-12)
    wi, wo = pairs["interior"]
    assert theta_degrees(wi).max() <= 75 and theta_degrees(wo).max() <= 75
    # Uniform in solid angle: the mean cos θ of a cap up to 75° is (1 + cos 75°)/2.
    assert abs(np.mean(np.r_[wi[:, 2], wo[:, 2]]) - (1 + np.cos(np.radians(75))) / 2) < 0.03
    wi, wo = pairs["beyond_75"]
    outer = np.where(np.arange(50) % 2 == 0, theta_degrees(wi), theta_degrees(wo))
    inner = np.where(np.arange(50) % 2 == 0, theta_degrees(wo), theta_degrees(wi))
    assert outer.min() > 75 and outer.max() <= 88 and inner.max() <= 75
    wi, wo = pairs["near_mirror"]
    mirror = wo * [-1, -1, 1]
    turned = np.degrees(np.arccos(np.clip(np.sum(wi * mirror, axis=1), -1, 1)))
    assert theta_degrees(wo).max() <= 70 and theta_degrees(wi).max() <= 75
    assert turned.max() <= 3 + 1e-9 and turned.max() > 1  # turned, not exactly mirrored


def test_azimuths_cover_the_circle():
    wi, wo = novel_pairs(seed=1)["interior"]
    for w in (wi, wo):
        phi = np.arctan2(w[:, 1], w[:, 0])
        assert np.histogram(phi, bins=8, range=(-np.pi, np.pi))[0].min() > 10


def test_a_seed_reproduces_its_pairs_and_another_differs():
    a, b, c = novel_pairs(seed=7), novel_pairs(seed=7), novel_pairs(seed=8)
    for k in a:
        assert np.array_equal(a[k][0], b[k][0]) and np.array_equal(a[k][1], b[k][1])
        assert not np.allclose(a[k][0], c[k][0])
    small = novel_pairs(interior=3, beyond=2, mirror=1)
    assert [len(v[1]) for v in small.values()] == [3, 2, 1]


def test_a_max_theta_that_leaves_no_room_is_refused():
    with pytest.raises(ValueError, match="max_theta"):
        novel_pairs(max_theta=89.0)
