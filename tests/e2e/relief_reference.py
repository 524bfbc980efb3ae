"""numpy side of the relief test of the real fragment shader (tests/e2e/relief.test.js).

Usage:
  relief_reference.py pack OUT [METHOD] pack the relief material into folder OUT, relief method
                                        rectified (default: with its horizon map) or reprojection
  relief_reference.py probes MATERIAL   {"cases": [...]}: scenes, meshes and per-pixel probes

The material (issue 14): a random known SPMM (spmm.core.model_sampling.random_spmm_model, 2
clusters, up to 3 lobes, 2 LPCA components) cut to 16 × 12 texels (W ≠ H, so a swapped axis
shows), with a known periodic height field of bumps (level-0 texel widths, 0 … HEIGHT_MAX) and
its horizon map (spmm.core.horizon.horizon_map), packed by spmm.io.packed_writer.pack as the
product packs it (steps 8, refinements 4, half-float textures). With method reprojection the same
model and height, without the horizon map, packed with relief.method "reprojection": the shader's
SPMM_PARALLAX 2 path (spmm.core.evaluate.reprojected_shade) shades each of the pixel's three view
vertices b at p_b = s − h(s) · t_b (spmm.core.reprojection.vertex_point).

Each case is a plane z = 0 (normal +z, tangent +x: the material frame is the world frame, x = u,
y = v) seen through a known perspective camera that it fills, with one white directional light.
The mesh has one vertex at every pixel corner (the corner's ray met with the plane, float64,
stored as float32), so the rasterizer's vertices land on pixel corners and what it interpolates
at a pixel centre is the plane point of the centre's ray, up to float32 rounding. Per pixel
(rows from the bottom, as readRenderTargetPixels gives them) the probe is what spmm.frag.glsl's
main sees there, recovered from the geometry in float64: uv0 = the plane point's uv, wo =
normalize(cameraPosition − P) (the camera position float32-exact), wi = the light's direction.

Per pixel and step count (8, 0) the reference also says whether the pixel can be compared:
"robust" (spmm.core.parallax.is_robust at POSITION_DELTA: no compare of the march within
float32 rounding, plus the geometry's GEOMETRY_UNITS, of a tie, so the GPU's bracket is numpy's)
and "clear": the marched uv (numpy's, the one spmm eval shades) is more than EDGE_TEXELS +
UV_ULPS · 2⁻²⁴ · scale · size texels from a texel edge, scale = 1 + |uv0| + |uv| + heightMax · |t|
(the terms that the final uv0 + z t and the divisions in t and dz round, as
tests/e2e/parallax.test.js bounds them), so the GPU's nearest texel is numpy's. With relief
method reprojection at 8 steps, "robust" also needs the view lookup to be robust (no triangle's
smallest λ within view_margin of −INSIDE_EPSILON at wo's projected point, as
tests/e2e/lookup_reference.py's robust, so the GPU's view vertices are numpy's), and "clear" holds
for every p_b of a vertex with weight > 0 wherever in the box of the march's bound s lies
(p_b moves with s and with h(s)). Where it does not, "low8" and "high8" bound the value over
every texel the GPU may pick (vertex_candidates): the test compares those pixels with the
interval.
"visibilitySlack" is what the GPU's horizon visibility may differ by (tests/e2e/parallax.test.js's
bound VISIBILITY_ABS + slope · ANGLE_TOLERANCE, slope the most V changes per radian of angle
error, 0 where saturated with ANGLE_MARGIN to spare) at the texel of the 8-step march. "moved8",
"moved0": how far the march moved uv0, in texels (the larger axis).
"""

import dataclasses
import json
import sys

import numpy as np

_F = np.float32
W, H = 16, 12  # texels: columns (u), rows (v)
HEIGHT_MAX = 3.0  # level-0 texel widths
SOFTNESS = 0.1  # radians
# How far the geometry's uv0 and wo may be from what main sees (relief.test.js measures it), in
# units of 2⁻²⁴ (1 + |uv0| + heightMax |t|): added to what float32 rounding in the march itself
# may do when both sides have the same inputs (is_robust's default 2⁻²¹, 8 units; the uv bound
# 16 units of tests/e2e/parallax.test.js).
GEOMETRY_UNITS = 8
POSITION_DELTA = 2.0**-21 + GEOMETRY_UNITS * 2.0**-24
UV_ULPS = 16 + GEOMETRY_UNITS
EDGE_TEXELS = 1e-5
VISIBILITY_ABS = 1e-5  # tests/e2e/parallax.test.js
ANGLE_TOLERANCE = 1e-5
ANGLE_MARGIN = 1e-4
# The view lookup's margin in λ (view_margin): tests/e2e/lookup_reference.py's ROBUST_MARGIN
# (1e-6, float32 λ on exact inputs) plus what the geometry's wo error moves λ by, with wo.x and
# wo.y within WO_UNITS · 2⁻²⁴ of main's (relief.test.js measures it against WO_UNITS).
LOOKUP_MARGIN = 1e-6
WO_UNITS = 4
STEPS = (8, 0)
METHODS = ("rectified", "reprojection")
PIXELS = (64, 48)  # the render target of every case


