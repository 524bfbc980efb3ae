import { execFileSync } from "node:child_process";
import { PNG } from "pngjs";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// GPU against numpy: the level and texel selection of stochastic texture filtering
// (shaders/texel_select.glsl's select_texel; Pharr et al. 2024; issue 13), the filter bilinear's
// bilinear_texels and shaders/random.glsl's spmm_random, rendered into a float target, against
// spmm.core.texel_select and spmm.core.random at the probes of tests/e2e/texel_select_reference.py:
// four pyramids (64×32 with 6 levels, 8×8 with 4, 48×20 with 3 and a lod bias, 16×16 alone);
// random footprints over magnification and minification up to beyond the coarsest level,
// anisotropic ones (major / minor up to 4096, past the maximum anisotropy of 8), uv at the
// pyramid's edges (0, -0, 1, just below 1, negative, 1e4, 3e7) and wrapping, derivatives of zero,
// tiny, ±infinity, NaN and overflowing, uv NaN and ±infinity. Both sides read the same float32
// inputs (NaN and infinities pass through the float texture as they are).
// Stated bounds:
// - select_texel: the GPU's (atlas x, atlas y, level) equal numpy's at every probe where float32
//   rounding cannot flip a floor or a compare (the reference's "robust": the level of detail
//   moved by ±1e-4, the position by ±1e-5 (1 + |p|) texels, the two axes' lengths within 1e-5,
//   axes beyond 2^22 texels), and at least ROBUST_SHARE of the probes are robust.
// - bilinear_texels: the same for the four texels (robust: the position not within 1e-5 (1 + |p|)
//   of a whole number, or computed exactly), and |w_gpu - w_numpy| <= WEIGHT_ULPS · 2⁻²⁴ · (1 +
//   size) per weight (p = fract(uv) · size - 0.5 rounds, fused or not, within 2 ulps of |p| <=
//   size; each weight is a product of two factors within that of numpy's).
// - spmm_random: bit for bit at every probe (uint arithmetic modulo 2^32, and 24-bit words times
//   2^-24 are exact), at each probe's own pixel and at pixels up to 2^24 - 1 with sample indices
//   over all of uint32.
const ROBUST_SHARE = 0.99;
const WEIGHT_ULPS = 8;

describe("texel selection on the GPU against numpy", () => {
	let browser;
	let page;
	let reference;
	beforeAll(async () => {
		reference = JSON.parse(
			execFileSync(".venv/bin/python", ["tests/e2e/texel_select_reference.py", "probes", "20261213"], {
				encoding: "utf8",
				maxBuffer: 64 << 20,
			}),
		);
		browser = await launchBrowser();
		page = await openPage(browser, "/tests/e2e/texelSelectProbe.html");
		await page.waitForFunction(() => window.texelSelectProbeReady === true);
	});
	afterAll(() => browser?.close());

	const run = (pyramid, inputs, mode) =>
		page.evaluate(
			(p, i, m) => window.runTexelSelectProbes(p, i, m),
			{ levels: pyramid.levels, lodBias: pyramid.lodBias },
			inputs,
			mode,
		);

	it.each([0, 1, 2, 3])("pyramid %i: select_texel picks numpy's texel and level", async (k) => {
		const pyramid = reference.pyramids[k];
		const ref = pyramid.select;
		const gpu = await run(pyramid, ref.inputs, "select");
		const n = ref.texel.length;
		const byKind = {};
		let mismatched = 0;
		let fragileDiffering = 0;
		for (let i = 0; i < n; i++) {
			const same = [0, 1, 2].every((c) => gpu[i * 3 + c] === ref.texel[i][c]);
			byKind[ref.kind[i]] ??= { probes: 0, robust: 0, differing: 0 };
			const kind = byKind[ref.kind[i]];
			kind.probes++;
			if (!ref.robust[i]) {
				if (!same) fragileDiffering++;
				continue;
			}
			kind.robust++;
			if (!same) {
				mismatched++;
				kind.differing++;
			}
		}
		const robust = ref.robust.filter(Boolean).length;
		console.log(
			`select_texel, ${pyramid.name}: ${n} probes (${robust} robust), robust ids differing ${mismatched}, ` +
				`not robust differing ${fragileDiffering}`,
		);
		expect(mismatched, JSON.stringify(byKind)).toBe(0);
		expect(robust).toBeGreaterThanOrEqual(ROBUST_SHARE * n);
		// Not vacuous: every case has robust probes, and the probes reach every level.
		for (const [kind, counts] of Object.entries(byKind)) {
			if (kind !== "derivatives that overflow") expect(counts.robust, kind).toBeGreaterThan(0);
		}
		const levels = new Set(ref.texel.map((t) => t[2]));
		expect(levels.size).toBe(pyramid.levels.length);
		expect(page.problems).toEqual([]);
	});

	it.each([0, 1, 2, 3])("pyramid %i: bilinear_texels gives numpy's texels and weights", async (k) => {
		const pyramid = reference.pyramids[k];
		const ref = pyramid.bilinear;
		const gpu = await run(pyramid, ref.inputs, "bilinear");
		const n = ref.texel.length;
		let mismatched = 0;
		let worst = 0;
		for (let i = 0; i < n; i++) {
			if (!ref.robust[i]) continue;
			for (let corner = 0; corner < 4; corner++) {
				const at = i * 16 + corner * 4;
				if (![0, 1, 2].every((c) => gpu[at + c] === ref.texel[i][corner][c])) mismatched++;
				worst = Math.max(worst, Math.abs(gpu[at + 3] - ref.weight[i][corner]));
			}
		}
		const robust = ref.robust.filter(Boolean).length;
		const unit = 2 ** -24 * (1 + ref.size);
		console.log(
			`bilinear_texels, ${pyramid.name}: ${n} probes (${robust} robust), texels differing ${mismatched}, ` +
				`largest |w gpu - numpy| ${worst.toExponential(2)} (${(worst / unit).toFixed(2)} units)`,
		);
		expect(mismatched).toBe(0);
		expect(robust).toBeGreaterThanOrEqual(ROBUST_SHARE * n);
		expect(worst).toBeLessThanOrEqual(WEIGHT_ULPS * unit);
		// Not vacuous: weights strictly between 0 and 1 are compared.
		expect(ref.weight.filter((w) => w.every((x) => x > 0.01)).length).toBeGreaterThan(n / 2);
		expect(page.problems).toEqual([]);
	});

	it("spmm_random agrees bit for bit", async () => {
		const ref = reference.random;
		const gpu = await run({ levels: [[0, 0, 1, 1]], lodBias: 0 }, ref.inputs, "random");
		let differing = 0;
		ref.value.forEach((want, i) => {
			if (![0, 1, 2, 3].every((c) => gpu[i * 4 + c] === want[c])) differing++;
		});
		console.log(`spmm_random: ${ref.value.length} probes, differing ${differing}`);
		expect(differing).toBe(0);
		expect(new Set(gpu).size).toBeGreaterThan(0.99 * gpu.length); // not vacuous: all distinct
		expect(page.problems).toEqual([]);
	});
});

