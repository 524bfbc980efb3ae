"""Synthetic environment maps of the median cut and sampling tests (issue 15): the numpy tests
(tests/python/test_median_cut.py, test_environment_sampling.py) and the JavaScript ones' reference
(tests/unit/fixtures/environment_reference.py) build the same maps from here. Rows from the top,
the direction convention of spmm.core.median_cut (three's equirectUv)."""

import numpy as np


def texel_directions(width, height):
    """Unit directions (H, W, 3) of the texel centres."""
    theta = np.pi * (np.arange(height) + 0.5) / height
    phi = 2 * np.pi * (np.arange(width) + 0.5) / width - np.pi
    t, p = np.meshgrid(theta, phi, indexing="ij")
    return np.stack([np.cos(p) * np.sin(t), np.cos(t), np.sin(p) * np.sin(t)], -1)


def disc(d, centre, radius):
    """Where directions d lie within `radius` radians of `centre`."""
    centre = np.asarray(centre, float) / np.linalg.norm(centre)
    return (d @ centre) > np.cos(radius)


def sky_with_discs(width=128, height=64, sun=(0.06, 1000), lamp=(0.2, 40)):
    """A sky gradient (bluer and brighter towards the zenith) over a dim brown ground, a small
    bright sun up at (0.5, 0.7, 0.3) and a larger lamp below the horizon at (−0.6, −0.3, −0.7),
    each (radius in radians, red radiance): (H, W, 4) float32, alpha 1."""
    d = texel_directions(width, height)
    up = np.maximum(d[..., 1], 0)
    img = np.zeros((height, width, 4), np.float32)
    img[..., 0] = np.where(d[..., 1] > 0, 0.3 + 0.4 * up, 0.08)
    img[..., 1] = np.where(d[..., 1] > 0, 0.5 + 0.6 * up, 0.06)
    img[..., 2] = np.where(d[..., 1] > 0, 0.9 + 1.1 * up, 0.04)
    img[..., 3] = 1
    img[disc(d, [0.5, 0.7, 0.3], sun[0])] = [sun[1], 0.95 * sun[1], 0.8 * sun[1], 1]
    img[disc(d, [-0.6, -0.3, -0.7], lamp[0])] = [lamp[1], 0.625 * lamp[1], 0.25 * lamp[1], 1]
    return img


def random_map(width, height, seed, power=3):
    """A map of independent heavy-tailed texels: exponential(1) ** power, RGB."""
    rng = np.random.default_rng(seed)
    return rng.exponential(1.0, (height, width, 3)) ** power
