import { execFileSync } from "node:child_process";
import { beforeAll, describe, expect, it } from "vitest";
import { MAX_LIGHTS, mapIntegral, medianCut, texelSolidAngle } from "../../src/environment/medianCut.js";

// The median cut (Debevec 2005; issue 15) against its numpy twin spmm.core.median_cut on the
// synthetic sky of tests/unit/fixtures/environment_reference.py (the map comes from Python, so
// both sides cut the same float32 texels): the same regions exactly, directions and colours within
// 1e-5 relative. Then the properties the Python tests check, in JavaScript.
let reference;
let sky;
beforeAll(() => {
	reference = JSON.parse(
		execFileSync(".venv/bin/python", ["tests/unit/fixtures/environment_reference.py"], {
			encoding: "utf8",
			maxBuffer: 64 << 20,
			env: { ...process.env, PYTHONPATH: "tools" },
		}),
	);
	const { width, height, data } = reference.map;
	sky = { width, height, data: new Float32Array(data) };
});

/** A map of constant or per-texel radiance: f(column, row) → [r, g, b]. */
function makeMap(width, height, f) {
	const data = new Float32Array(width * height * 4);
	for (let r = 0; r < height; r++) {
		for (let c = 0; c < width; c++) {
			data.set([...f(c, r), 1], 4 * (r * width + c));
		}
	}
	return { width, height, data };
}

/** Deterministic pseudo-random radiance (an LCG; heavy-tailed like HDR maps). */
function randomMap(width, height, seed) {
	let s = seed;
	const next = () => {
		s = (Math.imul(s, 1664525) + 1013904223) >>> 0;
		return (s + 0.5) / 2 ** 32;
	};
	return makeMap(width, height, () => [0, 0, 0].map(() => (-Math.log(next())) ** 3));
}

const near = (a, b, rel) => Math.abs(a - b) <= rel * Math.max(Math.abs(a), Math.abs(b));
const norm = (v) => Math.hypot(...v);

describe("medianCut against spmm.core.median_cut", () => {
	it("cuts the same regions, with the same directions, colours and weights", () => {
		for (const [n, cut] of Object.entries(reference.cuts)) {
			const lights = medianCut(sky, Number(n));
			expect(lights.map((l) => l.region)).toEqual(cut.lights.map((l) => l.region));
			lights.forEach((light, j) => {
				const twin = cut.lights[j];
				const dd = light.direction.map((v, k) => v - twin.direction[k]);
				expect(norm(dd), `n ${n} light ${j}`).toBeLessThanOrEqual(1e-5);
				const dc = light.color.map((v, k) => v - twin.color[k]);
				expect(norm(dc), `n ${n} light ${j}`).toBeLessThanOrEqual(1e-5 * norm(twin.color));
				expect(near(light.weight, twin.weight, 1e-9), `n ${n} light ${j}`).toBe(true);
			});
		}
	});

	it("integrates the map as the twin does", () => {
		mapIntegral(sky).forEach((v, k) => {
			expect(near(v, reference.integral[k], 1e-12)).toBe(true);
		});
	});
});

