"""spmm.core.median_cut, the twin of src/environment/medianCut.js (Debevec 2005, "A Median Cut
Algorithm for Light Probe Sampling"; issue 15): the lights' colours sum to the map's integral,
their directions lie in their regions, the regions tile the map, the cut halves the weight as a
brute-force search does, bright texels end up in the brightest light, and bad input is refused
by name."""

import math

import numpy as np
import pytest
from environment_maps import random_map, sky_with_discs

from spmm.core.median_cut import (
    MAX_LIGHTS,
    _splits_columns,
    map_integral,
    median_cut,
    texel_solid_angle,
    texel_weights,
)
from spmm.errors import SPMMError

COUNTS = (1, 2, 3, 7, 16, 32, 64)


MAPS = {
    "sky": sky_with_discs(),
    "random": random_map(37, 19, 4),
    "wide": random_map(200, 20, 5),
}


def region_mask(light, shape):
    g = light["region"]
    mask = np.zeros(shape[:2], bool)
    mask[g["row0"] : g["row1"], g["col0"] : g["col1"]] = True
    return mask


@pytest.mark.parametrize("name", MAPS)
@pytest.mark.parametrize("n", COUNTS)
def test_colours_sum_to_the_integral_and_regions_tile_the_map(name, n):
    data = MAPS[name]
    lights = median_cut(data, n)
    assert len(lights) == n
    total = np.sum([light["color"] for light in lights], axis=0)
    np.testing.assert_allclose(total, map_integral(data), rtol=1e-9)
    cover = sum(region_mask(light, data.shape).astype(int) for light in lights)
    assert (cover == 1).all()  # every texel in exactly one region
    weights = [light["weight"] for light in lights]
    assert weights == sorted(weights, reverse=True)
    w = texel_weights(np.asarray(data[..., :3], np.float64))
    for light in lights:
        mask = region_mask(light, data.shape)
        assert light["weight"] == pytest.approx(w[mask].sum(), rel=1e-12)
        omega = texel_solid_angle(data.shape[0], data.shape[1], np.arange(data.shape[0]))
        colour = (data[..., :3] * omega[:, None, None])[mask].sum(axis=0)
        np.testing.assert_allclose(light["color"], colour, rtol=1e-12)


@pytest.mark.parametrize("name", MAPS)
@pytest.mark.parametrize("n", COUNTS)
def test_each_direction_is_a_unit_vector_inside_its_region(name, n):
    height, width = MAPS[name].shape[:2]
    for light in median_cut(MAPS[name], n):
        x, y, z = light["direction"]
        assert math.hypot(x, y, z) == pytest.approx(1, abs=1e-14)
        row = math.atan2(math.hypot(x, z), y) / math.pi * height
        col = (math.atan2(z, x) + math.pi) / (2 * math.pi) * width
        g = light["region"]
        # The weighted centroid of texel centres: at least half a texel inside each edge.
        assert g["row0"] + 0.5 - 1e-9 <= row <= g["row1"] - 0.5 + 1e-9
        assert g["col0"] + 0.5 - 1e-9 <= col <= g["col1"] - 0.5 + 1e-9


def test_the_direction_is_the_weighted_centroid():
    data = MAPS["random"]
    height, width = data.shape[:2]
    w = texel_weights(data)
    for light in median_cut(data, 7):
        g = light["region"]
        part = w[g["row0"] : g["row1"], g["col0"] : g["col1"]]
        rows, cols = np.mgrid[g["row0"] : g["row1"], g["col0"] : g["col1"]] + 0.5
        theta = np.pi * (part * rows).sum() / part.sum() / height
        phi = 2 * np.pi * (part * cols).sum() / part.sum() / width - np.pi
        expected = [np.cos(phi) * np.sin(theta), np.cos(theta), np.sin(phi) * np.sin(theta)]
        np.testing.assert_allclose(light["direction"], expected, atol=1e-12)


def test_one_light_is_the_whole_map_with_the_integral():
    data = MAPS["sky"]
    (light,) = median_cut(data, 1)
    assert light["region"] == {"col0": 0, "col1": 128, "row0": 0, "row1": 64}
    np.testing.assert_allclose(light["color"], map_integral(data), rtol=1e-12)


def test_a_constant_map_integrates_to_four_pi_and_is_cut_symmetrically():
    for height, width in ((64, 128), (7, 13), (1, 1), (512, 1024)):
        ones = np.ones((height, width, 3))
        np.testing.assert_allclose(map_integral(ones), [4 * np.pi] * 3, rtol=1e-12)
    ones = np.ones((64, 128, 4), np.float32)
    a, b = median_cut(ones, 2)
    assert {a["region"]["col1"], b["region"]["col1"]} == {64, 128}  # φ halves
    assert a["weight"] == pytest.approx(b["weight"], rel=1e-12)
    weights = [light["weight"] for light in median_cut(ones, 16)]
    np.testing.assert_allclose(weights, 4 * np.pi / 16, rtol=0.05)


