"""Importance sampling of an HDR environment, stratified by the median cut's regions: the numpy
twin of src/environment/environmentSampler.js.

Debevec 2005, "A Median Cut Algorithm for Light Probe Sampling" (issue 15): while the view is
still, each accumulation sample lights the material with one fresh direction per region of
spmm.core.median_cut instead of the region's fixed light, so the mean over samples converges to
the true environment integral. Conventions: those of spmm.core.median_cut.

Region j's sample: a texel t drawn by the region's CDF of weights (luminance × solid angle), then
a point uniform in the texel's solid angle (uniform in φ and in cos θ). Its colour,
radiance_t × W_j / lum_t (W_j the region's weight), is the one-sample estimator's weight:
E[colour · f(direction)] = ∫_region L f dω for any f. A region of weight 0 draws its texels
uniformly and gives black.

Random numbers, the same bit for bit as the JavaScript's: sample s of region j uses
(u₀, u₁, u₂) = Halton(s) in bases 5, 7 and 11 (the radical inverse computed as
src/viewer/jitter.js does), each moved by a Cranley–Patterson rotation: the top 24 bits of
spmm.core.random.pcg4d(j, 15, 0, 0) × 2⁻²⁴. The camera's jitter takes bases 2 and 3 of the same
index, so pixel position and light directions together are the first five Halton dimensions.
The draws then agree with the JavaScript's to float rounding (a texel choice could differ only
where u₀ · W_j falls within an ulp of a CDF step, since sin and cos may differ by an ulp).
"""

import numpy as np

from spmm.core.median_cut import checked_map, luminance, texel_solid_angle, texel_weights
from spmm.core.random import pcg4d
from spmm.errors import SPMMError

SAMPLE_BASES = (5, 7, 11)  # the Halton bases of (texel, φ, cos θ); 2 and 3 are the camera's
ROTATION_SALT = 15  # the second word of the rotation hash's input (issue 15)


def halton(index, base):
    """The radical inverse of integer `index` (…) in `base`, float64 (…) in [0, 1): the same
    operations, in the same order, as halton of src/viewer/jitter.js."""
    i = np.array(index, dtype=np.int64)
    value = np.zeros(i.shape)
    fraction = 1.0
    while np.any(i > 0):
        fraction /= base
        value = value + fraction * (i % base)
        i = i // base
    return value


def region_rotation(j):
    """Region j's Cranley–Patterson rotation: three exact 24-bit fractions in [0, 1)."""
    words = pcg4d(np.array([j, ROTATION_SALT, 0, 0], dtype=np.uint32))
    return (words[:3] >> np.uint32(8)).astype(np.float64) / 16777216.0


def sample_numbers(sample_index, rotation):
    """The three uniform numbers (…, 3) in [0, 1) of samples `sample_index` (…) of a region
    with rotation `rotation` (3,)."""
    u = np.stack([halton(sample_index, b) + rotation[k] for k, b in enumerate(SAMPLE_BASES)], -1)
    return np.where(u >= 1, u - 1, u)


def _checked_regions(lights, width, height):
    who = "environment_sampler"
    if not isinstance(lights, list | tuple) or not lights:
        raise SPMMError(f"{who}: lights is not a non-empty list")
    owner = np.full((height, width), -1)
    regions = []
    for j, light in enumerate(lights):
        g = light.get("region") if isinstance(light, dict) else None
        keys = ("col0", "col1", "row0", "row1")
        ok = isinstance(g, dict) and all(
            isinstance(g.get(k), int | np.integer) and not isinstance(g.get(k), bool) for k in keys
        )
        ok = ok and 0 <= g["col0"] < g["col1"] <= width and 0 <= g["row0"] < g["row1"] <= height
        if not ok:
            raise SPMMError(
                f"{who}: lights[{j}].region is {g!r}; expected integer col0 < col1 ≤ {width}, "
                f"row0 < row1 ≤ {height}, from 0"
            )
        col0, col1, row0, row1 = (int(g[k]) for k in keys)
        taken = owner[row0:row1, col0:col1]
        if (taken >= 0).any():
            r, c = np.argwhere(taken >= 0)[0]
            raise SPMMError(
                f"{who}: regions of lights[{taken[r, c]}] and lights[{j}] overlap at texel "
                f"({col0 + c}, {row0 + r})"
            )
        taken[...] = j
        regions.append((col0, col1, row0, row1))
    if (owner < 0).any():
        r, c = np.argwhere(owner < 0)[0]
        raise SPMMError(f"{who}: texel ({c}, {r}) is in no light's region")
    return regions


