"""numpy side of the parallax and horizon probe test (tests/e2e/parallax.test.js).

Usage:
  parallax_reference.py probes SEED   {"fields": [...], "horizon": {...}}

"fields": height fields (level-0 texel widths) as the product packs them, one half-float (R16F)
texture each, given as their float16 bit patterns row by row (the numpy side reads the same
halves as float32), with probes of spmm.core.parallax: per probe the inputs (uv0, heightMax,
steps, refinements, wo) as 12 floats, the probe shader's three input texels; numpy's
parallax_uv and height_at(uv0); a kind; "robust" (parallax.is_robust: no compare of the march
within float32 rounding of a tie, so the GPU's bracket is numpy's); "scale", the size of the
uv terms, 1 + |uv0| + |uv| + heightMax · |t| (t the ray's uv per texel width, the larger
component), that the uv bound is relative to; "heightSlack", what height_at can change when the
position moves by 2^-22 (1 + |uv0|) in uv: 2 · spread · size · that, spread the largest
difference of the four texels read.

"horizon": probes of spmm.core.horizon_visibility: per probe the angles of sectors 0-3, 4-7
(rounded to half, as the packed RGBA16F textures hold them) and (wi, softness) as 12 floats;
numpy's visibility; a kind; "slope", the most the visibility can change per radian of error in
the light's angles (the smoothstep's slope 1.5 / s times (1 + the sector blend's α change per
radian of azimuth)), 0 where the probe is saturated with more than ANGLE_MARGIN to spare (both
sides give exactly 0 or 1 there).
"""

import json
import sys

import numpy as np

from spmm.core.horizon_visibility import horizon_visibility
from spmm.core.parallax import height_at, height_spread, is_robust, parallax_uv

_F = np.float32
ANGLE_MARGIN = 1e-4  # radians: beyond it the smoothstep is saturated on both sides
STEPS = (0, 1, 8, 32)
REFINEMENTS = (0, 4)
_ONE_BELOW = np.nextafter(_F(1), _F(0))  # 1 − 2⁻²⁴


def half(values):
    return np.asarray(values, np.float64).astype(np.float16)


def smooth(rng, rows, cols, amplitude, waves=6, top=3):
    """A periodic, smooth, non-negative field with max `amplitude`: random whole-period
    sinusoids, shifted and scaled."""
    y, x = np.mgrid[0:rows, 0:cols] + 0.5
    h = np.zeros((rows, cols))
    for _ in range(waves):
        kx, ky = rng.integers(-top, top + 1, 2)
        phase = rng.uniform(0, 7)
        h += rng.uniform(0.2, 1) * np.cos(2 * np.pi * (kx * x / cols + ky * y / rows) + phase)
    h -= h.min()
    return h * amplitude / h.max()


def fields(rng):
    """(name, heights as halves): random smooth, a ramp (with its drop across the wrap), a
    plateau at the bound, a constant at the bound, zero; 32 × 32 and 48 × 20."""
    ramp = np.broadcast_to(0.25 + 0.125 * np.arange(48), (20, 48))
    plateau = np.minimum(smooth(rng, 32, 32, 5.0), 3.0)  # flat tops exactly at the bound 3
    return (
        ("smooth 32x32", half(smooth(rng, 32, 32, 4.0))),
        ("smooth 48x20", half(smooth(rng, 20, 48, 6.0, top=2))),
        ("ramp 48x20", half(ramp)),
        ("plateau at the bound 32x32", half(plateau)),
        ("constant at the bound 16x16", half(np.full((16, 16), 2.5))),
        ("zero 32x32", half(np.zeros((32, 32)))),
    )


def views(rng, n, theta_max=85.0, theta=None):
    t = np.radians(rng.uniform(0, theta_max, n) if theta is None else np.full(n, theta))
    p = rng.uniform(0, 2 * np.pi, n)
    return np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1)