def test_solid_angles_are_the_cosine_differences_and_sum_to_four_pi():
    for height, width in ((64, 128), (3, 5), (512, 1024)):
        rows = np.arange(height)
        omega = texel_solid_angle(height, width, rows)
        cosines = np.cos(np.pi * np.arange(height + 1) / height)
        np.testing.assert_allclose(
            omega, 2 * np.pi / width * (cosines[:-1] - cosines[1:]), rtol=1e-9
        )
        assert omega.sum() * width == pytest.approx(4 * np.pi, rel=1e-13)
        assert texel_solid_angle(height, width, 0) == pytest.approx(omega[0], rel=1e-15)


def test_a_single_bright_texel_is_in_the_brightest_light():
    data = np.full((32, 64, 3), 0.5)
    for row, col in ((3, 50), (16, 0), (31, 63), (0, 10)):
        bright = data.copy()
        bright[row, col] = 1e4
        for n in (1, 4, 9, 32):
            g = median_cut(bright, n)[0]["region"]
            assert g["row0"] <= row < g["row1"] and g["col0"] <= col < g["col1"], (row, col, n)


def test_the_first_cut_is_the_best_halving_column_cut():
    data = MAPS["sky"]
    w = texel_weights(data.astype(np.float64))
    columns = w.sum(axis=0)
    prefix = np.cumsum(columns)[:-1]
    k = int(np.argmin(np.abs(2 * prefix - columns.sum()))) + 1
    cuts = sorted(
        (light["region"]["col0"], light["region"]["col1"]) for light in median_cut(data, 2)
    )
    assert cuts == [(0, k), (k, 128)]


def test_splits_follow_the_longer_side_in_angle():
    # The same 8 × 2 texels: near the pole their columns span 8 · (2π/128) · sin θ ≈ 0.02 rad
    # against 2 · π/64 ≈ 0.1 rad of rows, so rows are cut; at the equator columns (0.39 rad).
    assert not _splits_columns((0, 8, 0, 2, 1.0), 128, 64)
    assert _splits_columns((0, 8, 31, 33, 1.0), 128, 64)
    assert _splits_columns((0, 8, 0, 1, 1.0), 128, 64)  # one row: columns whatever their extent
    assert not _splits_columns((5, 6, 0, 64, 1.0), 128, 64)
    # The whole map spans 2π across and π down: the first cut is between columns, even for a map
    # of fewer columns than rows.
    a, b = median_cut(np.ones((64, 4, 3)), 2)
    assert {
        (a["region"]["col0"], a["region"]["col1"]),
        (b["region"]["col0"], b["region"]["col1"]),
    } == {
        (0, 2),
        (2, 4),
    }


def test_a_black_map_gives_black_lights_that_tile_it():
    data = np.zeros((8, 16, 4))
    lights = median_cut(data, 5)
    assert all(light["color"] == [0, 0, 0] and light["weight"] == 0 for light in lights)
    cover = sum(region_mask(light, data.shape).astype(int) for light in lights)
    assert (cover == 1).all()


def test_as_many_lights_as_texels_gives_one_texel_each():
    data = random_map(4, 2, 1)
    lights = median_cut(data, 8)
    assert sorted((g["region"]["row0"], g["region"]["col0"]) for g in lights) == [
        (r, c) for r in range(2) for c in range(4)
    ]
    assert all(
        g["region"]["row1"] - g["region"]["row0"] == g["region"]["col1"] - g["region"]["col0"] == 1
        for g in lights
    )


@pytest.mark.parametrize("n", [0, MAX_LIGHTS + 1, 2.0, True, "4", None, -1])
def test_bad_counts_are_refused(n):
    with pytest.raises(SPMMError, match=r"median_cut: n is .* not an integer from 1 to 64"):
        median_cut(MAPS["sky"], n)


def test_a_map_smaller_than_the_cut_is_refused():
    with pytest.raises(
        SPMMError, match=r"median_cut: the map has 6 texels \(3 × 2\), fewer than n = 7"
    ):
        median_cut(np.ones((2, 3, 3)), 7)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (np.ones((4, 8)), r"shape \(4, 8\)"),
        (np.ones((4, 8, 2)), r"shape \(4, 8, 2\)"),
        (np.ones((0, 8, 3)), r"shape \(0, 8, 3\)"),
        (np.ones((4, 8, 3), np.int32), "dtype int32"),
    ],
)
def test_bad_maps_are_refused(data, message):
    with pytest.raises(SPMMError, match=message):
        median_cut(data, 2)


@pytest.mark.parametrize("value", [-1.0, np.nan, np.inf])
def test_bad_radiance_is_refused_with_its_texel(value):
    data = np.ones((4, 8, 4))
    data[2, 5, 1] = value
    with pytest.raises(SPMMError, match=r"texel \(column 5, row 2\).*finite and ≥ 0"):
        median_cut(data, 2)
    with pytest.raises(SPMMError, match=r"map_integral: texel \(column 5, row 2\)"):
        map_integral(data)
    data[2, 5] = [1, 1, 1, value]  # alpha is ignored
    assert len(median_cut(data, 2)) == 2
