import { execFileSync } from "node:child_process";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// GPU against numpy: the parallax march and the horizon term of issue 14 (shaders/parallax.glsl's
// parallax_uv and height_at, shaders/horizon_visibility.glsl's horizon_visibility), rendered
// into a float target, against spmm.core.parallax and spmm.core.horizon_visibility at the probes
// of tests/e2e/parallax_reference.py. Height fields uploaded as the product packs them (R16F,
// the numpy side reads the same halves): random smooth 32×32 and 48×20, a ramp with its drop
// across the wrap, a plateau exactly at the bound, a constant at the bound, zero. Probes at
// random views up to 85°, grazing views at 89.9° (the ray crosses tens of tiles), uv at and
// across the wrap (0, -0, 1, 1 - 2^-24, -1e-9, negative, > 1), steps 0/1/8/32 and refinements
// 0/4, steps and refinements above the loop bounds, heightMax 0, views from below and
// horizontal, the normal. Horizon probes at random lights, the normal, the horizon and below,
// sector boundaries and the seam at 2 pi (y = -0 too), on the horizon itself; softness 0 and 0.2.
// Stated bounds:
// - parallax_uv: where numpy returns uv0 itself (0 steps, heightMax 0, wo.z <= 0) the GPU does,
//   bit for bit. At robust probes (is_robust: no compare of the march within float32 rounding
//   of a tie, so both sides take the same bracket) |uv_gpu - uv_numpy| <= UV_ULPS · 2^-24 ·
//   scale per component, scale = 1 + |uv0| + |uv| + heightMax · |t| (the terms that the final
//   uv0 + z t and the divisions in t and dz round); at least ROBUST_SHARE of each field's probes
//   are robust; every output is finite.
// - height_at: |h_gpu - h_numpy| <= HEIGHT_ULPS · 2^-24 · (1 + heightMax) + the change of the
//   lookup when the position moves by 2^-22 (1 + |uv0|) (fract(uv) · size - 0.5 rounds, fused
//   or not; the blend is continuous across a flipped floor).
// - horizon_visibility: |V_gpu - V_numpy| <= VISIBILITY_ABS + slope · ANGLE_TOLERANCE, slope
//   the most V changes per radian of error in atan (1.5 / s times the sector blend's gain; 0
//   where the smoothstep is saturated on both sides, so within 1e-5 there); exactly 0 at and
//   below the horizon.
const UV_ULPS = 16;
const HEIGHT_ULPS = 16;
const ROBUST_SHARE = 0.99;
const VISIBILITY_ABS = 1e-5;
const ANGLE_TOLERANCE = 1e-5; // radians: GLSL ES 3.00 does not bound atan's error

