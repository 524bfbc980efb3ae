// Importance sampling of an HDR environment, stratified by the median cut's regions (issue 15;
// Debevec 2005, "A Median Cut Algorithm for Light Probe Sampling"): while the view is still,
// each accumulation sample lights the material with one fresh direction per region instead of
// the region's fixed light, so the mean over samples converges to the true environment integral.
// Pure: no WebGL, no three.js. Twin of spmm.core.environment_sampling (the same random numbers bit
// for bit; tests/unit/environmentSampler.test.js compares them).
//
// Conventions: those of medianCut.js (a map is {width, height, data: Float32Array RGBA} rows from
// the top, texel (c, r) covers θ ∈ [π r/H, π (r+1)/H] from +y and φ ∈ [2π c/W − π, 2π (c+1)/W − π],
// direction (cos φ sin θ, cos θ, sin φ sin θ); weight = luminance × solid angle).
//
// Region j's sample: a texel t drawn by the region's CDF of weights, then a point uniform in the
// texel's solid angle (uniform in φ and in cos θ). Its colour, radiance_t × W_j / lum_t (W_j the
// region's weight), is the one-sample estimator's weight: E[colour · f(direction)] = ∫_region L f dω
// for any f. A region of weight 0 draws its texels uniformly and gives black.
//
// Random numbers: sample s of region j uses (u₀, u₁, u₂) = Halton(s) in bases 5, 7 and 11, each
// moved by a Cranley–Patterson rotation hashed from j (pcg4d, Jarzynski and Olano 2020, of
// (j, 15, 0, 0)). The camera's jitter takes bases 2 and 3 of the same index (src/viewer/jitter.js),
// so pixel position and light directions together are the first five Halton dimensions: no
// correlation between them, and any prefix of the samples is spread evenly.

import { halton } from "../viewer/jitter.js";
import { luminance, texelSolidAngle, texelWeights } from "./medianCut.js";

/** The Halton bases of (texel, φ, cos θ); 2 and 3 are the camera jitter's. */
export const SAMPLE_BASES = [5, 7, 11];
/** The second word of the rotation hash's input (issue 15), apart from spmm_random's streams. */
const ROTATION_SALT = 15;

/** pcg4d (Jarzynski and Olano 2020) of four uint32 words, modulo 2^32: spmm.core.random.pcg4d. */
function pcg4d(a, b, c, d) {
	let x = (Math.imul(a, 1664525) + 1013904223) >>> 0;
	let y = (Math.imul(b, 1664525) + 1013904223) >>> 0;
	let z = (Math.imul(c, 1664525) + 1013904223) >>> 0;
	let w = (Math.imul(d, 1664525) + 1013904223) >>> 0;
	for (let round = 0; round < 2; round++) {
		x = (x + Math.imul(y, w)) >>> 0;
		y = (y + Math.imul(z, x)) >>> 0;
		z = (z + Math.imul(x, y)) >>> 0;
		w = (w + Math.imul(y, z)) >>> 0;
		if (round === 0) {
			x = (x ^ (x >>> 16)) >>> 0;
			y = (y ^ (y >>> 16)) >>> 0;
			z = (z ^ (z >>> 16)) >>> 0;
			w = (w ^ (w >>> 16)) >>> 0;
		}
	}
	return [x, y, z, w];
}

/** Region j's Cranley–Patterson rotation: three exact 24-bit fractions in [0, 1). */
export function regionRotation(j) {
	return pcg4d(j, ROTATION_SALT, 0, 0)
		.slice(0, 3)
		.map((word) => (word >>> 8) / 16777216);
}

/** The three uniform numbers in [0, 1) of sample `sampleIndex` of a region with rotation `rotation`. */
export function sampleNumbers(sampleIndex, rotation) {
	return SAMPLE_BASES.map((base, k) => {
		const u = halton(sampleIndex, base) + rotation[k];
		return u >= 1 ? u - 1 : u;
	});
}

/** The first index t with cdf[t] > x (cdf non-decreasing), or cdf.length. */
function upperBound(cdf, x) {
	let lo = 0;
	let hi = cdf.length;
	while (lo < hi) {
		const mid = (lo + hi) >>> 1;
		if (cdf[mid] > x) hi = mid;
		else lo = mid + 1;
	}
	return lo;
}

/** The first index t with cdf[t] ≥ x, or cdf.length. */
function lowerBound(cdf, x) {
	let lo = 0;
	let hi = cdf.length;
	while (lo < hi) {
		const mid = (lo + hi) >>> 1;
		if (cdf[mid] >= x) hi = mid;
		else lo = mid + 1;
	}
	return lo;
}

/** The regions of `lights`, checked to lie in the map and to tile it without overlap. */
function checkedRegions(lights, width, height) {
	const who = "environmentSampler";
	if (!Array.isArray(lights) || lights.length === 0)
		throw new Error(`${who}: lights is not a non-empty array`);
	const owner = new Int32Array(width * height).fill(-1);
	const regions = lights.map((light, j) => {
		const g = light?.region;
		const ok =
			g &&
			[g.col0, g.col1, g.row0, g.row1].every(Number.isInteger) &&
			g.col0 >= 0 &&
			g.col0 < g.col1 &&
			g.col1 <= width &&
			g.row0 >= 0 &&
			g.row0 < g.row1 &&
			g.row1 <= height;
		if (!ok) {
			throw new Error(
				`${who}: lights[${j}].region is ${JSON.stringify(g)}; expected integer col0 < col1 ≤ ${width}, row0 < row1 ≤ ${height}, from 0`,
			);
		}
		for (let r = g.row0; r < g.row1; r++) {
			for (let c = g.col0; c < g.col1; c++) {
				const k = owner[r * width + c];
				if (k >= 0)
					throw new Error(`${who}: regions of lights[${k}] and lights[${j}] overlap at texel (${c}, ${r})`);
				owner[r * width + c] = j;
			}
		}
		return { col0: g.col0, col1: g.col1, row0: g.row0, row1: g.row1 };
	});
	const hole = owner.indexOf(-1);
	if (hole >= 0) {
		throw new Error(`${who}: texel (${hole % width}, ${Math.floor(hole / width)}) is in no light's region`);
	}
	return regions;
}

