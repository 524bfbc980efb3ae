"""The median cut of an HDR environment into directional lights: the numpy twin of
src/environment/medianCut.js.

Debevec 2005, "A Median Cut Algorithm for Light Probe Sampling" (issue 15): the viewer lights a
material with N lights cut from an equirectangular map while the view moves, and draws fresh
directions inside the same regions (spmm.core.environment_sampling) while it is still. Same
algorithm, same splits and the same sums in the same order as the JavaScript, so the results
agree to float rounding (only sin and cos may differ by an ulp between V8 and numpy).

Conventions (issue 15):
- A map is an (H, W, 3 | 4) float array of linear radiance (alpha ignored), rows from the TOP of
  the image: row 0 touches the zenith (+y).
- Texel (column c, row r) covers polar angle θ ∈ [π r/H, π (r+1)/H] from +y and azimuth
  φ ∈ [2π c/W − π, 2π (c+1)/W − π]; a direction (θ, φ) is (cos φ sin θ, cos θ, sin φ sin θ):
  three.js's equirectUv (u = atan(z, x)/(2π) + 0.5, v = asin(y)/π + 0.5, v = 1 the image's top
  row because HDRLoader textures have flipY = true).
- A texel's solid angle is exactly (2π/W)(cos θ_top − cos θ_bottom); the map is piecewise
  constant per texel, and "the integral" is that function's.
- A texel's weight, for splitting and sampling: luminance (0.2126 R + 0.7152 G + 0.0722 B) ×
  solid angle. Colours are ≥ 0 and finite (refused otherwise); a region of weight 0 gives a
  black light.

The cut: summed-area tables of the weights (float64). Greedily, the region of largest weight with
more than one texel is split along its longer side (angular extents: cols · (2π/W) · sin θ at the
region's centre row against rows · π/H; for a 2:1 map the same as cols · sin θ against rows), at
the cut that best halves its weight. Near-ties (within TIE × the map's weight) go to the earlier
region, the cut nearest the middle (then the lower one), and columns.
"""

import math
from functools import cmp_to_key

import numpy as np

from spmm.errors import SPMMError

MAX_LIGHTS = 64  # most lights a cut gives (the viewer's light loop has a fixed maximum)
TIE = 1e-12  # weights closer than this × the map's total weight count as equal
SIDE_TIE = 1e-9  # angular extents closer than this, relatively, count as equal


def luminance(rgb):
    """Rec. 709 luminance of linear RGB (…, 3 | 4) → (…)."""
    return 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]


def texel_solid_angle(height, width, row):
    """The solid angle (sr) of a texel of row `row` (an int or an array) in a `width` × `height`
    map: (2π/W)(cos θ_top − cos θ_bottom), written as (2π/W) · 2 sin θ_mid sin(Δθ/2), the same
    number without the cancellation near the poles."""
    row = np.asarray(row, dtype=np.float64)
    return (
        (2 * np.pi / width)
        * 2
        * np.sin(np.pi * (2 * row + 1) / (2 * height))
        * np.sin(np.pi / (2 * height))
    )


def checked_map(data, who="map"):
    """The map's RGB as float64 (H, W, 3), after checking shape and values; `who` names it."""
    data = np.asarray(data)
    if data.dtype.kind != "f":
        raise SPMMError(f"{who}: dtype {data.dtype}; expected floating-point radiance")
    if data.ndim != 3 or data.shape[2] not in (3, 4) or data.shape[0] < 1 or data.shape[1] < 1:
        raise SPMMError(
            f"{who}: shape {data.shape}; expected (H, W, 3) or (H, W, 4), rows from the top"
        )
    rgb = data[..., :3].astype(np.float64)
    bad = ~(np.isfinite(rgb) & (rgb >= 0)).all(axis=-1)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise SPMMError(
            f"{who}: texel (column {c}, row {r}) is {rgb[r, c].tolist()}; "
            "radiance must be finite and ≥ 0"
        )
    return rgb


def texel_weights(rgb):
    """Luminance × solid angle of every texel (H, W), float64."""
    height, width = rgb.shape[:2]
    return luminance(rgb) * texel_solid_angle(height, width, np.arange(height))[:, None]


def _sequential_sum(x):
    """Σ x in order, one accumulator (as the JavaScript loops add): the last running sum."""
    x = np.ravel(x)
    return float(np.cumsum(x)[-1]) if x.size else 0.0


def map_integral(data):
    """The integral of the map over the sphere, [r, g, b] = Σ radiance × solid angle."""
    rgb = checked_map(data, "map_integral")
    height, width = rgb.shape[:2]
    scaled = rgb * texel_solid_angle(height, width, np.arange(height))[:, None, None]
    return [_sequential_sum(scaled[..., k]) for k in range(3)]


