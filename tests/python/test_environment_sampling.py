"""spmm.core.environment_sampling, the twin of src/environment/environmentSampler.js (issue 15):
the densities integrate to 1, the stratified estimator converges to the exact ∫ L f dω of the
piecewise-constant map, samples lie in their regions, texels are drawn with their CDF's
frequencies (chi-square), the random numbers are the documented ones, and bad input is refused.

Exact references: per texel, ∫ d dω over θ ∈ [θ₀, θ₁], φ ∈ [φ₀, φ₁] is
((sin φ₁ − sin φ₀) I, Δφ (sin² θ₁ − sin² θ₀)/2, (cos φ₀ − cos φ₁) I) with
I = ∫ sin² θ dθ = [θ/2 − sin 2θ/4]; max(0, y) is y on the rows above the equator (H even) and 0
below; max(0, d·n) for a general n by a 48 × 48 midpoint rule in (φ, cos θ) in each texel (equal
solid angles; its error, from the clamp's kink, is below 1e-5 relative here).
"""

import math

import numpy as np
import pytest
from environment_maps import random_map, sky_with_discs, texel_directions
from scipy.stats import chi2

from spmm.core.environment_sampling import (
    SAMPLE_BASES,
    environment_sampler,
    halton,
    region_rotation,
    sample_numbers,
)
from spmm.core.median_cut import map_integral, median_cut, texel_solid_angle, texel_weights
from spmm.errors import SPMMError

SAMPLES = 4096


@pytest.fixture(scope="module")
def sky():
    data = sky_with_discs(64, 32, sun=(0.12, 300), lamp=(0.3, 40))
    lights = median_cut(data, 16)
    return data, lights, environment_sampler(data, lights)


def texel_bounds(width, height):
    """θ₀, θ₁ (H, 1) and φ₀, φ₁ (1, W) of every texel."""
    theta = np.pi * np.arange(height + 1) / height
    phi = 2 * np.pi * np.arange(width + 1) / width - np.pi
    return theta[:-1, None], theta[1:, None], phi[None, :-1], phi[None, 1:]


def exact_linear(data, normal):
    """∫ L (d · n) dω, exactly, for the piecewise-constant map (H, W, 3 | 4)."""
    height, width = data.shape[:2]
    t0, t1, p0, p1 = texel_bounds(width, height)

    def sin2(t):
        return t / 2 - np.sin(2 * t) / 4

    i = sin2(t1) - sin2(t0)
    moment = np.stack(
        np.broadcast_arrays(
            (np.sin(p1) - np.sin(p0)) * i,
            (p1 - p0) * (np.sin(t1) ** 2 - np.sin(t0) ** 2) / 2,
            (np.cos(p0) - np.cos(p1)) * i,
        ),
        -1,
    )
    return np.einsum("hwc,hw->c", data[..., :3].astype(np.float64), moment @ np.asarray(normal))


def exact_upper_cosine(data):
    """∫ L max(0, y) dω, exactly (H even: the equator is a row boundary)."""
    height, width = data.shape[:2]
    assert height % 2 == 0
    t0, t1, p0, p1 = texel_bounds(width, height)
    y = np.broadcast_to((p1 - p0) * (np.sin(t1) ** 2 - np.sin(t0) ** 2) / 2, (height, width))
    y = np.where(t1 <= np.pi / 2 + 1e-12, y, 0.0)
    return np.einsum("hwc,hw->c", data[..., :3].astype(np.float64), y)


def quadrature(data, f, k=48):
    """∫ L f dω by a k × k midpoint rule in (φ, cos θ) in each texel."""
    height, width = data.shape[:2]
    total = np.zeros(3)
    s = (np.arange(k) + 0.5) / k
    for r in range(height):
        c0, c1 = np.cos(np.pi * r / height), np.cos(np.pi * (r + 1) / height)
        cos_t = c0 - s * (c0 - c1)
        sin_t = np.sqrt(1 - cos_t**2)
        phi = 2 * np.pi * (np.arange(width)[:, None] + s[None, :]) / width - np.pi  # (W, k)
        d = np.stack(
            np.broadcast_arrays(
                np.cos(phi)[:, :, None] * sin_t,
                cos_t[None, None, :],
                np.sin(phi)[:, :, None] * sin_t,
            ),
            -1,
        )
        mean = f(d).mean(axis=(1, 2))  # (W,)
        omega = texel_solid_angle(height, width, r)
        total += (data[r, :, :3].astype(np.float64) * (mean * omega)[:, None]).sum(axis=0)
    return total