class EnvironmentSampler:
    """A sampler of a map stratified by the regions of median_cut's lights (see the module)."""

    def __init__(self, data, lights):
        self.rgb = checked_map(data, "environment_sampler")
        self.height, self.width = self.rgb.shape[:2]
        self.lum = luminance(self.rgb)
        weights = texel_weights(self.rgb)
        self.regions = _checked_regions(lights, self.width, self.height)
        self.cosines = np.cos(np.pi * np.arange(self.height + 1) / self.height)
        # Row-major CDFs, summed in order with one accumulator as the JavaScript does.
        self.cdfs = [np.cumsum(weights[r0:r1, c0:c1]) for c0, c1, r0, r1 in self.regions]
        self.weights = np.array([cdf[-1] for cdf in self.cdfs])
        self.map_weight = float(np.cumsum(self.weights)[-1])
        self.rotations = [region_rotation(j) for j in range(len(self.regions))]

    def sample_arrays(self, sample_indices):
        """Directions and colours (S, N, 3) of samples `sample_indices` (S,) for the N regions:
        row s is sample_lights(sample_indices[s])."""
        index = np.asarray(sample_indices)
        if index.dtype.kind not in "iu" or index.ndim != 1 or (index < 0).any():
            raise SPMMError(
                f"environment_sampler: sample indices {sample_indices!r} are not whole numbers ≥ 0"
            )
        count = len(self.regions)
        directions = np.zeros((len(index), count, 3))
        colours = np.zeros((len(index), count, 3))
        for j, (col0, col1, row0, _) in enumerate(self.regions):
            cdf, weight = self.cdfs[j], self.weights[j]
            u = sample_numbers(index, self.rotations[j])
            if weight > 0:
                t = np.searchsorted(cdf, u[:, 0] * weight, side="right")
                # u₀ · W can round up to W: the last texel of positive weight.
                t = np.where(t >= len(cdf), np.searchsorted(cdf, weight, side="left"), t)
            else:
                t = np.minimum(len(cdf) - 1, np.floor(u[:, 0] * len(cdf)).astype(np.int64))
            cols = col1 - col0
            r = row0 + t // cols
            c = col0 + t % cols
            phi = 2 * np.pi * (c + u[:, 1]) / self.width - np.pi
            top, bottom = self.cosines[r], self.cosines[r + 1]
            cos_theta = top - u[:, 2] * (top - bottom)
            sin_theta = np.sqrt(np.maximum(0, (1 - cos_theta) * (1 + cos_theta)))
            directions[:, j] = np.stack(
                [np.cos(phi) * sin_theta, cos_theta, np.sin(phi) * sin_theta], -1
            )
            if weight > 0:
                colours[:, j] = self.rgb[r, c] * (weight / self.lum[r, c])[:, None]
        return directions, colours

    def sample_lights(self, sample_index):
        """[{direction: [x, y, z], color: [r, g, b]}], one per light in the lights' order, for
        sample `sample_index`: unbiased, E[colour · f(direction)] = ∫_region L f dω."""
        if isinstance(sample_index, bool) or not isinstance(sample_index, int | np.integer):
            raise SPMMError(f"environment_sampler: sample index {sample_index!r} is not an integer")
        directions, colours = self.sample_arrays(np.array([sample_index]))
        return [
            {"direction": d.tolist(), "color": k.tolist()}
            for d, k in zip(directions[0], colours[0], strict=True)
        ]

    def texel_of(self, direction):
        """(column, row) int64 (…) of the texels that hold directions (…, 3), as a lookup finds
        them."""
        d = np.asarray(direction, dtype=np.float64)
        if d.shape[-1:] != (3,):
            raise SPMMError(f"environment_sampler: directions of shape {d.shape}; expected (…, 3)")
        x, y, z = d[..., 0], d[..., 1], d[..., 2]
        s = np.hypot(x, z)
        if not np.isfinite(d).all() or ((s == 0) & (y == 0)).any():
            raise SPMMError("environment_sampler: a direction is not a finite, nonzero [x, y, z]")
        row = np.minimum(
            self.height - 1, np.floor(np.arctan2(s, y) / np.pi * self.height).astype(np.int64)
        )
        col = np.floor((np.arctan2(z, x) + np.pi) / (2 * np.pi) * self.width).astype(np.int64)
        return col % self.width, row

    def pdf(self, region_index, direction):
        """The density per steradian (…) of region `region_index`'s sample at directions (…, 3);
        0 outside the region."""
        if not 0 <= region_index < len(self.regions):
            raise SPMMError(
                f"environment_sampler: region index {region_index} is not from 0 to "
                f"{len(self.regions) - 1}"
            )
        col0, col1, row0, row1 = self.regions[region_index]
        c, r = self.texel_of(direction)
        inside = (c >= col0) & (c < col1) & (r >= row0) & (r < row1)
        weight = self.weights[region_index]
        if weight > 0:
            # (w_t / W_j) / Ω_t = lum_t / W_j.
            density = self.lum[r, c] / weight
        else:
            count = (col1 - col0) * (row1 - row0)
            density = 1 / (count * texel_solid_angle(self.height, self.width, r))
        return np.where(inside, density, 0.0)

    def map_pdf(self, direction):
        """The weight-proportional density (…) over the whole map at directions (…, 3):
        lum_t / Σ weights (1/(4π) for a black map)."""
        c, r = self.texel_of(direction)
        if self.map_weight > 0:
            return self.lum[r, c] / self.map_weight
        return np.full(np.shape(c), 1 / (4 * np.pi))


def environment_sampler(data, lights):
    """An EnvironmentSampler of map `data` (H, W, 3 | 4) stratified by the regions of `lights`
    (median_cut's output): sample_lights(sample_index), sample_arrays(sample_indices),
    pdf(region_index, direction), map_pdf(direction)."""
    return EnvironmentSampler(data, lights)