def _summed_area_table(weights):
    height, width = weights.shape
    sat = np.zeros((height + 1, width + 1))
    sat[1:, 1:] = np.cumsum(np.cumsum(weights, axis=1), axis=0)
    return sat


def _rect(sat, col0, col1, row0, row1):
    return sat[row1, col1] - sat[row0, col1] - sat[row1, col0] + sat[row0, col0]


def _best_cut(sat, region, by_columns, tie):
    """The index of the first column (row) of the second part of the cut that best halves it."""
    col0, col1, row0, row1, weight = region
    if by_columns:
        start, end = col0, col1
        k = np.arange(start + 1, end)
        part = sat[row1, k] - sat[row0, k] - sat[row1, col0] + sat[row0, col0]
    else:
        start, end = row0, row1
        k = np.arange(start + 1, end)
        part = sat[k, col1] - sat[row0, col1] - sat[k, col0] + sat[row0, col0]
    d = np.abs(2 * part - weight)
    candidates = k[d <= d.min() + tie]
    return int(candidates[np.argmin(np.abs(2 * (candidates - start) - (end - start)))])


def _splits_columns(region, width, height):
    col0, col1, row0, row1, _ = region
    cols, rows = col1 - col0, row1 - row0
    if rows == 1:
        return True
    if cols == 1:
        return False
    across = cols * (2 * math.pi / width) * math.sin(math.pi * (row0 + row1) / (2 * height))
    return across >= rows * (math.pi / height) * (1 - SIDE_TIE)


def _region_light(rgb, weights, region):
    col0, col1, row0, row1, _ = region
    height, width = weights.shape
    w = weights[row0:row1, col0:col1]
    omega = texel_solid_angle(height, width, np.arange(row0, row1))[:, None]
    weight = _sequential_sum(w)
    sum_c = _sequential_sum(w * (np.arange(col0, col1) + 0.5)[None, :])
    sum_r = _sequential_sum(w * (np.arange(row0, row1) + 0.5)[:, None])
    color = [_sequential_sum(rgb[row0:row1, col0:col1, k] * omega) for k in range(3)]
    # The weight-weighted centroid of the texel centres lies inside the region; a black region
    # takes its middle.
    c_bar = sum_c / weight if weight > 0 else (col0 + col1) / 2
    r_bar = sum_r / weight if weight > 0 else (row0 + row1) / 2
    theta = math.pi * r_bar / height
    phi = 2 * math.pi * c_bar / width - math.pi
    s = math.sin(theta)
    return {
        "direction": [math.cos(phi) * s, math.cos(theta), math.sin(phi) * s],
        "color": color,
        "weight": weight,
        "region": {"col0": col0, "col1": col1, "row0": row0, "row1": row1},
    }


def median_cut(data, n):
    """The median cut of map `data` (H, W, 3 | 4) into `n` lights (an integer 1…64), sorted by
    weight descending: dicts {direction: [x, y, z] (unit), color: [r, g, b] (Σ radiance × solid
    angle over the region, so the colours sum to map_integral), weight (Σ luminance × solid
    angle), region: {col0, col1, row0, row1} (texels, half-open)}."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 1 <= n <= MAX_LIGHTS:
        raise SPMMError(f"median_cut: n is {n!r}, not an integer from 1 to {MAX_LIGHTS}")
    n = int(n)
    rgb = checked_map(data, "median_cut")
    height, width = rgb.shape[:2]
    if width * height < n:
        raise SPMMError(
            f"median_cut: the map has {width * height} texels ({width} × {height}), "
            f"fewer than n = {n}"
        )
    weights = texel_weights(rgb)
    sat = _summed_area_table(weights)
    tie = TIE * sat[height, width]
    regions = [(0, width, 0, height, _rect(sat, 0, width, 0, height))]
    while len(regions) < n:
        best = -1
        for i, g in enumerate(regions):
            if g[1] - g[0] == 1 and g[3] - g[2] == 1:
                continue
            if best < 0 or g[4] > regions[best][4] + tie:
                best = i
        col0, col1, row0, row1, _ = g = regions[best]
        by_columns = _splits_columns(g, width, height)
        k = _best_cut(sat, g, by_columns, tie)
        parts = (
            [(col0, k, row0, row1), (k, col1, row0, row1)]
            if by_columns
            else [(col0, col1, row0, k), (col0, col1, k, row1)]
        )
        a, b = ((*p, _rect(sat, *p)) for p in parts)
        regions[best] = a
        regions.append(b)
    lights = [(i, _region_light(rgb, weights, g)) for i, g in enumerate(regions)]

    def order(p, q):
        wp, wq = p[1]["weight"], q[1]["weight"]
        if abs(wp - wq) > tie:
            return -1 if wp > wq else 1
        return p[0] - q[0]

    return [light for _, light in sorted(lights, key=cmp_to_key(order))]
