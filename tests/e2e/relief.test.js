import { execFileSync } from "node:child_process";
import { writeFileSync } from "node:fs";
import { join } from "node:path";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// The relief path of the real fragment shader (issue 14): spmm.frag.glsl's main, through
// SPMMMaterial (nearest filter, SPMM_FILTER 0, one sample), marches the view ray (parallax_uv),
// shades the level-0 texel at the marched uv and multiplies the light by the horizon visibility
// there, as `spmm eval` does (spmm.core.evaluate.evaluate_spmm). A material with a known height
// field and horizon map (tests/e2e/relief_reference.py: 16 × 12 texels, bumps 0 … 3 texel widths)
// is rendered on planes that fill an RGBA32F target through known cameras: near-normal views
// (0-28 degrees), oblique (38-63), grazing at 83-87 and at 89.87-89.93 degrees from the normal in
// two azimuths (the ray crosses about 110 tiles), every case's uv across a whole number; one
// directional light each, and in one case below the horizon (every value exactly 0). Each pixel's uv, wo (material frame) and wi come from the geometry
// (relief_reference.py), and `spmm eval` evaluates them at parallaxSteps 8 and 0, shadowing on
// and off.
//
//
// Relief method "reprojection" (SPMM_PARALLAX 2) on a second material: the same model and height,
// no horizon map, relief.method reprojection (relief_reference.py pack OUT reprojection). Each
// of the pixel's three view vertices b is shaded at the texel under p_b = s − h(s) · t_b, where
// the marched surface point s appears in that measured view's images, with the residual at b
// alone, blended by the view weights (spmm.core.evaluate.reprojected_shade). Same views, steps 8
// and 0 (shadowing off: clamped), the same bound. At 8 steps a pixel is compared where, in
// addition, the view lookup is robust (so the GPU's three view vertices are numpy's). p_b moves
// with the marched s and with h(s) (up to |∇h| |t_b| times s's error): where every p_b of weight
// > 0 stays in one texel over the box of s's bound (UV_ULPS units of the scale, per axis), the
// value is spmm eval's within the bound above; elsewhere (about 6 % of the pixels at 89.9
// degrees) it lies, within ABS_BOUND + REL_BOUND · max(|low|, |high|), in [low, high], the
// interval of numpy's value over the texels the GPU may pick (relief_reference.py,
// vertex_candidates; spmm eval's value lies in it too, and equals the reference's own terms
// where there is one texel).
//
// Stated bound, per channel of each compared pixel: |gpu - numpy| <= ABS_BOUND + REL_BOUND ·
// |numpy| + slack_V · |numpy unshadowed|, slack_V being the horizon visibility's bound of
// tests/e2e/parallax.test.js (1e-5 + slope · 1e-5 rad; only with shadowing): the GPU's texel is
// numpy's, its directions are numpy's up to float32 rounding. Compared: the pixels where float32
// rounding cannot flip a compare of the march (spmm.core.parallax.is_robust) nor the texel choice
// (the marched uv more than 1e-5 texel + 24 · 2^-24 · scale · size from a texel edge); at least
// COMPARED_SHARE of every case's pixels. Both margins are those of tests/e2e/parallax.test.js
// (is_robust's 8 units, 16 for the uv) plus the geometry's G = 8 units: the input pass checks
// that the uv0 + z t the march reads (t = wo.xy / wo.z / size, z up to heightMax) are recovered
// within G · 2^-24 · (1 + |uv0| + heightMax |t|) of what main computes (relief_inputs.frag.glsl
// runs main's first lines on the same mesh and camera).
const ABS_BOUND = 1e-6;
const REL_BOUND = 1e-5;
const COMPARED_SHARE = 0.95;
const OUT = "tests/e2e/__output__";
// The relief methods (manifest relief.method), each its own material folder, and the settings
// rendered: with reprojection shadowing is off (the material has no horizon map).
const METHODS = {
	rectified: {
		folder: join(OUT, "relief"),
		settings: [
			{ parallaxSteps: 8, shadowing: true },
			{ parallaxSteps: 8, shadowing: false },
			{ parallaxSteps: 0, shadowing: true },
			{ parallaxSteps: 0, shadowing: false },
		],
		parallaxDefine: 1,
	},
	reprojection: {
		folder: join(OUT, "relief-reprojection"),
		settings: [
			{ parallaxSteps: 8, shadowing: false },
			{ parallaxSteps: 0, shadowing: false },
		],
		parallaxDefine: 2,
	},
};
const RUNS = Object.entries(METHODS).flatMap(([method, m]) => m.settings.map((s) => [method, s]));
const label = (method, { parallaxSteps, shadowing }) =>
	`${method}, steps ${parallaxSteps}, shadowing ${shadowing ? "on" : "off"}`;