describe("medianCut", () => {
	const maps = () => ({ sky, random: randomMap(37, 19, 4), wide: randomMap(200, 20, 5) });

	it.each([1, 2, 3, 7, 16, 32, 64])("with n = %i: colours sum to the integral, regions tile the map", (n) => {
		for (const [name, map] of Object.entries(maps())) {
			const lights = medianCut(map, n);
			expect(lights.length).toBe(n);
			const integral = mapIntegral(map);
			for (let k = 0; k < 3; k++) {
				const sum = lights.reduce((s, l) => s + l.color[k], 0);
				expect(near(sum, integral[k], 1e-9), `${name} channel ${k}`).toBe(true);
			}
			const cover = new Uint8Array(map.width * map.height);
			for (const { region: g } of lights) {
				for (let r = g.row0; r < g.row1; r++)
					for (let c = g.col0; c < g.col1; c++) cover[r * map.width + c]++;
			}
			expect(
				cover.every((v) => v === 1),
				name,
			).toBe(true);
			const weights = lights.map((l) => l.weight);
			expect(weights).toEqual([...weights].sort((a, b) => b - a));
		}
	});

	it("puts each direction, a unit vector, inside its region", () => {
		for (const map of Object.values(maps())) {
			for (const n of [1, 5, 16, 64]) {
				for (const { direction: d, region: g } of medianCut(map, n)) {
					expect(Math.abs(norm(d) - 1)).toBeLessThan(1e-14);
					const row = (Math.atan2(Math.hypot(d[0], d[2]), d[1]) / Math.PI) * map.height;
					const col = ((Math.atan2(d[2], d[0]) + Math.PI) / (2 * Math.PI)) * map.width;
					// The weighted centroid of texel centres: at least half a texel inside each edge.
					expect(row).toBeGreaterThanOrEqual(g.row0 + 0.5 - 1e-9);
					expect(row).toBeLessThanOrEqual(g.row1 - 0.5 + 1e-9);
					expect(col).toBeGreaterThanOrEqual(g.col0 + 0.5 - 1e-9);
					expect(col).toBeLessThanOrEqual(g.col1 - 0.5 + 1e-9);
				}
			}
		}
	});

	it("with n = 1 is the whole map with its integral", () => {
		const [light] = medianCut(sky, 1);
		expect(light.region).toEqual({ col0: 0, col1: 128, row0: 0, row1: 64 });
		light.color.forEach((v, k) => {
			expect(near(v, mapIntegral(sky)[k], 1e-12)).toBe(true);
		});
	});

	it("integrates a constant map of radiance 1 to 4π and cuts it symmetrically", () => {
		for (const [w, h] of [
			[128, 64],
			[13, 7],
			[1, 1],
			[1024, 512],
		]) {
			for (const v of mapIntegral(makeMap(w, h, () => [1, 1, 1])))
				expect(near(v, 4 * Math.PI, 1e-12)).toBe(true);
		}
		const [a, b] = medianCut(
			makeMap(128, 64, () => [1, 1, 1]),
			2,
		);
		expect(new Set([a.region.col1, b.region.col1])).toEqual(new Set([64, 128]));
		expect(near(a.weight, b.weight, 1e-12)).toBe(true);
	});

	it("has solid angles that are the cosine differences", () => {
		for (const [h, w] of [
			[64, 128],
			[3, 5],
			[512, 1024],
		]) {
			let sum = 0;
			for (let r = 0; r < h; r++) {
				const omega = texelSolidAngle(h, w, r);
				const diff = ((2 * Math.PI) / w) * (Math.cos((Math.PI * r) / h) - Math.cos((Math.PI * (r + 1)) / h));
				expect(near(omega, diff, 1e-9)).toBe(true);
				sum += omega * w;
			}
			expect(near(sum, 4 * Math.PI, 1e-13)).toBe(true);
		}
	});

	it("puts a single bright texel in the brightest light", () => {
		for (const [row, col] of [
			[3, 50],
			[16, 0],
			[31, 63],
			[0, 10],
		]) {
			const map = makeMap(64, 32, (c, r) => (c === col && r === row ? [1e4, 1e4, 1e4] : [0.5, 0.5, 0.5]));
			for (const n of [1, 4, 9, 32]) {
				const g = medianCut(map, n)[0].region;
				expect(g.row0 <= row && row < g.row1 && g.col0 <= col && col < g.col1, `${row} ${col} ${n}`).toBe(
					true,
				);
			}
		}
	});

	it("gives black lights for a black map, still tiling it", () => {
		const lights = medianCut(
			makeMap(16, 8, () => [0, 0, 0]),
			5,
		);
		expect(lights.every((l) => l.weight === 0 && l.color.every((v) => v === 0))).toBe(true);
		const area = lights.reduce((s, { region: g }) => s + (g.col1 - g.col0) * (g.row1 - g.row0), 0);
		expect(area).toBe(128);
	});

	it("refuses bad counts, small maps and bad radiance by name", () => {
		for (const n of [0, MAX_LIGHTS + 1, 2.5, "4", null, -1, Number.NaN]) {
			expect(() => medianCut(sky, n)).toThrow(/^medianCut: n is .* not an integer from 1 to 64$/);
		}
		expect(() =>
			medianCut(
				makeMap(3, 2, () => [1, 1, 1]),
				7,
			),
		).toThrow("medianCut: the map has 6 texels (3 × 2), fewer than n = 7");
		for (const bad of [-1, Number.NaN, Number.POSITIVE_INFINITY]) {
			const map = makeMap(8, 4, (c, r) => (c === 5 && r === 2 ? [1, bad, 1] : [1, 1, 1]));
			expect(() => medianCut(map, 2)).toThrow(/^medianCut: map texel \(column 5, row 2\).*finite and ≥ 0$/);
			expect(() => mapIntegral(map)).toThrow(/^mapIntegral: map texel \(column 5, row 2\)/);
		}
		expect(() => medianCut({ width: 4, height: 2, data: new Float32Array(31) }, 2)).toThrow(
			"medianCut: map.data has 31 values, expected width · height · 4 = 32 (RGBA)",
		);
		expect(() => medianCut({ width: 4, height: 2, data: new Array(32).fill(1) }, 2)).toThrow(
			"medianCut: map.data is not a Float32Array",
		);
		expect(() => medianCut({ width: 0, height: 2, data: new Float32Array(0) }, 1)).toThrow(
			"medianCut: map.width is 0, not an integer ≥ 1",
		);
	});
});