def estimate(sampler, f, samples=SAMPLES, start=1):
    """The mean over sample indices start … start + samples − 1 of Σ_j colour_j f(direction_j)."""
    directions, colours = sampler.sample_arrays(np.arange(start, start + samples))
    return (colours * f(directions)[..., None]).sum(axis=1).mean(axis=0)


def test_region_pdfs_and_the_map_pdf_sum_to_one_over_the_texels(sky):
    data, lights, sampler = sky
    height, width = data.shape[:2]
    omega = texel_solid_angle(height, width, np.arange(height))[:, None]
    centres = texel_directions(width, height)
    for j in range(len(lights)):
        assert (sampler.pdf(j, centres) * omega).sum() == pytest.approx(1, rel=1e-12)
    assert (sampler.map_pdf(centres) * omega).sum() == pytest.approx(1, rel=1e-12)
    # The map's density is the regions' mixed by their weights.
    mixture = sum(g["weight"] * sampler.pdf(j, centres) for j, g in enumerate(lights))
    total = sum(g["weight"] for g in lights)
    np.testing.assert_allclose(mixture / total, sampler.map_pdf(centres), rtol=1e-12)


def test_pdfs_integrate_to_one_over_uniform_directions(sky):
    # Stratified uniform directions: a 1024 × 512 grid in (φ, cos θ) of equal cells, one jittered
    # point in each, so that 4π · mean(pdf) estimates ∫ pdf dω.
    _, lights, sampler = sky
    rng = np.random.default_rng(1)
    u = (np.arange(1024)[None, :] + rng.random((512, 1024))) / 1024
    v = (np.arange(512)[:, None] + rng.random((512, 1024))) / 512
    cos_t = 1 - 2 * v
    sin_t = np.sqrt(1 - cos_t**2)
    phi = 2 * np.pi * u - np.pi
    d = np.stack([np.cos(phi) * sin_t, cos_t, np.sin(phi) * sin_t], -1)
    assert 4 * np.pi * sampler.map_pdf(d).mean() == pytest.approx(1, abs=3e-3)
    for j in range(len(lights)):
        assert 4 * np.pi * sampler.pdf(j, d).mean() == pytest.approx(1, abs=2e-2), j


@pytest.mark.parametrize(
    "normal", [(0, 1, 0), (1, 0, 0), (0.3, -0.5, 0.81), (-0.7, 0.1, -0.7)], ids=str
)
def test_the_estimator_converges_to_the_exact_integral_of_linear_functions(sky, normal):
    data, _, sampler = sky
    n = np.asarray(normal) / np.linalg.norm(normal)
    exact = exact_linear(data, n)
    scale = np.abs(map_integral(data))
    got = estimate(sampler, lambda d: d @ n)
    np.testing.assert_allclose(got, exact, atol=1e-3 * scale.max())


def test_the_estimator_converges_to_the_exact_integrals_of_clamped_cosines(sky):
    data, _, sampler = sky
    np.testing.assert_allclose(
        estimate(sampler, lambda d: np.maximum(0, d[..., 1])), exact_upper_cosine(data), rtol=1e-3
    )
    for normal in ((0.5, 0.7, 0.3), (-0.6, -0.3, -0.7), (0.9, -0.2, 0.1)):
        n = np.asarray(normal) / np.linalg.norm(normal)

        def f(d, n=n):
            return np.maximum(0, d @ n)

        np.testing.assert_allclose(estimate(sampler, f), quadrature(data, f), rtol=2e-3)


def test_each_regions_mean_colour_is_its_lights_colour(sky):
    # f = 1 in one region: E[colour_j] = Σ radiance × solid angle over the region = light j's.
    _, lights, sampler = sky
    _, colours = sampler.sample_arrays(np.arange(SAMPLES))
    for j, light in enumerate(lights):
        np.testing.assert_allclose(colours[:, j].mean(axis=0), light["color"], rtol=1e-2)