def parallax_cases(rng, hm):
    """(uv, wo, heightMax, steps, refinements, kinds) of every case."""
    cases = []

    def add(kind, uv, wo, height_max=hm, steps=None, refinements=None):
        n = len(uv)
        s = rng.choice(STEPS, n) if steps is None else np.broadcast_to(steps, n)
        r = rng.choice(REFINEMENTS, n) if refinements is None else np.broadcast_to(refinements, n)
        cases.append((uv, wo, np.broadcast_to(height_max, n), s, r, [kind] * n))

    uv = lambda n: rng.uniform(-1, 2, (n, 2))  # noqa: E731
    add("random views", uv(1200), views(rng, 1200))
    add("grazing, 89.9 degrees", uv(300), views(rng, 300, theta=89.9))
    edges = np.array([0, -0.0, 1, _ONE_BELOW, -1e-9, -0.25, -1, 1.5, 2, 5.03125])
    add("uv at and across the wrap", rng.choice(edges, (300, 2)), views(rng, 300))
    add("steps and refinements above the bounds", uv(20), views(rng, 20), steps=100, refinements=12)
    add("every step, 32 and 4", uv(100), views(rng, 100), steps=32, refinements=4)
    add("heightMax 0", uv(30), views(rng, 30), height_max=0.0)
    below = views(rng, 40) * np.array([1, 1, -1])
    below[:10, 2] = 0  # horizontal
    add("views from below and horizontal", uv(40), below)
    add("at the normal", uv(30), np.broadcast_to([0.0, 0, 1], (30, 3)))
    cat = lambda i: np.concatenate([c[i] for c in cases])  # noqa: E731
    return (
        cat(0).astype(_F),
        (cat(1) / np.linalg.norm(cat(1), axis=-1, keepdims=True).clip(1e-30)).astype(_F),
        cat(2).astype(_F),
        cat(3).astype(np.int64),
        cat(4).astype(np.int64),
        [k for c in cases for k in c[5]],
    )


def field_probes(rng, name, bits):
    height = bits.astype(_F)  # what the GPU reads from the R16F texture
    rows, cols = height.shape
    hm = height.max()
    uv, wo, hms, steps, refinements, kinds = parallax_cases(rng, hm)
    n = len(uv)
    out = np.zeros((n, 2), _F)
    robust = np.zeros(n, bool)
    for key in {
        (float(a), int(b), int(c)) for a, b, c in zip(hms, steps, refinements, strict=True)
    }:
        at = (hms == key[0]) & (steps == key[1]) & (refinements == key[2])
        out[at] = parallax_uv(height, uv[at], wo[at], *key)
        robust[at] = is_robust(height, uv[at], wo[at], *key)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.abs(wo[:, :2] / wo[:, 2:] / np.array([cols, rows]))
    reach = np.where(wo[:, 2] > 0, hms * np.nan_to_num(t, posinf=0).max(axis=-1), 0)
    scale = 1 + np.abs(uv).max(axis=-1) + np.abs(out).max(axis=-1) + reach
    spread = height_spread(height, uv)
    slack = 2 * spread * max(rows, cols) * 2.0**-22 * (1 + np.abs(uv).max(axis=-1))
    inputs = np.zeros((n, 12))
    inputs[:, 0:2] = uv
    inputs[:, 2] = hms
    inputs[:, 3] = steps
    inputs[:, 4:7] = wo
    inputs[:, 7] = refinements
    return {
        "name": name,
        "width": cols,
        "height": rows,
        "heightMax": float(hm),
        "bits": bits.view(np.uint16).ravel().tolist(),
        "inputs": inputs.astype(_F).astype(np.float64).tolist(),
        "kind": kinds,
        "uv": out.astype(np.float64).tolist(),
        "heightAt": height_at(height, uv).astype(np.float64).tolist(),
        "robust": robust.tolist(),
        "scale": scale.tolist(),
        "heightSlack": slack.tolist(),
    }


def light(beta, phi):
    c = np.cos(beta)
    return np.stack([c * np.cos(phi), c * np.sin(phi), np.sin(beta)], -1)


