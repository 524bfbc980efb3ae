"""The shader's random numbers: the numpy twin of shaders/random.glsl.

Stochastic texture filtering (Pharr et al. 2024, "Filtering After Shading With Stochastic
Texture Filtering") needs a few uniform numbers per pixel and sample, the same on every run so
that a converged image is byte-identical (issue 13). pcg4d (Jarzynski and Olano 2020, "Hash
Functions for GPU Rendering", JCGT 9(3)) hashes (pixel x, pixel y, sample index, 0) into four
32-bit words with good avalanche; each word's top 24 bits become a float32 in [0, 1) exactly, so
this twin and the GPU agree bit for bit.
"""

import numpy as np

_MULTIPLIER = np.uint32(1664525)  # the LCG step of pcg4d (Numerical Recipes' constants)
_INCREMENT = np.uint32(1013904223)
_UNIT = np.float32(1.0 / 16777216.0)  # 2^-24: a 24-bit integer times it is exact in float32


def _mix(v):
    x, y, z, w = (v[..., i].copy() for i in range(4))
    x += y * w
    y += z * x
    z += x * y
    w += y * z
    return np.stack([x, y, z, w], axis=-1)


def pcg4d(v):
    """pcg4d of uint32 words v (…, 4): four hashed uint32 words (…, 4), arithmetic modulo 2^32."""
    v = np.asarray(v, dtype=np.uint32)
    with np.errstate(over="ignore"):
        v = v * _MULTIPLIER + _INCREMENT
        v = _mix(v)
        v ^= v >> np.uint32(16)
        return _mix(v)


def spmm_random(pixel, sample_index):
    """Four uniform float32 numbers in [0, 1) (…, 4) for integer pixel coordinates (…, 2) and
    a sample index (…): the top 24 bits of pcg4d(pixel x, pixel y, sample index, 0) times 2^-24."""
    pixel = np.asarray(pixel, dtype=np.uint32)
    index = np.broadcast_to(np.asarray(sample_index, dtype=np.uint32), pixel.shape[:-1])
    words = np.stack([pixel[..., 0], pixel[..., 1], index, np.zeros_like(index)], axis=-1)
    return (pcg4d(words) >> np.uint32(8)).astype(np.float32) * _UNIT
