// The median cut of an HDR environment into directional lights (Debevec 2005, "A Median Cut
// Algorithm for Light Probe Sampling"; issue 15): interactive frames light a material with these
// N lights; environmentSampler.js draws fresh directions inside the same regions while still.
// Pure: no WebGL, no three.js. Twin of spmm.core.median_cut (same splits, same results to float
// rounding; tests/unit/medianCut.test.js compares them).
//
// Conventions (issue 15):
// - A map is {width, height, data}: data a Float32Array of width·height·4 (RGBA, linear
//   radiance, alpha ignored), rows from the TOP of the image: row 0 touches the zenith (+y).
// - Texel (column c, row r) covers polar angle θ ∈ [π r/H, π (r+1)/H] from +y and azimuth
//   φ ∈ [2π c/W − π, 2π (c+1)/W − π]; a direction (θ, φ) is (cos φ sin θ, cos θ, sin φ sin θ).
//   This is three.js's equirectUv (u = atan(z, x)/(2π) + 0.5, v = asin(y)/π + 0.5, v = 1 the
//   image's top row because HDRLoader textures have flipY = true).
// - A texel's solid angle is exactly (2π/W)(cos θ_top − cos θ_bottom); the map is piecewise
//   constant per texel, and "the integral" is that function's.
// - A texel's weight, for splitting and sampling: luminance (0.2126 R + 0.7152 G + 0.0722 B) ×
//   solid angle. Colours are ≥ 0 and finite (refused otherwise); a region of weight 0 gives a
//   black light.
//
// The cut: summed-area tables of the weights (Float64Array) make each region's weight and every
// candidate cut O(1). Greedily, the region of largest weight with more than one texel is split
// along its longer side (angular extents: cols · (2π/W) · sin θ at the region's centre row
// against rows · π/H; for a 2:1 map the same as cols · sin θ against rows), at the cut that best
// halves its weight. Near-ties (within TIE × the map's weight, so float rounding that differs
// between V8 and numpy's sin cannot decide them) go to the earlier region, the cut nearest the
// middle (then the lower one), and columns; a constant map is cut symmetrically.

/** Most lights a cut gives (issue 15: the viewer's light loop has a fixed maximum). */
export const MAX_LIGHTS = 64;
/** Weights closer than this × the map's total weight count as equal (dimensionless). */
const TIE = 1e-12;
/** Angular extents closer than this, relatively, count as equal (dimensionless). */
const SIDE_TIE = 1e-9;

