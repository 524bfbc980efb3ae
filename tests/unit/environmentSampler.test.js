import { execFileSync } from "node:child_process";
import { beforeAll, describe, expect, it } from "vitest";
import {
	environmentSampler,
	regionRotation,
	SAMPLE_BASES,
	sampleNumbers,
} from "../../src/environment/environmentSampler.js";
import { luminance, medianCut, texelSolidAngle } from "../../src/environment/medianCut.js";

// Importance sampling stratified by the median cut (issue 15) against its numpy twin
// spmm.core.environment_sampling on the synthetic sky of tests/unit/fixtures/environment_reference.py:
// the same random numbers bit for bit, so the same samples to float rounding, and the same
// densities. Then the properties the Python tests check: the densities integrate to 1, the mean
// of the samples converges to the exact integral, samples lie in their regions, texels are drawn
// with their CDF's frequencies.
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

const norm = (v) => Math.hypot(...v);
const near = (a, b, rel) => Math.abs(a - b) <= rel * Math.max(Math.abs(a), Math.abs(b));

/** The unit direction of (θ, φ). */
const direction = (theta, phi) => [
	Math.cos(phi) * Math.sin(theta),
	Math.cos(theta),
	Math.sin(phi) * Math.sin(theta),
];

/** The direction of texel (c, r)'s centre in a width × height map. */
const centre = (c, r, width, height) =>
	direction((Math.PI * (r + 0.5)) / height, (2 * Math.PI * (c + 0.5)) / width - Math.PI);

/** (continuous column, row) of a direction. */
const mapCoordinates = ([x, y, z], width, height) => [
	((Math.atan2(z, x) + Math.PI) / (2 * Math.PI)) * width,
	(Math.atan2(Math.hypot(x, z), y) / Math.PI) * height,
];

/** Deterministic pseudo-random radiance (an LCG). */
function randomMap(width, height, seed) {
	let s = seed;
	const next = () => {
		s = (Math.imul(s, 1664525) + 1013904223) >>> 0;
		return (s + 0.5) / 2 ** 32;
	};
	const data = new Float32Array(width * height * 4);
	for (let i = 0; i < data.length; i++) data[i] = i % 4 === 3 ? 1 : (-Math.log(next())) ** 2;
	return { width, height, data };
}

/** The 0.999 quantile of chi-square with k degrees of freedom (Wilson–Hilferty, z = 3.090). */
const chiSquare999 = (k) => k * (1 - 2 / (9 * k) + 3.09 * Math.sqrt(2 / (9 * k))) ** 3;

/** ∫ L max(0, y) dω exactly, for a map of even height (the equator is a row boundary). */
function exactUpperCosine(map) {
	const { width, height, data } = map;
	const out = [0, 0, 0];
	for (let r = 0; r < height / 2; r++) {
		const s0 = Math.sin((Math.PI * r) / height);
		const s1 = Math.sin((Math.PI * (r + 1)) / height);
		const y = (((2 * Math.PI) / width) * (s1 * s1 - s0 * s0)) / 2;
		for (let c = 0; c < width; c++) for (let k = 0; k < 3; k++) out[k] += data[4 * (r * width + c) + k] * y;
	}
	return out;
}

describe("environmentSampler against spmm.core.environment_sampling", () => {
	it("rotates by the same 24-bit fractions", () => {
		reference.rotations.forEach((rotation, j) => {
			expect(regionRotation(j)).toEqual(rotation);
		});
	});

	it("draws the same samples and has the same densities", () => {
		for (const [n, cut] of Object.entries(reference.cuts)) {
			const sampler = environmentSampler(sky, medianCut(sky, Number(n)));
			for (const [index, samples] of Object.entries(cut.samples)) {
				const got = sampler.sampleLights(Number(index));
				expect(got.length).toBe(Number(n));
				got.forEach((s, j) => {
					const twin = samples[j];
					const dd = s.direction.map((v, k) => v - twin.direction[k]);
					expect(norm(dd), `n ${n} sample ${index} light ${j}`).toBeLessThanOrEqual(1e-9);
					const dc = s.color.map((v, k) => v - twin.color[k]);
					expect(norm(dc), `n ${n} sample ${index} light ${j}`).toBeLessThanOrEqual(1e-9 * norm(twin.color));
				});
			}
			reference.probes.forEach((p, q) => {
				for (let j = 0; j < Number(n); j++) {
					expect(near(sampler.pdf(j, p), cut.pdf[j][q], 1e-12), `n ${n} region ${j} probe ${q}`).toBe(true);
				}
				expect(near(sampler.mapPdf(p), cut.mapPdf[q], 1e-12)).toBe(true);
			});
		}
	});
});