def heights():
    """Bumps, periodic over W × H, minimum 0 and maximum HEIGHT_MAX (level-0 texel widths)."""
    y, x = np.mgrid[0:H, 0:W] + 0.5
    h = (
        np.cos(2 * np.pi * (x / W + 0.1))
        + 0.7 * np.cos(2 * np.pi * (y / H * 2 - 0.2))
        + 0.5 * np.sin(2 * np.pi * (x / W * 3 + y / H))
    )
    h -= h.min()
    return (h * HEIGHT_MAX / h.max()).astype(_F)


def pack_material(out, method="rectified"):
    from spmm.core.directions import ubo2003_directions
    from spmm.core.horizon import horizon_map
    from spmm.core.model_sampling import random_spmm_model
    from spmm.core.relief import Relief
    from spmm.io.packed_writer import pack

    d = ubo2003_directions()
    square = random_spmm_model(W, d, d, clusters=2, lobes_per_cluster=4, max_lobes=3, seed=14)
    model = dataclasses.replace(
        square,
        cluster=square.cluster[:H],
        texel_lobes=square.texel_lobes[:H],
        texel_weights=square.texel_weights[:H],
        lpca_coeff=square.lpca_coeff[:H],
    )
    height = heights()
    if method == "reprojection":  # fitted to the BTF as measured: no horizon map
        relief = Relief(height, None, SOFTNESS, method)
    else:
        relief = Relief(height, horizon_map(height), SOFTNESS)
    pack(model, {}, out, f"relief-probe-{method}", (4.0, 3.0), relief=relief, relief_method=method)