/**
 * A sampler of `map` stratified by the regions of `lights` (medianCut's output). Returns
 * - sampleLights(sampleIndex) → [{direction: [x, y, z], color: [r, g, b]}], one per light, in
 *   the lights' order: unbiased, E[colour · f(direction)] = ∫_region L f dω;
 * - pdf(regionIndex, direction) → the density per steradian of region regionIndex's sample at
 *   `direction` (0 outside the region);
 * - mapPdf(direction) → the weight-proportional density over the whole map, lum_t / Σ weights
 *   (1/(4π) for a black map).
 */
export function environmentSampler(map, lights) {
	const weights = texelWeights(map, "environmentSampler");
	const { width, height, data } = map;
	const regions = checkedRegions(lights, width, height);
	const cosines = Float64Array.from({ length: height + 1 }, (_, r) => Math.cos((Math.PI * r) / height));
	let mapWeight = 0;
	const strata = regions.map((g, j) => {
		const cols = g.col1 - g.col0;
		const cdf = new Float64Array(cols * (g.row1 - g.row0));
		let sum = 0;
		for (let r = g.row0, t = 0; r < g.row1; r++) {
			for (let c = g.col0; c < g.col1; c++, t++) {
				sum += weights[r * width + c];
				cdf[t] = sum;
			}
		}
		mapWeight += sum;
		return { ...g, cols, cdf, weight: sum, rotation: regionRotation(j) };
	});

	const lum = (c, r) => {
		const i = 4 * (r * width + c);
		return luminance(data[i], data[i + 1], data[i + 2]);
	};

	/** The texel [column, row] that holds `direction`, as texture lookup finds it. */
	const texelOf = (direction, who) => {
		const [x, y, z] = direction ?? [];
		const s = Math.hypot(x, z);
		if (!(Number.isFinite(x) && Number.isFinite(y) && Number.isFinite(z)) || (s === 0 && y === 0)) {
			throw new Error(`${who}: direction ${JSON.stringify(direction)} is not a finite, nonzero [x, y, z]`);
		}
		const row = Math.min(height - 1, Math.floor((Math.atan2(s, y) / Math.PI) * height));
		const col = Math.floor(((Math.atan2(z, x) + Math.PI) / (2 * Math.PI)) * width) % width;
		return [col, row];
	};

	function sampleLights(sampleIndex) {
		if (!Number.isSafeInteger(sampleIndex) || sampleIndex < 0) {
			throw new Error(
				`environmentSampler.sampleLights: sampleIndex ${sampleIndex} is not a whole number ≥ 0`,
			);
		}
		return strata.map((g) => {
			const [u0, u1, u2] = sampleNumbers(sampleIndex, g.rotation);
			const count = g.cdf.length;
			let t;
			if (g.weight > 0) {
				t = upperBound(g.cdf, u0 * g.weight);
				// u0 · W can round up to W: the last texel of positive weight.
				if (t >= count) t = lowerBound(g.cdf, g.weight);
			} else {
				t = Math.min(count - 1, Math.floor(u0 * count));
			}
			const r = g.row0 + Math.floor(t / g.cols);
			const c = g.col0 + (t % g.cols);
			const phi = (2 * Math.PI * (c + u1)) / width - Math.PI;
			const cosTheta = cosines[r] - u2 * (cosines[r] - cosines[r + 1]);
			const sinTheta = Math.sqrt(Math.max(0, (1 - cosTheta) * (1 + cosTheta)));
			const direction = [Math.cos(phi) * sinTheta, cosTheta, Math.sin(phi) * sinTheta];
			if (!(g.weight > 0)) return { direction, color: [0, 0, 0] };
			const i = 4 * (r * width + c);
			const scale = g.weight / luminance(data[i], data[i + 1], data[i + 2]);
			return { direction, color: [data[i] * scale, data[i + 1] * scale, data[i + 2] * scale] };
		});
	}

	function pdf(regionIndex, direction) {
		const who = "environmentSampler.pdf";
		if (!Number.isInteger(regionIndex) || regionIndex < 0 || regionIndex >= strata.length) {
			throw new Error(`${who}: regionIndex ${regionIndex} is not an integer from 0 to ${strata.length - 1}`);
		}
		const g = strata[regionIndex];
		const [c, r] = texelOf(direction, who);
		if (c < g.col0 || c >= g.col1 || r < g.row0 || r >= g.row1) return 0;
		// (w_t / W_j) / Ω_t = lum_t / W_j; uniform texels (1 / count) for a black region.
		if (g.weight > 0) return lum(c, r) / g.weight;
		return 1 / (g.cdf.length * texelSolidAngle(height, width, r));
	}

	function mapPdf(direction) {
		const [c, r] = texelOf(direction, "environmentSampler.mapPdf");
		return mapWeight > 0 ? lum(c, r) / mapWeight : 1 / (4 * Math.PI);
	}

	return { sampleLights, pdf, mapPdf };
}