describe("environmentSampler", () => {
	it("has region densities and a map density that integrate to 1 over the texels", () => {
		const lights = medianCut(sky, 16);
		const sampler = environmentSampler(sky, lights);
		const sums = new Float64Array(lights.length);
		let map = 0;
		let mixture = 0;
		const total = lights.reduce((s, l) => s + l.weight, 0);
		for (let r = 0; r < sky.height; r++) {
			const omega = texelSolidAngle(sky.height, sky.width, r);
			for (let c = 0; c < sky.width; c++) {
				const d = centre(c, r, sky.width, sky.height);
				let mixed = 0;
				lights.forEach((l, j) => {
					const p = sampler.pdf(j, d);
					sums[j] += p * omega;
					mixed += (l.weight * p) / total;
				});
				map += sampler.mapPdf(d) * omega;
				mixture += Math.abs(mixed - sampler.mapPdf(d)) * omega;
			}
		}
		for (const s of sums) expect(s).toBeCloseTo(1, 12);
		expect(map).toBeCloseTo(1, 12);
		expect(mixture).toBeLessThan(1e-12); // the map's density mixes the regions' by weight
	});

	it("converges to the exact ∫ L max(0, y) dω and to each region's colour", () => {
		const lights = medianCut(sky, 16);
		const sampler = environmentSampler(sky, lights);
		const exact = exactUpperCosine(sky);
		const sum = [0, 0, 0];
		const colours = lights.map(() => [0, 0, 0]);
		const samples = 4096;
		for (let i = 1; i <= samples; i++) {
			sampler.sampleLights(i).forEach((s, j) => {
				const f = Math.max(0, s.direction[1]);
				for (let k = 0; k < 3; k++) {
					sum[k] += (s.color[k] * f) / samples;
					colours[j][k] += s.color[k] / samples;
				}
			});
		}
		sum.forEach((v, k) => {
			expect(near(v, exact[k], 1e-3), `channel ${k}: ${v} against ${exact[k]}`).toBe(true);
		});
		colours.forEach((c, j) => {
			const dc = c.map((v, k) => v - lights[j].color[k]);
			expect(norm(dc), `region ${j}`).toBeLessThan(1e-2 * norm(lights[j].color));
		});
	});

	it("draws unit directions inside their regions, with positive density", () => {
		const lights = medianCut(sky, 32);
		const sampler = environmentSampler(sky, lights);
		const bad = [];
		for (let i = 0; i < 500; i++) {
			sampler.sampleLights(i).forEach((s, j) => {
				const g = lights[j].region;
				const [col, row] = mapCoordinates(s.direction, sky.width, sky.height);
				const ok =
					Math.abs(norm(s.direction) - 1) < 1e-14 &&
					row >= g.row0 - 1e-9 &&
					row <= g.row1 + 1e-9 &&
					col >= g.col0 - 1e-9 &&
					col <= g.col1 + 1e-9 &&
					sampler.pdf(j, s.direction) > 0 &&
					s.color.every((v) => v >= 0);
				if (!ok) bad.push({ i, j, s });
			});
		}
		expect(bad).toEqual([]);
	});

	it("draws texels with their CDF's frequencies (chi-square), colour × pdf = radiance", () => {
		const map = randomMap(16, 8, 2);
		const lights = medianCut(map, 4);
		const sampler = environmentSampler(map, lights);
		const samples = 40000;
		const counts = new Float64Array(16 * 8);
		let worst = 0; // the largest relative error of colour × pdf against the radiance
		for (let i = 0; i < samples; i++) {
			sampler.sampleLights(i).forEach((s, j) => {
				const [col, row] = mapCoordinates(s.direction, 16, 8).map(Math.floor);
				counts[row * 16 + col]++;
				const t = 4 * (row * 16 + col);
				const p = sampler.pdf(j, s.direction);
				for (let k = 0; k < 3; k++) worst = Math.max(worst, Math.abs((s.color[k] * p) / map.data[t + k] - 1));
			});
		}
		expect(worst).toBeLessThan(1e-12);
		for (const { region: g, weight } of lights) {
			let statistic = 0;
			for (let r = g.row0; r < g.row1; r++) {
				for (let c = g.col0; c < g.col1; c++) {
					const t = 4 * (r * 16 + c);
					const w = luminance(map.data[t], map.data[t + 1], map.data[t + 2]) * texelSolidAngle(8, 16, r);
					const expected = (samples * w) / weight;
					statistic += (counts[r * 16 + c] - expected) ** 2 / expected;
				}
			}
			const cells = (g.col1 - g.col0) * (g.row1 - g.row0);
			expect(statistic).toBeLessThan(chiSquare999(cells - 1));
		}
	});

	it("gives black for a black region and draws its texels uniformly", () => {
		const data = new Float32Array(16 * 8 * 4);
		for (let r = 0; r < 8; r++) data.fill(1, 4 * (r * 16 + 8), 4 * (r * 16 + 16));
		const map = { width: 16, height: 8, data };
		const lights = [
			{ region: { col0: 0, col1: 8, row0: 0, row1: 8 } },
			{ region: { col0: 8, col1: 16, row0: 0, row1: 8 } },
		];
		const sampler = environmentSampler(map, lights);
		let sum = 0;
		for (let r = 0; r < 8; r++) {
			for (let c = 0; c < 16; c++) sum += sampler.pdf(0, centre(c, r, 16, 8)) * texelSolidAngle(8, 16, r);
		}
		expect(sum).toBeCloseTo(1, 12);
		for (let i = 0; i < 200; i++) {
			const [black] = sampler.sampleLights(i);
			expect(black.color).toEqual([0, 0, 0]);
			expect(sampler.pdf(0, black.direction)).toBeGreaterThan(0);
		}
		const none = environmentSampler({ width: 4, height: 2, data: new Float32Array(32) }, [
			{ region: { col0: 0, col1: 4, row0: 0, row1: 2 } },
		]);
		expect(none.mapPdf([0, 1, 0])).toBeCloseTo(1 / (4 * Math.PI), 15);
	});

	it("uses rotated Halton points in bases 5, 7 and 11, never the camera's 2 and 3", () => {
		expect(SAMPLE_BASES).toEqual([5, 7, 11]);
		for (let j = 0; j < 8; j++) {
			const rotation = regionRotation(j);
			expect(sampleNumbers(0, rotation)).toEqual(rotation);
			for (const u of rotation) expect(Number.isInteger(u * 2 ** 24) && u >= 0 && u < 1).toBe(true);
			for (let i = 0; i < 1000; i++)
				for (const u of sampleNumbers(i, rotation)) expect(u >= 0 && u < 1).toBe(true);
		}
		expect(new Set(Array.from({ length: 64 }, (_, j) => regionRotation(j).join())).size).toBe(64);
		const sampler = environmentSampler(sky, medianCut(sky, 8));
		expect(sampler.sampleLights(17)).toEqual(sampler.sampleLights(17));
		expect(sampler.sampleLights(17)).not.toEqual(sampler.sampleLights(18));
	});

	it("refuses bad lights and arguments by name", () => {
		const map = randomMap(8, 4, 1);
		const lights = medianCut(map, 3);
		expect(() =>
			environmentSampler(map, [...lights, { region: { col0: 0, col1: 1, row0: 0, row1: 1 } }]),
		).toThrow(/^environmentSampler: regions of lights\[\d\] and lights\[3\] overlap at texel \(0, 0\)$/);
		expect(() => environmentSampler(map, lights.slice(0, 2))).toThrow(
			/^environmentSampler: texel \(\d, \d\) is in no light's region$/,
		);
		for (const region of [{ col0: 0, col1: 9, row0: 0, row1: 4 }, { col0: 2, col1: 2 }, undefined]) {
			expect(() => environmentSampler(map, [{ region }])).toThrow(
				/^environmentSampler: lights\[0\]\.region is/,
			);
		}
		expect(() => environmentSampler(map, [])).toThrow("environmentSampler: lights is not a non-empty array");
		const sampler = environmentSampler(map, lights);
		for (const bad of [-1, 1.5, "2", Number.NaN]) {
			expect(() => sampler.sampleLights(bad)).toThrow(/^environmentSampler\.sampleLights: sampleIndex/);
		}
		expect(() => sampler.pdf(3, [0, 1, 0])).toThrow(
			"environmentSampler.pdf: regionIndex 3 is not an integer from 0 to 2",
		);
		expect(() => sampler.mapPdf([0, 0, 0])).toThrow(
			/^environmentSampler\.mapPdf: direction \[0,0,0\] is not a finite/,
		);
		expect(() => sampler.pdf(0, [Number.NaN, 0, 1])).toThrow(/not a finite, nonzero/);
	});

	it("builds for a 1024 × 512 map quickly (printed, not asserted)", () => {
		const width = 1024;
		const height = 512;
		const data = new Float32Array(width * height * 4);
		for (let r = 0; r < height; r++) {
			for (let c = 0; c < width; c++) {
				const d = centre(c, r, width, height);
				const sun = d[0] * 0.6 + d[1] * 0.7 + d[2] * 0.39 > 0.9995;
				const up = Math.max(0, d[1]);
				data.set(
					sun ? [5e4, 4e4, 3e4, 1] : [0.3 + 0.4 * up, 0.5 + 0.6 * up, 0.9 + up, 1],
					4 * (r * width + c),
				);
			}
		}
		const map = { width, height, data };
		const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
		for (const n of [16, 32]) {
			const cut = [];
			const build = [];
			for (let k = 0; k < 5; k++) {
				let t = performance.now();
				const lights = medianCut(map, n);
				cut.push(performance.now() - t);
				t = performance.now();
				environmentSampler(map, lights);
				build.push(performance.now() - t);
			}
			console.log(
				`1024 × 512, n = ${n}: medianCut ${median(cut).toFixed(1)} ms, environmentSampler ${median(build).toFixed(1)} ms (median of 5)`,
			);
		}
	});
});