def test_the_error_falls_as_samples_accumulate(sky):
    data, _, sampler = sky
    exact = exact_upper_cosine(data)
    error = [
        np.abs(estimate(sampler, lambda d: np.maximum(0, d[..., 1]), s) - exact).max()
        for s in (64, 4096)
    ]
    assert error[1] < error[0] / 8


def test_samples_are_unit_directions_in_their_regions(sky):
    data, lights, sampler = sky
    height, width = data.shape[:2]
    directions, colours = sampler.sample_arrays(np.arange(2000))
    np.testing.assert_allclose(np.linalg.norm(directions, axis=-1), 1, atol=1e-14)
    x, y, z = directions[..., 0], directions[..., 1], directions[..., 2]
    row = np.arctan2(np.hypot(x, z), y) / np.pi * height
    col = (np.arctan2(z, x) + np.pi) / (2 * np.pi) * width
    for j, light in enumerate(lights):
        g = light["region"]
        assert (row[:, j] >= g["row0"] - 1e-9).all() and (row[:, j] <= g["row1"] + 1e-9).all()
        assert (col[:, j] >= g["col0"] - 1e-9).all() and (col[:, j] <= g["col1"] + 1e-9).all()
        assert (sampler.pdf(j, directions[:, j]) > 0).all()
    assert (colours >= 0).all()


def test_texel_frequencies_match_the_cdf():
    data = random_map(16, 8, 2, power=2)
    lights = median_cut(data, 4)
    sampler = environment_sampler(data, lights)
    samples = 40000
    directions, colours = sampler.sample_arrays(np.arange(samples))
    weights = texel_weights(data)
    for j, light in enumerate(lights):
        g = light["region"]
        c, r = sampler.texel_of(directions[:, j])
        shape = (g["row1"] - g["row0"], g["col1"] - g["col0"])
        counts = np.zeros(shape)
        np.add.at(counts, (r - g["row0"], c - g["col0"]), 1)
        w = weights[g["row0"] : g["row1"], g["col0"] : g["col1"]]
        expected = samples * w / w.sum()
        statistic = ((counts - expected) ** 2 / expected).sum()
        assert statistic < chi2.ppf(0.999, counts.size - 1), (j, statistic)
        # Colour × pdf is the radiance (the one-sample estimator's weight).
        pdf = sampler.pdf(j, directions[:, j])
        np.testing.assert_allclose(colours[:, j] * pdf[:, None], data[r, c], rtol=1e-12)


def test_within_a_texel_samples_are_uniform_in_phi_and_cos_theta():
    data = np.ones((2, 4, 3))
    data[0, 1] = 100  # nearly all of region 0's draws land in texel (1, 0)
    (light,) = median_cut(data, 1)
    sampler = environment_sampler(data, [light])
    d, _ = sampler.sample_arrays(np.arange(20000))
    d = d[:, 0]
    c, r = sampler.texel_of(d)
    inside = d[(c == 1) & (r == 0)]
    phi = np.arctan2(inside[:, 2], inside[:, 0])
    # Texel (1, 0): φ ∈ [−π/2, 0], cos θ ∈ [0, 1].
    for values, low, high in ((phi, -np.pi / 2, 0), (inside[:, 1], 0, 1)):
        hist, _ = np.histogram(values, bins=10, range=(low, high))
        expected = len(values) / 10
        assert ((hist - expected) ** 2 / expected).sum() < chi2.ppf(0.999, 9)


def test_a_black_region_draws_its_texels_uniformly_and_gives_black():
    data = np.zeros((8, 16, 3))
    data[:, 8:] = 1
    # Regions given by hand (a median cut halves the weight, so it does not isolate the black
    # half): columns 0 … 7 are black.
    lights = [
        {"region": {"col0": 0, "col1": 8, "row0": 0, "row1": 8}},
        {"region": {"col0": 8, "col1": 16, "row0": 0, "row1": 8}},
    ]
    sampler = environment_sampler(data, lights)
    directions, colours = sampler.sample_arrays(np.arange(8000))
    assert (colours[:, 0] == 0).all()
    c, r = sampler.texel_of(directions[:, 0])
    counts = np.zeros((8, 8))
    np.add.at(counts, (r, c), 1)
    assert ((counts - 125) ** 2 / 125).sum() < chi2.ppf(0.999, 63)  # uniform over its 64 texels
    centres = texel_directions(16, 8)
    omega = texel_solid_angle(8, 16, np.arange(8))[:, None]
    assert (sampler.pdf(0, centres) * omega).sum() == pytest.approx(1, rel=1e-12)
    assert (sampler.pdf(0, directions[:, 0]) > 0).all()


