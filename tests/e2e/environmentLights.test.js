import { execFileSync } from "node:child_process";
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// The environment's lights in the real fragment shader (issue 15): spmm.frag.glsl's shade_texel
// loops over SPMM_ENV_LIGHTS more directional lights (direction and colour uniforms, world
// space). Rendered on a plane into a float target (tests/e2e/environmentLightsProbe.js: nearest
// filter, 2 × 2 pixels a texel of demo-weave, so every pixel centre lies a quarter texel inside
// its texel), each pixel must be Σ colour_k · spmm eval(uv, wi_k, wo) of the numpy twin
// (spmm.core.evaluate), with wo the pixel's direction to the camera: the same sum three's own
// directional lights give. Stated bound per channel: |gpu − numpy| ≤ ABS_BOUND + REL_BOUND · Σ_k
// |colour_k · value_k| (float32 directions and lobe arithmetic against float64).
const ABS_BOUND = 1e-6;
const REL_BOUND = 1e-5;
const SIZE = 32; // environmentLightsProbe.js
const CAMERA_Z = 2;
const MATERIAL = "public/materials/demo-weave";
const OUT = "tests/e2e/__output__";

// Lights of every kind the loop meets: near the normal, oblique, grazing, below the horizon, and
// coloured (the colours an importance sample or a median-cut region carries).
const LIGHTS = [
	{ direction: [0.1, 0.2, 1], color: [0.8, 0.7, 0.6] },
	{ direction: [-0.7, 0.3, 0.5], color: [0.2, 0.5, 0.9] },
	{ direction: [0.9, -0.4, 0.05], color: [1.5, 1.2, 0.4] },
	{ direction: [0.3, 0.8, -0.2], color: [5, 5, 5] },
	{ direction: [-0.2, -0.9, 0.35], color: [0.05, 0.3, 0.02] },
];

const unit = (v) => {
	const n = Math.hypot(...v);
	return v.map((x) => x / n);
};

/** Pixel (i, j), row j from the bottom: its uv and its wo (to the camera, material frame = world). */
function pixelProbe(i, j) {
	const u = (i + 0.5) / SIZE;
	const v = (j + 0.5) / SIZE;
	return { uv: [u, v], wo: unit([-(u - 0.5), -(v - 0.5), CAMERA_Z]) };
}

/** spmm eval of every (pixel, light): values[pixel][light] = [r, g, b] for a unit light. */
function numpyValues() {
	const probes = [];
	for (let j = 0; j < SIZE; j++)
		for (let i = 0; i < SIZE; i++)
			for (const l of LIGHTS) probes.push({ ...pixelProbe(i, j), wi: unit(l.direction) });
	mkdirSync(OUT, { recursive: true });
	const file = join(OUT, "environment-lights-probes.json");
	writeFileSync(file, JSON.stringify({ probes }));
	const { values } = JSON.parse(
		execFileSync(".venv/bin/spmm", ["eval", MATERIAL, file], { encoding: "utf8", maxBuffer: 1 << 28 }),
	);
	return Array.from({ length: SIZE * SIZE }, (_, p) =>
		values.slice(p * LIGHTS.length, (p + 1) * LIGHTS.length),
	);
}

/** The largest |gpu − numpy| over its bound, of `lights` (indices into LIGHTS) summed. */
function worst(pixels, values, lights) {
	let ratio = 0;
	let lit = 0;
	for (let p = 0; p < SIZE * SIZE; p++) {
		for (let c = 0; c < 3; c++) {
			let sum = 0;
			let magnitude = 0;
			for (const k of lights) {
				const term = LIGHTS[k].color[c] * values[p][k][c];
				sum += term;
				magnitude += Math.abs(term);
			}
			if (sum > 0) lit++;
			ratio = Math.max(ratio, Math.abs(pixels[4 * p + c] - sum) / (ABS_BOUND + REL_BOUND * magnitude));
		}
	}
	return { ratio, lit };
}

describe("environment lights in spmm.frag.glsl against spmm eval, in a float target", () => {
	let browser;
	let page;
	let values;
	const url = "/materials/demo-weave/manifest.json";
	beforeAll(async () => {
		values = numpyValues();
		browser = await launchBrowser();
		page = await openPage(browser, "/tests/e2e/environmentLightsProbe.html");
		await page.waitForFunction(() => window.environmentLightsProbeReady === true);
	});
	afterAll(() => browser?.close());

	const run = (lights) => page.evaluate((u, l) => window.runEnvironmentLights(u, l), url, lights);

	it("shades each environment light as numpy does, and their sum", async () => {
		const all = LIGHTS.map((_, k) => k);
		const { pixels, defines } = await run({ environment: LIGHTS });
		expect(defines.SPMM_ENV_LIGHTS).toBe(LIGHTS.length);
		const result = worst(pixels, values, all);
		console.log(`${LIGHTS.length} environment lights: worst error ${result.ratio.toFixed(3)} of the bound`);
		expect(result.lit).toBeGreaterThan(SIZE * SIZE * 2); // the sum is not all zero
		expect(result.ratio).toBeLessThanOrEqual(1);
		for (const k of [2, 3]) {
			const one = await run({ environment: [LIGHTS[k]] });
			expect(worst(one.pixels, values, [k]).ratio).toBeLessThanOrEqual(1);
		}
		expect(page.problems).toEqual([]);
	});

	it("gives what three's directional lights give, together with them", async () => {
		const { pixels } = await run({ environment: LIGHTS.slice(0, 2), directional: LIGHTS.slice(2) });
		expect(worst(pixels, values, [0, 1, 2, 3, 4]).ratio).toBeLessThanOrEqual(1);
		const below = await run({ environment: [LIGHTS[3]] }); // below the horizon: exactly black
		expect(below.pixels.filter((_, i) => i % 4 !== 3).every((x) => x === 0)).toBe(true);
		expect(page.problems).toEqual([]);
	});
});