def horizon_probes(rng):
    cases = []

    def add(kind, alpha, wi, softness):
        cases.append((alpha, wi, np.broadcast_to(softness, len(wi)), [kind] * len(wi)))

    soft = lambda n: rng.choice([0.0, 0.2], n)  # noqa: E731
    alpha = lambda n: rng.uniform(0, 1.4, (n, 8))  # noqa: E731
    add("random lights", alpha(1200), views(rng, 1200, theta_max=90), soft(1200))
    normal = np.broadcast_to([0.0, 0, 1], (60, 3))
    add("at the normal", rng.uniform(0, 1.3, (60, 8)), normal, soft(60))  # below pi/2 - 0.2
    phi = rng.uniform(0, 2 * np.pi, 60)
    add("at the horizon", alpha(60), light(np.zeros(60), phi) * [1, 1, 0], soft(60))
    add("below the horizon", alpha(60), light(-rng.uniform(0, 1.5, 60), phi), soft(60))
    a = alpha(200)
    j = rng.integers(0, 8, 200)
    nudge = rng.choice([0, 1e-7, -1e-7, 1e-4, -1e-4], 200)
    beta = a[np.arange(200), j] + rng.uniform(-0.3, 0.3, 200)
    add("sector boundaries", a, light(beta, j * np.pi / 4 + nudge), soft(200))
    seam_phi = rng.choice([0, 2 * np.pi - 1e-7, 2 * np.pi - 1e-4, 1e-7, -1e-7, 2 * np.pi], 200)
    a = alpha(200)
    beta = a[:, 0] + rng.uniform(-0.3, 0.3, 200)
    wi = light(beta, seam_phi)
    wi[:20, 1] = -0.0  # y = -0: atan2 gives -0, not -pi
    add("the seam at 2 pi", a, wi, soft(200))
    a = alpha(200)
    f = rng.uniform(0, 8, 200)
    j0 = np.floor(f).astype(int) % 8
    w = f - np.floor(f)
    on = (1 - w) * a[np.arange(200), j0] + w * a[np.arange(200), (j0 + 1) % 8]
    add("on the horizon", a, light(on, f * np.pi / 4), soft(200))
    alphas = half(np.concatenate([c[0] for c in cases])).astype(_F)
    wi = np.concatenate([c[1] for c in cases]).astype(_F)
    softness = np.concatenate([c[2] for c in cases]).astype(_F)
    kinds = [k for c in cases for k in c[3]]
    value = horizon_visibility(alphas, wi, softness)  # softness per probe
    return alphas, wi, softness, kinds, value


def horizon_slope(alphas, wi, softness):
    """The visibility's change per radian of angle error, 0 where saturated with margin."""
    w = wi.astype(np.float64)
    phi = np.mod(np.arctan2(w[:, 1], w[:, 0]), 2 * np.pi)
    f = phi / (np.pi / 4)
    j0 = np.floor(f).astype(int) % 8
    a = f - np.floor(f)
    al = alphas.astype(np.float64)
    n = np.arange(len(w))
    horizon = (1 - a) * al[n, j0] + a * al[n, (j0 + 1) % 8]
    beta = np.arctan2(w[:, 2], np.hypot(w[:, 0], w[:, 1]))
    s = np.maximum(softness.astype(np.float64), 1e-4)
    blend = np.abs(np.diff(np.concatenate([al, al[:, :1]], axis=1), axis=1)).max(axis=1)
    ramp = np.abs(beta - horizon) < s + ANGLE_MARGIN
    return np.where(ramp & (w[:, 2] > 0), 1.5 / s * (1 + blend / (np.pi / 4)), 0)


def probes(seed):
    rng = np.random.default_rng(seed)
    alphas, wi, softness, kinds, value = horizon_probes(rng)
    inputs = np.concatenate([alphas, wi, softness[:, None]], axis=1)
    return {
        "fields": [field_probes(rng, name, bits) for name, bits in fields(rng)],
        "horizon": {
            "inputs": inputs.astype(np.float64).tolist(),
            "kind": kinds,
            "value": value.astype(np.float64).tolist(),
            "slope": horizon_slope(alphas, wi, softness).tolist(),
        },
    }


if __name__ == "__main__":
    if sys.argv[1:2] == ["probes"] and len(sys.argv) == 3:
        json.dump(probes(int(sys.argv[2])), sys.stdout, allow_nan=False)
    else:
        sys.exit(__doc__)