// The filter bilinear (SPMM_FILTER 2) in the viewer's material: it compiles and renders, and up
// close the stochastic filter converges to it (its draws at magnification have the bilinear
// weights, plus a box of the pixel's footprint), while the nearest filter keeps its blocks.
// tests/e2e/scene.html: demo-weave (16 × 16 texels) at 6 × 3 repeats on a sphere of radius 122
// pixels, about 4 pixels a texel; bilinear and nearest at one sample (no jitter), stochastic the
// mean of STOCHASTIC_SAMPLES jittered samples; compared inside a disc of INTERIOR pixels around
// the centre, away from the silhouette (where one sample aliases and the mean does not).
const STOCHASTIC_SAMPLES = 16;
const SIZE = 256;
const INTERIOR = 100;

describe("the filter bilinear in SPMMMaterial", () => {
	let browser;
	beforeAll(async () => {
		browser = await launchBrowser();
	});
	afterAll(() => browser?.close());

	async function picture(filter, samples) {
		const path = `/tests/e2e/scene.html?materials=demo-weave&size=${SIZE}&samples=${samples}&filter=${filter}`;
		const page = await openPage(browser, path);
		await page.waitForFunction(() => document.body.dataset.state !== "loading", { timeout: 60_000 });
		const state = await page.evaluate(() => document.body.dataset.state);
		expect(state, await page.$eval("#error", (e) => e.textContent)).toBe("ready");
		const bytes = await page.evaluate(async () => Array.from(await window.spmmViewer.screenshot()));
		expect(page.problems).toEqual([]);
		await page.close();
		return PNG.sync.read(Buffer.from(bytes)).data;
	}

	/** Mean |a - b| over the RGB channels of the interior disc, in 8-bit levels. */
	function meanDifference(a, b) {
		let sum = 0;
		let count = 0;
		for (let y = 0; y < SIZE; y++)
			for (let x = 0; x < SIZE; x++) {
				if (Math.hypot(x + 0.5 - SIZE / 2, y + 0.5 - SIZE / 2) > INTERIOR) continue;
				for (let c = 0; c < 3; c++) sum += Math.abs(a[(y * SIZE + x) * 4 + c] - b[(y * SIZE + x) * 4 + c]);
				count += 3;
			}
		return sum / count;
	}

	it("renders, and up close the stochastic filter converges to it, the nearest filter not", async () => {
		const bilinear = await picture("bilinear", 1);
		const stochastic = await picture("stochastic", STOCHASTIC_SAMPLES);
		const nearest = await picture("nearest", 1);
		const toStochastic = meanDifference(bilinear, stochastic);
		const toNearest = meanDifference(bilinear, nearest);
		console.log(
			`bilinear, 1 spp: mean |difference| inside the sphere to stochastic (${STOCHASTIC_SAMPLES} spp) ` +
				`${toStochastic.toFixed(2)}, to nearest (1 spp) ${toNearest.toFixed(2)} (8-bit levels)`,
		);
		expect(toNearest).toBeGreaterThan(1); // not vacuous: the filters differ
		expect(toStochastic).toBeLessThan(toNearest / 2);
	});
});
