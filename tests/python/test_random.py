"""spmm.core.random, the twin of shaders/random.glsl: pcg4d (Jarzynski and Olano 2020) against a
plain-integer implementation, and spmm_random's numbers: in [0, 1), exact 24-bit fractions,
uniform, and a different stream per pixel and per sample index."""

import numpy as np

from spmm.core.random import pcg4d, spmm_random

MASK = 0xFFFFFFFF


def pcg4d_ints(v):
    """pcg4d in Python integers modulo 2^32, as the paper writes it."""
    x, y, z, w = ((c * 1664525 + 1013904223) & MASK for c in v)

    def mix(x, y, z, w):
        x = (x + y * w) & MASK
        y = (y + z * x) & MASK
        z = (z + x * y) & MASK
        w = (w + y * z) & MASK
        return x, y, z, w

    x, y, z, w = mix(x, y, z, w)
    x, y, z, w = (c ^ (c >> 16) for c in (x, y, z, w))
    return mix(x, y, z, w)


def test_pcg4d_is_the_papers_hash_modulo_2_to_the_32():
    rng = np.random.default_rng(5)
    words = np.concatenate(
        [
            rng.integers(0, 2**32, (200, 4), dtype=np.uint64).astype(np.uint32),
            np.array([[0, 0, 0, 0], [MASK, MASK, MASK, MASK], [1, 2, 3, 0]], np.uint32),
        ]
    )
    got = pcg4d(words)
    assert got.dtype == np.uint32
    for v, h in zip(words.tolist(), got.tolist(), strict=True):
        assert tuple(h) == pcg4d_ints(v)


def test_random_numbers_are_24_bit_fractions_in_the_unit_interval():
    pixels = np.stack(np.meshgrid(np.arange(256), np.arange(256)), axis=-1).reshape(-1, 2)
    xi = spmm_random(pixels, 0)
    assert xi.dtype == np.float32 and xi.shape == (256 * 256, 4)
    assert xi.min() >= 0.0 and xi.max() < 1.0
    assert np.array_equal(xi * 2**24, np.floor(xi * 2**24))  # exact: the GPU gives the same bits
    # Uniform: each channel's mean and its histogram in 16 bins, within 5 standard deviations.
    n = len(xi)
    assert np.all(np.abs(xi.mean(axis=0) - 0.5) < 5 * np.sqrt(1 / 12 / n))
    for c in range(4):
        counts = np.bincount((xi[:, c] * 16).astype(int), minlength=16)
        assert np.all(np.abs(counts - n / 16) < 5 * np.sqrt(n / 16))
    # The four channels are uncorrelated (|r| below 5 / sqrt(n)).
    r = np.corrcoef(xi.T)
    assert np.all(np.abs(r[np.triu_indices(4, 1)]) < 5 / np.sqrt(n))


def test_each_pixel_and_sample_index_draws_its_own_numbers():
    pixels = np.array([[0, 0], [1, 0], [0, 1], [511, 377]])
    first = spmm_random(pixels, 0)
    assert len({tuple(v) for v in first.tolist()}) == len(pixels)
    assert not np.any(spmm_random(pixels, 1) == first)
    assert np.array_equal(spmm_random(pixels, 7), spmm_random(pixels, np.full(4, 7)))  # broadcast
    assert np.array_equal(spmm_random(pixels, 3), spmm_random(pixels, 3))  # deterministic
