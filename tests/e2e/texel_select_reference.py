"""numpy side of the texel selection probe test (tests/e2e/texelSelect.test.js).

Usage:
  texel_select_reference.py probes SEED   {"pyramids": [...], "random": {...}}

For each pyramid of PYRAMIDS (its level rectangles as docs/format.md's atlas lays them out and
a lod bias): "select" probes, each uv, dx, dy, xi with spmm.core.texel_select.select_texel's
texel, a kind and "robust"; "bilinear" probes, each uv with bilinear_texels' four texels and
weights and "robust". "random": pixels and sample indices with spmm.core.random.spmm_random's
four numbers (the probes with pixel (-1, -1) use their own output pixel, probe i at
(i mod COLUMNS, i div COLUMNS) of the float target).

Every probe's inputs are float32 values (what the GPU reads), written as 12 floats: the probe
shader's three input texels. JSON carries no NaN or infinity: those are the strings "NaN",
"Infinity" and "-Infinity", which the page turns back into numbers.

robust is false where float32 rounding that differs between the GPU and numpy could change the
choice: select_texel's is_robust (the level of detail and the position moved a little), plus a
footprint whose two axes have lengths within AXES_MARGIN of each other (the major axis is
either), plus a finite axis longer than HUGE level-0 texels (the squared length may overflow
on one side only, and the wrap is exact only below 2^24); for bilinear_texels, a sample
position within POSITION_MARGIN · (1 + |p|) of a whole number (floor may flip) unless float32
computes it exactly.
"""

import json
import sys

import numpy as np

from spmm.core.packed_layout import PackedLevel
from spmm.core.random import spmm_random
from spmm.core.texel_select import SelectionData, bilinear_texels, is_robust, select_texel

COLUMNS = 64  # probes a row of the float target (tests/e2e/harness/renderFloatPass.js)
AXES_MARGIN = 1e-5  # relative difference of the two axes' lengths
HUGE = 2.0**22  # level-0 texels
POSITION_MARGIN = 1e-5  # level texels, relative
# (name, level-0 width, height, levels, lod bias): a 2:1 pyramid, a square one, a non-square
# one whose sizes are no powers of two, one level only.
PYRAMIDS = (
    ("64x32, 6 levels", 64, 32, 6, 0.0),
    ("8x8, 4 levels", 8, 8, 4, 0.0),
    ("48x20, 3 levels, lod bias 0.5", 48, 20, 3, 0.5),
    ("16x16, 1 level", 16, 16, 1, 0.0),
)
_F = np.float32
_ONE_BELOW = np.nextafter(_F(1), _F(0))  # 1 − 2⁻²⁴


def selection_data(width, height, count, lod_bias):
    """Level 0 at (0, 0), the others in a column at x = width (docs/format.md's atlas)."""
    levels, y = [PackedLevel(0, 0, 0, width, height, 1, 1, 0, 0)], 0
    for k in range(1, count):
        levels.append(PackedLevel(k, width, y, width >> k, height >> k, 1, 1, 0, 0))
        y += height >> k
    return SelectionData(tuple(levels), lod_bias)


def footprints(rng, n, size0, lengths, ratios):
    """dx, dy (n, 2) whose major axis has length 2^lengths level-0 texels, major / minor
    2^ratios, at random angles (not always at right angles), in random order."""
    major = 2.0 ** rng.uniform(*lengths, n)
    minor = major / 2.0 ** rng.uniform(*ratios, n)
    t = rng.uniform(0, 2 * np.pi, n)
    s = t + np.pi / 2 + rng.uniform(-1, 1, n)
    a = major[:, None] * np.stack([np.cos(t), np.sin(t)], -1)
    b = minor[:, None] * np.stack([np.cos(s), np.sin(s)], -1)
    swap = rng.random(n) < 0.5
    a, b = np.where(swap[:, None], b, a), np.where(swap[:, None], a, b)
    return a / size0, b / size0