function spmmEval(method, reference, { parallaxSteps, shadowing }) {
	const probes = reference.cases.flatMap((c) => c.uv.map((uv, i) => ({ uv, wi: c.light, wo: c.wo[i] })));
	const file = join(OUT, `relief-probes-${method}-${parallaxSteps}-${shadowing}.json`);
	writeFileSync(file, JSON.stringify({ probes, knobs: { parallax_steps: parallaxSteps, shadowing } }));
	const values = JSON.parse(
		execFileSync(".venv/bin/spmm", ["eval", METHODS[method].folder, file], {
			encoding: "utf8",
			maxBuffer: 1 << 28,
		}),
	).values;
	const starts = reference.cases.map((_, k) =>
		reference.cases.slice(0, k).reduce((n, c) => n + c.uv.length, 0),
	);
	return reference.cases.map((c, k) => values.slice(starts[k], starts[k] + c.uv.length));
}

/** The bound of pixel i's channel k (see the top). */
function bound(ref, unshadowed, slack, i, k) {
	return ABS_BOUND + REL_BOUND * Math.abs(ref[i][k]) + (slack ? slack[i] * Math.abs(unshadowed[i][k]) : 0);
}

describe("spmm.frag.glsl's relief path against spmm eval, in a float target", () => {
	let browser;
	let page;
	const references = {};
	const numpy = {};
	const gpu = {};
	beforeAll(async () => {
		for (const [method, { folder, settings }] of Object.entries(METHODS)) {
			execFileSync(".venv/bin/python", ["tests/e2e/relief_reference.py", "pack", folder, method]);
			references[method] = JSON.parse(
				execFileSync(".venv/bin/python", ["tests/e2e/relief_reference.py", "probes", folder], {
					encoding: "utf8",
					maxBuffer: 1 << 28,
				}),
			);
			expect(references[method].method).toBe(method);
			for (const s of settings) numpy[label(method, s)] = spmmEval(method, references[method], s);
		}
		browser = await launchBrowser();
		page = await openPage(browser, "/tests/e2e/reliefProbe.html");
		await page.waitForFunction(() => window.reliefProbeReady === true);
	});
	afterAll(() => browser?.close());

	// The meshes and cameras are the same for both materials.
	const scenes = () => references.rectified.cases.map(({ uv, wo, ...c }) => c);

	it("the geometry recovers the uv and view direction that main sees", async () => {
		const reference = references.rectified;
		const inputs = await page.evaluate((cases) => window.runReliefInputs(cases), scenes());
		const GEOMETRY_UNITS = reference.geometryUnits;
		const [columns, rows] = reference.texels;
		const hm = reference.heightMax;
		let worst = 0;
		let worstWoZ = 0;
		let worstWo = 0;
		const failures = [];
		reference.cases.forEach((c, k) => {
			for (let i = 0; i < c.uv.length; i++) {
				const [u, v] = inputs[k].uv[i];
				const [x, y, z] = inputs[k].wo[i];
				const [gx, gy, gz] = c.wo[i];
				// The march reads uv0 + z t for z in [0, heightMax], t = wo.xy / wo.z / size: what
				// the differences in uv0 and t move that by, at most.
				const t = [gx / gz / columns, gy / gz / rows];
				const moved = [0, 1].map(
					(a) => Math.abs([u, v][a] - c.uv[i][a]) + hm * Math.abs([x, y][a] / z / [columns, rows][a] - t[a]),
				);
				const scale = 1 + Math.max(...c.uv[i].map(Math.abs)) + hm * Math.max(...t.map(Math.abs));
				const units = Math.max(...moved) / (2 ** -24 * scale);
				worst = Math.max(worst, units);
				worstWoZ = Math.max(worstWoZ, Math.abs(z - gz) / (2 ** -24 * gz));
				// wo's x and y, in units of 2^-24 (|wo| = 1): the view lookup's margin assumes them
				// within WO_UNITS (relief_reference.py, view_margin).
				const woUnits = Math.max(Math.abs(x - gx), Math.abs(y - gy)) / 2 ** -24;
				worstWo = Math.max(worstWo, woUnits);
				if (!(units <= GEOMETRY_UNITS && woUnits <= reference.woUnits))
					failures.push(`${c.name}, pixel ${i}: uv ${u}, ${v}, wo ${x}, ${y}, ${z}`);
			}
		});
		console.log(
			`relief inputs: the march's uv0 + z t recovered within ${worst.toFixed(2)} units of ` +
				`2^-24 (1 + |uv0| + heightMax |t|) (bound ${GEOMETRY_UNITS}); wo.z within ${worstWoZ.toFixed(2)} units of 2^-24 wo.z; ` +
				`wo.x, wo.y within ${worstWo.toFixed(2)} units of 2^-24 (bound ${reference.woUnits})`,
		);
		expect(failures.slice(0, 10)).toEqual([]);
		expect(page.problems).toEqual([]);
	});

	it.each(RUNS.map(([method, s]) => [label(method, s), method, s]))(
		"main gives spmm eval's values within the stated bound: %s",
		async (_, method, setting) => {
			const reference = references[method];
			const { pixels, knobs, defines } = await page.evaluate(
				(url, cases, k) => window.runRelief(url, cases, k),
				`/${METHODS[method].folder}/manifest.json`,
				scenes(),
				{ filter: "nearest", ...setting },
			);
			gpu[label(method, setting)] = pixels;
			const steps = setting.parallaxSteps;
			const shadowed = steps > 0 && setting.shadowing;
			expect(knobs).toMatchObject({ filter: "nearest", parallaxSteps: steps, shadowing: shadowed });
			expect(defines).toMatchObject({
				SPMM_FILTER: 0,
				SPMM_PARALLAX: steps > 0 ? METHODS[method].parallaxDefine : 0,
				SPMM_SHADOWING: shadowed ? 1 : 0,
			});
			const refs = numpy[label(method, setting)];
			const unshadowed = numpy[label(method, { parallaxSteps: steps, shadowing: false })];
			const failures = [];
			const lines = [];
			const shares = [];
			reference.cases.forEach((c, k) => {
				const n = c.uv.length;
				const robust = c[`robust${steps}`];
				const clear = c[`clear${steps}`];
				// Reprojection at 8 steps: the value's interval over the texels the GPU may pick.
				const [low, high] = [c[`low${steps}`], c[`high${steps}`]];
				const slack = shadowed ? c.visibilitySlack : null;
				let compared = 0;
				let byInterval = 0;
				let worstRatio = 0;
				let worstRel = 0;
				for (let i = 0; i < n; i++) {
					const got = pixels[k].slice(i * 4, i * 4 + 4);
					if (!got.every(Number.isFinite)) failures.push(`${c.name}, pixel ${i}: ${got}`);
					if (got[3] !== 1) failures.push(`${c.name}, pixel ${i} not covered: alpha ${got[3]}`);
					const interval = low !== undefined && !clear[i];
					if (!(robust[i] && (clear[i] || interval))) continue;
					compared++;
					if (interval) byInterval++;
					for (let ch = 0; ch < 3; ch++) {
						let want = refs[k][i][ch];
						let error = Math.abs(got[ch] - want);
						let b = bound(refs[k], unshadowed[k], slack, i, ch);
						if (low && !interval && !(Math.abs(low[i][ch] - want) <= 1e-9 * (1 + Math.abs(want))))
							failures.push(`${c.name}, pixel ${i}: the reference's terms ${low[i][ch]}, spmm eval ${want}`);
						if (interval) {
							const [lo, hi] = [low[i][ch], high[i][ch]];
							if (!(lo - 1e-9 * (1 + Math.abs(lo)) <= want && want <= hi + 1e-9 * (1 + Math.abs(hi))))
								failures.push(`${c.name}, pixel ${i}: spmm eval ${want} outside [${lo}, ${hi}]`);
							want = Math.min(Math.max(got[ch], lo), hi); // the nearest value of the interval
							error = Math.abs(got[ch] - want);
							b = ABS_BOUND + REL_BOUND * Math.max(Math.abs(lo), Math.abs(hi));
						}
						worstRatio = Math.max(worstRatio, error / b);
						if (Math.abs(want) > 1e-3) worstRel = Math.max(worstRel, error / Math.abs(want));
						if (!(error <= b))
							failures.push(`${c.name}, pixel ${i}, channel ${ch}: ${got[ch]} against ${want}`);
					}
				}
				if (c.light[2] <= 0) {
					const lit = pixels[k].filter((x, i) => i % 4 !== 3 && x !== 0).length;
					if (lit) failures.push(`${c.name}: ${lit} channels not 0`);
				}
				const views = c.viewAngles.map((a) => a.toFixed(2)).join(" to ");
				lines.push(
					`${c.name}, views at ${views} degrees: ${compared} of ${n} compared` +
						(low ? ` (${byInterval} with the interval)` : "") +
						`, largest error / bound ${worstRatio.toFixed(3)}, ` +
						`largest relative error ${worstRel.toExponential(2)}`,
				);
				shares.push([c.name, compared / n]);
			});
			console.log(`relief, ${label(method, setting)}:\n  ${lines.join("\n  ")}`);
			for (const [name, share] of shares) expect(share, name).toBeGreaterThanOrEqual(COMPARED_SHARE);
			expect(failures.slice(0, 10)).toEqual([]);
			// Not vacuous: the material reflects light in every case with the light above the horizon.
			for (const [k, c] of reference.cases.entries()) {
				if (c.light[2] <= 0) continue;
				const lit = refs[k].filter((v) => v.some((x) => x > 1e-3)).length;
				expect(lit, c.name).toBeGreaterThan(c.uv.length / 2);
			}
			expect(page.problems).toEqual([]);
		},
	);

	it.each(Object.keys(METHODS))(
		"the march (and the shadowing) change the picture by more than the bound: %s",
		(method) => {
			const reference = references[method];
			const differing = (a, b, steps) =>
				reference.cases.map((c, k) => {
					const refA = numpy[label(method, a)][k];
					const refB = numpy[label(method, b)][k];
					let count = 0;
					for (let i = 0; i < c.uv.length; i++) {
						if (!(c[`robust${steps}`][i] && c[`clear${steps}`][i] && c.clear0[i])) continue;
						const ga = gpu[label(method, a)][k];
						const gb = gpu[label(method, b)][k];
						for (let ch = 0; ch < 3; ch++) {
							const room = bound(refA, refA, null, i, ch) + bound(refB, refB, null, i, ch);
							if (Math.abs(ga[i * 4 + ch] - gb[i * 4 + ch]) > room) {
								count++;
								break;
							}
						}
					}
					return count / c.uv.length;
				});
			const settings = METHODS[method].settings;
			for (const s of settings) expect(gpu[label(method, s)], `${label(method, s)} rendered`).toBeDefined();
			const off = (steps) => settings.find((s) => s.parallaxSteps === steps && !s.shadowing);
			const march = differing(off(8), off(0), 8);
			const shadow = method === "rectified" ? differing(settings[0], off(8), 8) : null;
			console.log(
				`${method}: pixels where steps 8 and 0 differ by more than the bound: ${march.map((x) => x.toFixed(3)).join(", ")}` +
					(shadow ? `; shadowing on and off: ${shadow.map((x) => x.toFixed(3)).join(", ")}` : ""),
			);
			// Every case moves its surface points by half a texel or more somewhere; the grazing ones by
			// hundreds of texels, so most of their pixels show another texel.
			for (const [k, c] of reference.cases.entries()) {
				if (c.light[2] <= 0) continue;
				expect(march[k], c.name).toBeGreaterThan(c.name.startsWith("grazing") ? 0.5 : 0.05);
			}
			if (shadow) expect(Math.max(...shadow)).toBeGreaterThan(0.05);
		},
	);
});