def test_a_black_map_has_the_uniform_map_pdf():
    data = np.zeros((4, 8, 3))
    sampler = environment_sampler(data, median_cut(data, 3))
    assert sampler.map_pdf([0, 1, 0]) == pytest.approx(1 / (4 * np.pi))


def test_the_random_numbers_are_rotated_halton_points():
    assert SAMPLE_BASES == (5, 7, 11)
    assert halton(1, 5) == 0.2 and halton(7, 7) == 1 / 49 and halton(0, 11) == 0
    np.testing.assert_array_equal(halton(np.arange(4), 5), [halton(i, 5) for i in range(4)])
    for j in range(8):
        rotation = region_rotation(j)
        assert ((rotation >= 0) & (rotation < 1)).all()
        assert (rotation * 2**24 == np.round(rotation * 2**24)).all()  # exact 24-bit fractions
        u = sample_numbers(np.arange(1000), rotation)
        assert ((u >= 0) & (u < 1)).all()
        np.testing.assert_allclose(u[0], rotation)
    assert len({tuple(region_rotation(j)) for j in range(64)}) == 64


def test_samples_are_deterministic_and_differ_between_indices(sky):
    data, lights, sampler = sky
    again = environment_sampler(data, lights)
    assert sampler.sample_lights(17) == again.sample_lights(17)
    assert sampler.sample_lights(17) != sampler.sample_lights(18)
    directions, colours = sampler.sample_arrays(np.array([17]))
    assert [s["direction"] for s in sampler.sample_lights(17)] == directions[0].tolist()
    assert [s["color"] for s in sampler.sample_lights(17)] == colours[0].tolist()


def test_pdf_is_zero_outside_the_region(sky):
    data, lights, sampler = sky
    height, width = data.shape[:2]
    centres = texel_directions(width, height)
    for j, light in enumerate(lights):
        g = light["region"]
        inside = np.zeros((height, width), bool)
        inside[g["row0"] : g["row1"], g["col0"] : g["col1"]] = True
        assert (sampler.pdf(j, centres)[~inside] == 0).all()
    # The poles land in rows 0 and H − 1, φ = ±π in column 0 (or W − 1 just below −π).
    assert sampler.texel_of([0, 1, 0])[1] == 0
    assert sampler.texel_of([0, -1, 0])[1] == height - 1
    assert sampler.texel_of([-1, 0, 0])[0] == 0
    assert sampler.texel_of([-1, 0, -1e-17])[0] in (0, width - 1)


def test_bad_lights_are_refused():
    data = np.ones((4, 8, 3))
    lights = median_cut(data, 3)
    overlap = [*lights, {"region": {"col0": 0, "col1": 1, "row0": 0, "row1": 1}}]
    with pytest.raises(SPMMError, match=r"regions of lights\[\d\] and lights\[3\] overlap"):
        environment_sampler(data, overlap)
    with pytest.raises(SPMMError, match=r"texel \(\d, \d\) is in no light's region"):
        environment_sampler(data, lights[:2])
    for region in ({"col0": 0, "col1": 9, "row0": 0, "row1": 4}, {"col0": 2, "col1": 2}, None):
        with pytest.raises(SPMMError, match=r"lights\[0\]\.region is"):
            environment_sampler(data, [{"region": region}])
    with pytest.raises(SPMMError, match="lights is not a non-empty list"):
        environment_sampler(data, [])


def test_bad_arguments_are_refused(sky):
    _, _, sampler = sky
    with pytest.raises(SPMMError, match="sample indices"):
        sampler.sample_arrays(np.array([-1]))
    with pytest.raises(SPMMError, match="sample index"):
        sampler.sample_lights(1.5)
    with pytest.raises(SPMMError, match="region index 16 is not from 0 to 15"):
        sampler.pdf(16, [0, 1, 0])
    with pytest.raises(SPMMError, match="not a finite, nonzero"):
        sampler.map_pdf([0, 0, 0])
    with pytest.raises(SPMMError, match="not a finite, nonzero"):
        sampler.map_pdf([math.nan, 0, 1])