/** Rec. 709 luminance of linear RGB. */
export function luminance(r, g, b) {
	return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

/**
 * The solid angle (sr) of a texel of row `row` in a `width` × `height` map:
 * (2π/W)(cos θ_top − cos θ_bottom), written as (2π/W) · 2 sin θ_mid sin(Δθ/2), the same number
 * without the cancellation near the poles.
 */
export function texelSolidAngle(height, width, row) {
	return (
		((2 * Math.PI) / width) *
		2 *
		Math.sin((Math.PI * (2 * row + 1)) / (2 * height)) *
		Math.sin(Math.PI / (2 * height))
	);
}

/**
 * The weight of every texel (luminance × solid angle), row-major from the top, as a Float64Array,
 * after checking the map's shape and values; `who` prefixes the errors.
 */
export function texelWeights(map, who = "texelWeights") {
	if (map === null || typeof map !== "object") throw new Error(`${who}: map is not an object`);
	const { width, height, data } = map;
	for (const [name, v] of [
		["width", width],
		["height", height],
	]) {
		if (!Number.isSafeInteger(v) || v < 1) throw new Error(`${who}: map.${name} is ${v}, not an integer ≥ 1`);
	}
	if (!(data instanceof Float32Array)) throw new Error(`${who}: map.data is not a Float32Array`);
	if (data.length !== width * height * 4) {
		throw new Error(
			`${who}: map.data has ${data.length} values, expected width · height · 4 = ${width * height * 4} (RGBA)`,
		);
	}
	const weights = new Float64Array(width * height);
	for (let r = 0; r < height; r++) {
		const omega = texelSolidAngle(height, width, r);
		for (let c = 0; c < width; c++) {
			const i = r * width + c;
			const red = data[4 * i];
			const green = data[4 * i + 1];
			const blue = data[4 * i + 2];
			// Written so that NaN fails too.
			if (!(red >= 0 && green >= 0 && blue >= 0 && red < Infinity && green < Infinity && blue < Infinity)) {
				throw new Error(
					`${who}: map texel (column ${c}, row ${r}) is [${red}, ${green}, ${blue}]; radiance must be finite and ≥ 0`,
				);
			}
			weights[i] = luminance(red, green, blue) * omega;
		}
	}
	return weights;
}

/** The integral of the map over the sphere, [r, g, b] = Σ radiance × solid angle. */
export function mapIntegral(map) {
	texelWeights(map, "mapIntegral");
	const { width, height, data } = map;
	const sum = [0, 0, 0];
	for (let r = 0; r < height; r++) {
		const omega = texelSolidAngle(height, width, r);
		for (let i = r * width * 4; i < (r + 1) * width * 4; i += 4) {
			sum[0] += data[i] * omega;
			sum[1] += data[i + 1] * omega;
			sum[2] += data[i + 2] * omega;
		}
	}
	return sum;
}

/** Summed-area table (H + 1) × (W + 1): entry (r, c) is the weight of rows < r, columns < c. */
function summedAreaTable(weights, width, height) {
	const stride = width + 1;
	const sat = new Float64Array((height + 1) * stride);
	for (let r = 0; r < height; r++) {
		let row = 0;
		for (let c = 0; c < width; c++) {
			row += weights[r * width + c];
			sat[(r + 1) * stride + c + 1] = sat[r * stride + c + 1] + row;
		}
	}
	return sat;
}

/**
 * The cut that best halves `region`'s weight along columns (`byColumns`) or rows: the index of
 * the first column (row) of the second part.
 */
function bestCut(sat, stride, region, byColumns, tie) {
	const { col0, col1, row0, row1, weight } = region;
	const start = byColumns ? col0 : row0;
	const end = byColumns ? col1 : row1;
	const d = new Float64Array(end - start - 1);
	let least = Number.POSITIVE_INFINITY;
	for (let k = start + 1; k < end; k++) {
		const part = byColumns
			? sat[row1 * stride + k] -
				sat[row0 * stride + k] -
				sat[row1 * stride + col0] +
				sat[row0 * stride + col0]
			: sat[k * stride + col1] -
				sat[row0 * stride + col1] -
				sat[k * stride + col0] +
				sat[row0 * stride + col0];
		d[k - start - 1] = Math.abs(2 * part - weight);
		least = Math.min(least, d[k - start - 1]);
	}
	let best = -1;
	for (let k = start + 1; k < end; k++) {
		if (d[k - start - 1] > least + tie) continue;
		if (
			best < 0 ||
			Math.abs(2 * (k - start) - (end - start)) < Math.abs(2 * (best - start) - (end - start))
		) {
			best = k;
		}
	}
	return best;
}

/** Split along columns? The longer side in angle, columns on a tie; a 1-wide side cannot split. */
function splitsColumns(region, width, height) {
	const cols = region.col1 - region.col0;
	const rows = region.row1 - region.row0;
	if (rows === 1) return true;
	if (cols === 1) return false;
	const across =
		cols * ((2 * Math.PI) / width) * Math.sin((Math.PI * (region.row0 + region.row1)) / (2 * height));
	return across >= rows * (Math.PI / height) * (1 - SIDE_TIE);
}

/** Weight, colour and direction of a region, summed texel by texel (row-major, one accumulator). */
function regionLight(map, weights, region) {
	const { width, height, data } = map;
	const { col0, col1, row0, row1 } = region;
	let weight = 0;
	let sumC = 0;
	let sumR = 0;
	const color = [0, 0, 0];
	for (let r = row0; r < row1; r++) {
		const omega = texelSolidAngle(height, width, r);
		for (let c = col0; c < col1; c++) {
			const w = weights[r * width + c];
			const i = 4 * (r * width + c);
			weight += w;
			sumC += w * (c + 0.5);
			sumR += w * (r + 0.5);
			color[0] += data[i] * omega;
			color[1] += data[i + 1] * omega;
			color[2] += data[i + 2] * omega;
		}
	}
	// The weight-weighted centroid of the texel centres lies inside the region; a black region
	// takes its middle.
	const cBar = weight > 0 ? sumC / weight : (col0 + col1) / 2;
	const rBar = weight > 0 ? sumR / weight : (row0 + row1) / 2;
	const theta = (Math.PI * rBar) / height;
	const phi = (2 * Math.PI * cBar) / width - Math.PI;
	const s = Math.sin(theta);
	return {
		direction: [Math.cos(phi) * s, Math.cos(theta), Math.sin(phi) * s],
		color,
		weight,
		region: { col0, col1, row0, row1 },
	};
}

/**
 * The median cut of `map` into `n` lights (an integer 1…64), sorted by weight descending:
 * {direction: [x, y, z] (unit), color: [r, g, b] (Σ radiance × solid angle over the region, so
 * the colours sum to mapIntegral), weight (Σ luminance × solid angle), region: {col0, col1,
 * row0, row1} (texels, half-open)}.
 */
export function medianCut(map, n) {
	if (!Number.isInteger(n) || n < 1 || n > MAX_LIGHTS) {
		throw new Error(`medianCut: n is ${n}, not an integer from 1 to ${MAX_LIGHTS}`);
	}
	const weights = texelWeights(map, "medianCut");
	const { width, height } = map;
	if (width * height < n) {
		throw new Error(
			`medianCut: the map has ${width * height} texels (${width} × ${height}), fewer than n = ${n}`,
		);
	}
	const stride = width + 1;
	const sat = summedAreaTable(weights, width, height);
	const rect = (col0, col1, row0, row1) =>
		sat[row1 * stride + col1] -
		sat[row0 * stride + col1] -
		sat[row1 * stride + col0] +
		sat[row0 * stride + col0];
	const tie = TIE * sat[height * stride + width];
	const regions = [{ col0: 0, col1: width, row0: 0, row1: height, weight: rect(0, width, 0, height) }];
	while (regions.length < n) {
		let best = -1;
		for (let i = 0; i < regions.length; i++) {
			const g = regions[i];
			if (g.col1 - g.col0 === 1 && g.row1 - g.row0 === 1) continue;
			if (best < 0 || g.weight > regions[best].weight + tie) best = i;
		}
		const g = regions[best];
		const byColumns = splitsColumns(g, width, height);
		const k = bestCut(sat, stride, g, byColumns, tie);
		const [a, b] = byColumns
			? [
					{ ...g, col1: k },
					{ ...g, col0: k },
				]
			: [
					{ ...g, row1: k },
					{ ...g, row0: k },
				];
		a.weight = rect(a.col0, a.col1, a.row0, a.row1);
		b.weight = rect(b.col0, b.col1, b.row0, b.row1);
		regions[best] = a;
		regions.push(b);
	}
	const lights = regions.map((g, index) => ({ index, light: regionLight(map, weights, g) }));
	lights.sort((p, q) =>
		Math.abs(p.light.weight - q.light.weight) > tie ? q.light.weight - p.light.weight : p.index - q.index,
	);
	return lights.map((p) => p.light);
}