def unit(v):
    v = np.asarray(v, np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def direction(elevation_deg, azimuth_deg):
    e, a = np.radians(elevation_deg), np.radians(azimuth_deg)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


# name, camera position, look azimuth and depression (degrees), vertical fov (degrees), uv offset
# (uv = (P.x, P.y) + offset: every case's uv crosses a whole number), light (elevation, azimuth;
# the last one below the horizon: every value 0).
CASES = (
    ("near-normal", (0.25, 0.5, 1.5), 0, 90, 36, (-0.2, 0.45), (35, 60)),
    ("oblique", (-0.3, 0.2, 0.6), 45, 40, 24, (0.1, -0.3), (25, 250)),
    ("grazing, 85 degrees", (0.0, 0.0, 0.05), 120, 5, 4, (0.3, 0.7), (15, 300)),
    ("grazing, 89.9 degrees, azimuth 30", (0.1, -0.2, 0.005), 30, 0.1, 0.06, (0, 0), (28, 170)),
    ("grazing, 89.9 degrees, azimuth 200", (0.3, 0.4, 0.002), 200, 0.1, 0.06, (-0.5, 1), (20, 90)),
    ("the light below the horizon", (-0.3, 0.2, 0.6), 45, 40, 24, (0.1, -0.3), (-5, 30)),
)


def camera(position, azimuth, depression, fov, aspect, near, far):
    """(matrixWorld, projection) 4 × 4 float64: looking along azimuth, depression degrees down."""
    a, d = np.radians(azimuth), np.radians(depression)
    forward = np.array([np.cos(d) * np.cos(a), np.cos(d) * np.sin(a), -np.sin(d)])
    right = np.array([np.sin(a), -np.cos(a), 0.0])
    back = -forward
    up = np.cross(back, right)
    world = np.eye(4)
    world[:3, 0], world[:3, 1], world[:3, 2], world[:3, 3] = right, up, back, position
    f = 1 / np.tan(np.radians(fov) / 2)
    projection = np.zeros((4, 4))
    projection[0, 0], projection[1, 1] = f / aspect, f
    projection[2, 2] = (far + near) / (near - far)
    projection[2, 3] = 2 * far * near / (near - far)
    projection[3, 2] = -1
    return world, projection


def plane_points(world, fov, aspect, ndc):
    """The plane z = 0 where the rays through ndc (…, 2) meet it, float64 (…, 3)."""
    t = np.tan(np.radians(fov) / 2)
    local = np.stack([ndc[..., 0] * t * aspect, ndc[..., 1] * t, -np.ones(ndc.shape[:-1])], -1)
    ray = local @ world[:3, :3].T
    if not (ray[..., 2] < 0).all():
        raise ValueError("a pixel's ray misses the plane: the case must fill the screen")
    origin = world[:3, 3]
    return origin + (-origin[2] / ray[..., 2])[..., None] * ray


def visibility_slack(alpha, wi, softness):
    """VISIBILITY_ABS + slope · ANGLE_TOLERANCE (…): slope the most V changes per radian of
    error in the light's angles, 0 where the smoothstep is saturated with ANGLE_MARGIN to spare."""
    w = np.broadcast_to(np.asarray(wi, np.float64), (*alpha.shape[:-1], 3))
    phi = np.mod(np.arctan2(w[..., 1], w[..., 0]), 2 * np.pi)
    f = phi / (np.pi / 4)
    j0 = np.floor(f).astype(np.int64) % 8
    j1 = (j0 + 1) % 8
    a = f - np.floor(f)
    a0 = np.take_along_axis(alpha, j0[..., None], -1)[..., 0]
    a1 = np.take_along_axis(alpha, j1[..., None], -1)[..., 0]
    horizon = (1 - a) * a0 + a * a1
    beta = np.arctan2(w[..., 2], np.hypot(w[..., 0], w[..., 1]))
    s = max(softness, 1e-4)
    gain = 1 + np.abs(a1 - a0) / (np.pi / 4)
    saturated = np.abs(beta - horizon) > s + ANGLE_MARGIN * gain
    slope = np.where(saturated, 0.0, 1.5 / s * gain)
    return VISIBILITY_ABS + slope * ANGLE_TOLERANCE


def as_float32(values):
    """A flat list of the values rounded to float32 (the vertex attributes three uploads)."""
    return np.asarray(values, _F).astype(np.float64).ravel().tolist()


def clear_of_edges(uv, room):
    """(…,) True where uv (…, 2) is more than room (…,) texels from every texel edge."""
    g = (uv - np.floor(uv)) * np.array([W, H])
    return np.abs(g - np.round(g)).min(axis=-1) > room


def view_margin(tri):
    """The λ margin of view_robust: LOOKUP_MARGIN + what a move of wo.xy by WO_UNITS · 2⁻²⁴ in
    each of x and y (|Δp| ≤ √2 of that; the hull's radial move only shrinks it) moves λ by:
    λ1,2 by |T⁻¹| |Δp| (spectral norm, the largest triangle's), λ3 = 1 − λ1 − λ2 by √2 times
    that. Under 1e-5 (INSIDE_EPSILON), so a point on the hull's boundary (λ 0) is not near."""
    largest = np.linalg.norm(tri.tinv, ord=2, axis=(1, 2)).max()
    return LOOKUP_MARGIN + np.sqrt(2) * largest * np.sqrt(2) * WO_UNITS * 2.0**-24


def view_robust(wo, tri):
    """(N,) True where float32 cannot change the view lookup of wo (N, 3): at the point
    direction_weights looks up (moved onto the hull where outside), no triangle's smallest λ is
    within view_margin of −INSIDE_EPSILON."""
    from spmm.core.interpolation import INSIDE_EPSILON, hull_gauge, triangle_barycentric

    p = wo[:, :2]
    g = hull_gauge(p, tri.hull)
    p = p / np.maximum(g, 1.0)[:, None]
    lam = triangle_barycentric(p[:, None], tri, np.arange(len(tri.triangles)))
    near = np.abs(lam.min(axis=-1) + INSIDE_EPSILON) < view_margin(tri)
    return ~np.any(near, axis=1)


def box_points(marched, error):
    """(N, 9, 2) uv: where the bilinear heights' extremes over the box marched ± error (uv, per
    axis) can lie. h is bilinear between texel centres, so over the box it is bilinear on each
    piece between the texel-centre lines that cross it (at most one per axis: the box is far
    under a texel), and so is p_b = s − h(s) · t_b; a bilinear function takes its extremes at
    its rectangle's corners: the box's corners and where the lines cross its edges."""
    size = np.array([W, H], np.float64)
    lo = marched - error[:, None]
    hi = marched + error[:, None]
    line = np.floor(hi * size - 0.5)  # the texel-centre line (line + 0.5) / size, if inside
    mid = np.where(np.floor(lo * size - 0.5) < line, (line + 0.5) / size, lo)
    axes = np.stack([lo, mid, hi], axis=1)  # (N, 3, 2)
    u = np.repeat(axes[:, :, 0], 3, axis=1)
    v = np.tile(axes[:, :, 1], (1, 3))
    return np.stack([u, v], axis=-1)


def vertex_terms(data, wo, wi, view, rows, cells):
    """(R, K, 3): one view vertex's term (spmm.core.evaluate.reprojected_shade's, before the
    blend) at the level-0 texels cells (R, K, 2) (x, y, unwrapped) of pixels rows (R,), with the
    view ids and weights `view` (N, 3) each (the vertex's alone: the total at b)."""
    from dataclasses import replace

    from spmm.core.evaluate import spmm_light, spmm_prepare_texel

    level0 = data.material.pyramid[0]
    r, k = cells.shape[:2]
    texel = np.stack(
        [
            level0.x + np.mod(cells[..., 0], W),
            level0.y + np.mod(cells[..., 1], H),
            np.zeros((r, k), np.int64),
        ],
        axis=-1,
    ).reshape(-1, 3)
    ids, weights = (np.repeat(a[rows], k, axis=0) for a in view)
    fragment = replace(
        spmm_prepare_texel(data, texel, np.repeat(wo[rows], k, axis=0)), view=(ids, weights)
    )
    return spmm_light(data, fragment, np.broadcast_to(wi, (r * k, 3))).reshape(r, k, 3)


def vertex_candidates(data, marched, wo, wi, error):
    """(clear (N,), low (N, 3), high (N, 3)) of relief method reprojection at the march's s
    within `error` (N,) uv of numpy's in each axis: the texels the GPU may pick for each view
    vertex b of weight > 0 (at p_b = s − h(s) · t_b, spmm.core.reprojection.vertex_point, over
    box_points, each moved ± its own rounding: EDGE_TEXELS + 2 · 2⁻²⁴ (|p_b| + h |t_b|) uv for the
    product and the difference, plus height_at's 16 · 2⁻²⁴ (1 + heightMax) times |t_b|,
    tests/e2e/parallax.test.js), and the interval of the value over those choices (each vertex's
    term as spmm.core.evaluate.reprojected_shade computes it: spmm_prepare_texel with the view
    weights at b alone, spmm_light, times w_b / total; the terms add, so the intervals do).
    clear: one texel for every vertex, where the GPU's value is spmm eval's up to the bound."""
    from spmm.core.interpolation import direction_weights
    from spmm.core.parallax import height_at
    from spmm.core.reprojection import view_points

    size = np.array([W, H], np.float64)
    n = len(marched)
    points = box_points(marched, error)
    hs = np.asarray(height_at(data.relief.height, points), np.float64)  # (N, 9)
    ids, weights = direction_weights(wo, data.view_triangulation)
    total = weights.sum(axis=-1)
    dirs = view_points(data.view_triangulation).astype(np.float64)
    clear = np.ones(n, bool)
    low = np.zeros((n, 3))
    high = np.zeros((n, 3))
    signs = np.array([(-1, -1), (-1, 1), (1, -1), (1, 1)], np.float64)
    for b in range(3):
        used = weights[:, b] > 0
        if not used.any():
            continue
        v = dirs[ids[:, b]]
        z = np.where(v[:, 2:] > 0, v[:, 2:], 1.0)
        t = np.where(v[:, 2:] > 0, v[:, :2] / z / size, 0.0)  # uv per texel of height
        p = (points - hs[..., None] * t[:, None]) * size  # (N, 9, 2) texels
        reach = np.abs(p / size).max(axis=(1, 2)) + HEIGHT_MAX * np.abs(t).max(axis=-1)
        rounding = 2 * 2.0**-24 * reach + 16 * 2.0**-24 * (1 + HEIGHT_MAX) * np.abs(t).max(axis=-1)
        room = EDGE_TEXELS + rounding * max(W, H)
        moved = np.floor(p[:, :, None, :] + room[:, None, None, None] * signs).reshape(n, -1, 2)
        first, last = moved.min(axis=1).astype(np.int64), moved.max(axis=1).astype(np.int64)
        if np.any(last - first > 1):
            raise ValueError("a p_b box spans more than two texels: the march's bound is too wide")
        # Every texel of the range's bounding box (the image of the box need not hold a corner
        # in each): (first, first), (first x, last y), (last x, first y), (last, last).
        cells = np.where(signs[None] > 0, last[:, None], first[:, None])  # (N, 4, 2)
        one = np.all(first == last, axis=-1)
        clear &= one | ~used
        only = np.zeros((n, 3))
        only[:, b] = total

        term = vertex_terms(data, wo, wi, (ids, only), np.arange(n), cells[:, :1])[:, 0]
        t_low, t_high = term.copy(), term.copy()
        many = np.flatnonzero(~one & used)  # the few pixels with a choice: every cell
        if many.size:
            every = vertex_terms(data, wo, wi, (ids, only), many, cells[many])
            t_low[many], t_high[many] = every.min(axis=1), every.max(axis=1)
        blend = np.where(used, weights[:, b] / np.where(total > 0, total, 1.0), 0.0)[:, None]
        low += blend * t_low
        high += blend * t_high
    return clear, low, high


def case_probes(data, name, position, azimuth, depression, fov, offset, light):
    from spmm.core.evaluate import Knobs, relief_uv, reprojecting, texel_index
    from spmm.core.parallax import is_robust

    relief = data.relief
    cols, rows = PIXELS
    aspect = cols / rows
    position = np.asarray(position, _F).astype(np.float64)  # cameraPosition, float32-exact
    world, _ = camera(position, azimuth, depression, fov, aspect, 1.0, 2.0)
    i, j = np.meshgrid(np.arange(cols + 1), np.arange(rows + 1))
    corners = plane_points(world, fov, aspect, np.stack([2 * i / cols - 1, 2 * j / rows - 1], -1))
    forward = -world[:3, 2]
    depth = (corners - position) @ forward
    near, far = 0.5 * depth.min(), 2.0 * depth.max()
    world, projection = camera(position, azimuth, depression, fov, aspect, near, far)
    i, j = np.meshgrid(np.arange(cols) + 0.5, np.arange(rows) + 0.5)
    centres = plane_points(world, fov, aspect, np.stack([2 * i / cols - 1, 2 * j / rows - 1], -1))
    centres = centres.reshape(-1, 3)
    uv0 = centres[:, :2] + offset
    wo = unit(position - centres)
    wi = unit(direction(*light))
    height = relief.height
    out = {
        "name": name,
        "width": cols,
        "height": rows,
        # Column-major, as three's Matrix4.fromArray reads them.
        "matrixWorld": world.T.ravel().tolist(),
        "projection": projection.T.ravel().tolist(),
        "light": wi.tolist(),
        "positions": as_float32(corners),
        "uvs": as_float32(corners[..., :2] + offset),
        "uv": uv0.tolist(),
        "wo": wo.tolist(),
        "viewAngles": np.degrees(np.arccos([wo[:, 2].max(), wo[:, 2].min()])).tolist(),
    }
    with np.errstate(divide="ignore"):
        t = np.abs(wo[:, :2] / wo[:, 2:] / np.array([W, H])).max(axis=-1)
    for steps in STEPS:
        marched = relief_uv(data, uv0, wo, Knobs(parallax_steps=steps))
        robust = is_robust(
            height, uv0, wo, relief.height_max, steps, data.relief_refinements, POSITION_DELTA
        )
        reach = relief.height_max * t if steps else 0.0
        scale = 1 + np.abs(uv0).max(axis=-1) + np.abs(marched).max(axis=-1) + reach
        if reprojecting(data, Knobs(parallax_steps=steps)):
            error = UV_ULPS * 2.0**-24 * scale
            clear, low, high = vertex_candidates(data, marched, wo, wi, error)
            robust = robust & view_robust(wo, data.view_triangulation)
            out[f"low{steps}"], out[f"high{steps}"] = low.tolist(), high.tolist()
        else:
            room = EDGE_TEXELS + UV_ULPS * 2.0**-24 * scale * max(W, H)
            clear = clear_of_edges(marched, room)
        out[f"robust{steps}"] = robust.tolist()
        out[f"clear{steps}"] = clear.tolist()
        out[f"moved{steps}"] = (np.abs(marched - uv0).max(axis=-1) * max(W, H)).tolist()
        if steps and relief.horizon is not None:
            y, x = texel_index(marched, height.shape)
            out["visibilitySlack"] = visibility_slack(
                relief.horizon[y, x].astype(np.float64), wi, relief.softness
            ).tolist()
    return out


def main(argv):
    if len(argv) in (2, 3) and argv[0] == "pack" and argv[2:3] in ([], *[[m] for m in METHODS]):
        pack_material(*argv[1:])
        return
    if len(argv) != 2 or argv[0] != "probes":
        sys.exit(__doc__)
    from spmm.io.packed_reader import load_packed

    data, _ = load_packed(argv[1])
    cases = [case_probes(data, *c) for c in CASES]
    doc = {
        "method": data.relief_method,
        "heightMax": data.relief.height_max,
        "texels": [W, H],
        "geometryUnits": GEOMETRY_UNITS,
        "woUnits": WO_UNITS,
        "cases": cases,
    }
    json.dump(doc, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1:])