def select_probes(rng, data):
    """(uv, dx, dy, kinds) of every case of the test."""
    top = len(data.levels) - 1
    size0 = np.array([data.levels[0].width, data.levels[0].height], np.float64)
    cases = []

    def add(kind, uv, dx, dy):
        n = len(uv)
        cases.append(
            (np.asarray(uv), np.broadcast_to(dx, (n, 2)), np.broadcast_to(dy, (n, 2)), [kind] * n)
        )

    uv = lambda n: rng.uniform(-2, 3, (n, 2))  # noqa: E731
    add("random", uv(1200), *footprints(rng, 1200, size0, (-4, top + 2), (0, 5)))
    add("magnification", uv(200), *footprints(rng, 200, size0, (-12, -1), (0, 3)))
    add("beyond the coarsest level", uv(200), *footprints(rng, 200, size0, (top, top + 10), (0, 4)))
    add("anisotropic, ratio > 8", uv(200), *footprints(rng, 200, size0, (-2, top + 3), (3.01, 12)))
    edges = np.array(
        [
            0,
            -0.0,
            1,
            _ONE_BELOW,
            -1e-9,
            -0.25,
            -1,
            -1 + 2**-24,
            0.5 / size0.max(),
            1e4,
            -1e4,
            12345.678,
            3e7,
        ]
    )
    pairs = rng.choice(edges, (300, 2))
    add("edges and wrap", pairs, *footprints(rng, 300, size0, (-6, top + 1), (0, 4)))
    add("zero derivatives", uv(100), [0, 0], [0, 0])
    dx, _ = footprints(rng, 50, size0, (-3, top), (0, 1))
    add("one zero derivative", uv(50), dx, [0, 0])
    add("tiny derivatives", uv(20), *footprints(rng, 20, size0, (-80, -70), (0, 2)))
    specials = np.array([np.inf, -np.inf, np.nan])
    for kind, values, n in (
        ("infinite derivatives", specials[:2], 100),
        ("NaN derivatives", specials, 100),
    ):
        dx, dy = footprints(rng, n, size0, (-3, top), (0, 2))
        which = rng.integers(0, 4, n)  # the component that is special
        d = np.concatenate([dx, dy], axis=1)
        d[np.arange(n), which] = rng.choice(values, n)
        if kind == "NaN derivatives":
            d[: n // 4, (which[: n // 4] + 1) % 4] = np.inf  # NaN beside an infinity
            d[: n // 4, which[: n // 4]] = np.nan
        add(kind, uv(n), d[:, :2], d[:, 2:])
    add("derivatives that overflow", uv(8), *footprints(rng, 8, size0, (100, 127), (0, 2)))
    bad = uv(60)
    bad[np.arange(60), rng.integers(0, 2, 60)] = rng.choice(specials, 60)
    add("uv not finite", bad, *footprints(rng, 60, size0, (-3, top), (0, 2)))
    cat = [np.concatenate([c[i] for c in cases]) for i in range(3)]
    return (*(c.astype(_F) for c in cat), [kind for c in cases for kind in c[3]])


def select_robust(data, uv, dx, dy, xi):
    robust = is_robust(data, uv, dx, dy, xi)
    size0 = np.array([data.levels[0].width, data.levels[0].height], _F)
    with np.errstate(all="ignore"):
        a, b = (dx * size0).astype(np.float64), (dy * size0).astype(np.float64)
        la, lb = np.hypot(a[:, 0], a[:, 1]), np.hypot(b[:, 0], b[:, 1])
        close = np.abs(la - lb) <= AXES_MARGIN * np.maximum(la, lb)
        huge = ((la > HUGE) & np.isfinite(la)) | ((lb > HUGE) & np.isfinite(lb))
    swapped = np.all(
        select_texel(data, uv, dy, dx, xi) == select_texel(data, uv, dx, dy, xi), axis=-1
    )
    return robust & ~(close & ~swapped) & ~huge


def bilinear_robust(data, uv):
    size = np.array([data.levels[0].width, data.levels[0].height], np.float64)
    with np.errstate(all="ignore"):
        u = uv.astype(np.float64)
        p = (u - np.floor(u)) * size - 0.5  # exact in float64
        p32 = (uv - np.floor(uv)) * size.astype(_F) - _F(0.5)
        near = np.abs(p - np.round(p)) < POSITION_MARGIN * (1 + np.abs(p))
    # Where float32 computes p exactly, no rounding (fused or not) can move it.
    return ~np.any(near & np.isfinite(p) & (p32 != p), axis=-1)


def plain(values):
    """A float32 array as JSON numbers, NaN and infinities as strings."""
    names = {np.inf: "Infinity", -np.inf: "-Infinity"}
    rows = np.asarray(values, np.float64).reshape(len(values), -1)
    return [[float(v) if np.isfinite(v) else names.get(v, "NaN") for v in row] for row in rows]


def pyramid_probes(rng, index, name, width, height, count, lod_bias):
    data = selection_data(width, height, count, lod_bias)
    uv, dx, dy, kinds = select_probes(rng, data)
    n = len(uv)
    pixels = np.stack([np.arange(n) % COLUMNS, np.arange(n) // COLUMNS], axis=-1)
    xi = spmm_random(pixels, index)  # the shader's own stream
    edge = rng.random(n) < 0.05  # some at the ends of [0, 1)
    xi[edge] = rng.choice(np.array([0, _ONE_BELOW, 0.5], _F), (int(edge.sum()), 4))
    zero = np.zeros((n, 2), _F)
    inputs = np.concatenate([uv, dx, dy, zero, xi], axis=1)
    b_uv = np.concatenate([uv, rng.uniform(-1, 2, (500, 2)).astype(_F)])
    b_texels, b_weights = bilinear_texels(data, b_uv)
    b_inputs = np.concatenate([b_uv, np.zeros((len(b_uv), 10), _F)], axis=1)
    return {
        "name": name,
        "levels": [[lv.x, lv.y, lv.width, lv.height] for lv in data.levels],
        "lodBias": lod_bias,
        "select": {
            "inputs": plain(inputs),
            "kind": kinds,
            "texel": select_texel(data, uv, dx, dy, xi).tolist(),
            "robust": select_robust(data, uv, dx, dy, xi).tolist(),
        },
        "bilinear": {
            "inputs": plain(b_inputs),
            "texel": b_texels.tolist(),
            "weight": b_weights.astype(np.float64).tolist(),
            "robust": bilinear_robust(data, b_uv).tolist(),
            "size": max(width, height),
        },
    }


def random_probes(rng):
    """spmm_random at each probe's own output pixel (the first 16 rows), then at pixels up to
    2^24 − 1 (exact as floats) and sample indices over all of uint32 (written as two 16-bit
    halves)."""
    own = 16 * COLUMNS
    i = np.arange(own)
    own_pixels = np.stack([i % COLUMNS, i // COLUMNS], axis=-1)
    pixels = np.concatenate(
        [own_pixels, rng.integers(0, 2**24, (1000, 2)), [[0, 0], [2**24 - 1, 2**24 - 1]]]
    )
    samples = rng.integers(0, 2**32, len(pixels), dtype=np.uint64)
    samples[:4] = [0, 1, 2**31, 2**32 - 1]
    samples[own : own + 4] = [0, 1, 2**31, 2**32 - 1]
    inputs = np.zeros((len(pixels), 12))
    inputs[:, :2] = pixels
    inputs[:own, :2] = -1
    inputs[:, 2] = samples % 2**16
    inputs[:, 3] = samples // 2**16
    values = spmm_random(pixels, samples.astype(np.uint32))
    return {"inputs": inputs.tolist(), "value": values.astype(np.float64).tolist()}


def probes(seed):
    rng = np.random.default_rng(seed)
    return {
        "pyramids": [pyramid_probes(rng, k, *p) for k, p in enumerate(PYRAMIDS)],
        "random": random_probes(rng),
    }


if __name__ == "__main__":
    if sys.argv[1:2] == ["probes"] and len(sys.argv) == 3:
        json.dump(probes(int(sys.argv[2])), sys.stdout, allow_nan=False)
    else:
        sys.exit(__doc__)