describe("the parallax march and the horizon term on the GPU against numpy", () => {
	let browser;
	let page;
	let reference;
	beforeAll(async () => {
		reference = JSON.parse(
			execFileSync(".venv/bin/python", ["tests/e2e/parallax_reference.py", "probes", "20261221"], {
				encoding: "utf8",
				maxBuffer: 64 << 20,
			}),
		);
		browser = await launchBrowser();
		page = await openPage(browser, "/tests/e2e/parallaxProbe.html");
		await page.waitForFunction(() => window.parallaxProbeReady === true);
	});
	afterAll(() => browser?.close());

	const run = (field, inputs, mode) =>
		page.evaluate((f, i, m) => window.runParallaxProbes(f, i, m), field, inputs, mode);

	it.each([0, 1, 2, 3, 4, 5])("field %i: parallax_uv and height_at give numpy's", async (k) => {
		const field = reference.fields[k];
		const gpu = await run(field, field.inputs, "parallax");
		const n = field.inputs.length;
		let worstUv = 0;
		let worstHeight = 0;
		let fragileDiffering = 0;
		let unchanged = 0;
		let moved = 0;
		const failures = [];
		for (let i = 0; i < n; i++) {
			const [u0, v0] = field.inputs[i];
			const got = gpu.slice(i * 4, i * 4 + 3);
			const want = field.uv[i];
			expect(got.every(Number.isFinite), `probe ${i} (${field.kind[i]}): ${got}`).toBe(true);
			const slack = HEIGHT_ULPS * 2 ** -24 * (1 + field.heightMax) + field.heightSlack[i];
			const heightError = Math.abs(got[2] - field.heightAt[i]);
			worstHeight = Math.max(worstHeight, heightError / slack);
			if (heightError > slack) failures.push(`height_at, probe ${i} (${field.kind[i]}): ${heightError}`);
			if (want[0] === u0 && want[1] === v0) {
				unchanged++;
				if (got[0] !== u0 || got[1] !== v0) failures.push(`probe ${i} (${field.kind[i]}) moved: ${got}`);
				continue;
			}
			if (Math.abs(want[0] - u0) + Math.abs(want[1] - v0) > 1e-3) moved++;
			const error = Math.max(Math.abs(got[0] - want[0]), Math.abs(got[1] - want[1]));
			if (!field.robust[i]) {
				if (error > 0) fragileDiffering++;
				continue;
			}
			const units = error / (2 ** -24 * field.scale[i]);
			worstUv = Math.max(worstUv, units);
			if (units > UV_ULPS) failures.push(`probe ${i} (${field.kind[i]}): ${got} against ${want}`);
		}
		const robust = field.robust.filter(Boolean).length;
		console.log(
			`parallax, ${field.name}: ${n} probes (${robust} robust, ${unchanged} unchanged, ${moved} moved), ` +
				`largest uv error at robust probes ${worstUv.toFixed(2)} units (bound ${UV_ULPS}), ` +
				`not robust differing ${fragileDiffering}, largest height_at error ${worstHeight.toFixed(3)} of its bound`,
		);
		expect(failures.slice(0, 10)).toEqual([]);
		expect(robust).toBeGreaterThanOrEqual(ROBUST_SHARE * n);
		// Not vacuous: the march moves the uv wherever there is height and a tilted view.
		if (field.heightMax > 0) expect(moved).toBeGreaterThan(n / 2);
		else expect(unchanged).toBe(n);
		expect(page.problems).toEqual([]);
	});

	it("horizon_visibility gives numpy's", async () => {
		const ref = reference.horizon;
		const gpu = await run({ bits: [0], width: 1, height: 1 }, ref.inputs, "horizon");
		const n = ref.inputs.length;
		const byKind = {};
		let worstSaturated = 0;
		let worstRamp = 0;
		const bySoftness = {};
		const failures = [];
		for (let i = 0; i < n; i++) {
			const got = gpu[i * 4];
			const error = Math.abs(got - ref.value[i]);
			const bound = VISIBILITY_ABS + ref.slope[i] * ANGLE_TOLERANCE;
			byKind[ref.kind[i]] ??= { probes: 0, lit: 0, shadowed: 0, worst: 0 };
			const kind = byKind[ref.kind[i]];
			kind.probes++;
			if (ref.value[i] === 1) kind.lit++;
			if (ref.value[i] === 0) kind.shadowed++;
			kind.worst = Math.max(kind.worst, error);
			const softness = ref.inputs[i][11];
			bySoftness[softness] = Math.max(bySoftness[softness] ?? 0, error);
			if (ref.slope[i] === 0) worstSaturated = Math.max(worstSaturated, error);
			else worstRamp = Math.max(worstRamp, error / bound);
			if (!(error <= bound)) failures.push(`probe ${i} (${ref.kind[i]}): ${got} against ${ref.value[i]}`);
			const wi = ref.inputs[i].slice(8, 11);
			if (wi[2] <= 0 && got !== 0) failures.push(`probe ${i} (${ref.kind[i]}) below the horizon: ${got}`);
		}
		console.log(
			`horizon_visibility: ${n} probes, largest error where saturated ${worstSaturated.toExponential(2)}, ` +
				`in the smoothstep ${worstRamp.toFixed(3)} of its bound; largest by softness ${JSON.stringify(bySoftness)}; ` +
				JSON.stringify(byKind),
		);
		expect(failures.slice(0, 10)).toEqual([]);
		// Not vacuous: lit, shadowed and in-between probes, and the edge itself is probed.
		const values = ref.value;
		expect(values.filter((v) => v === 1).length).toBeGreaterThan(n / 10);
		expect(values.filter((v) => v === 0).length).toBeGreaterThan(n / 10);
		expect(values.filter((v) => v > 0.05 && v < 0.95).length).toBeGreaterThan(n / 10);
		expect(byKind["at the normal"].lit).toBe(byKind["at the normal"].probes);
		expect(page.problems).toEqual([]);
	});
});
