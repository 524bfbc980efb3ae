import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// Progressive refinement in the app (docs/rendering.md, issue 13): the accumulation counts up to
// its samples and stops; a camera, light, material, knob or size change restarts it; the mean it
// converges to is the one renderSamples(N) gives at once, float for float; the governor lowers
// the render scale while interacting and returns to 1 after; the drawing buffer follows the
// device pixel ratio and the canvas's box. A small canvas and few samples keep it quick on
// SwiftShader.
const SAMPLES = 5;
const PATH = `/?width=96&height=72&panel=0&samples=${SAMPLES}`;

/** Records the render events' sample counts from now on (window.renders). */
const record = (page) =>
	page.evaluate(() => {
		window.renders = [];
		window.spmmViewer.addEventListener("render", ({ detail }) => window.renders.push(detail));
	});

const converged = (page) =>
	page.waitForFunction(
		() => {
			const s = window.spmmViewer.getStats();
			return s.mode === "converged" && s.samples === s.targetSamples;
		},
		{ timeout: 60_000, polling: 50 },
	);

/** The render events of one change: cleared, the change made, the accumulation converged again. */
async function rendersAfter(page, change) {
	await converged(page);
	await page.evaluate(() => {
		window.renders.length = 0;
	});
	await page.evaluate(change);
	await converged(page);
	await new Promise((resolve) => setTimeout(resolve, 300)); // frames after convergence would show here
	return page.evaluate(() => window.renders.map((r) => r.samples));
}

const counting = Array.from({ length: SAMPLES }, (_, i) => i + 1);

describe("accumulation, the frame governor and the pixel ratio", () => {
	let browser;
	let page;
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openPage(browser, PATH);
		await record(page);
		await page.waitForFunction(() => document.body.dataset.state !== "loading", { timeout: 90_000 });
	});
	afterAll(() => browser?.close());

	it("counts up to its samples, one a frame, then renders no more", async () => {
		expect(await page.evaluate(() => document.body.dataset.state)).toBe("ready");
		await converged(page);
		const stats = await page.evaluate(() => window.spmmViewer.getStats());
		expect(stats).toMatchObject({
			samples: SAMPLES,
			targetSamples: SAMPLES,
			mode: "converged",
			renderScale: 1,
			pixelRatio: 1,
			accumulation: "float",
		});
		const before = await page.evaluate(() => window.renders.length);
		await new Promise((resolve) => setTimeout(resolve, 600));
		expect(await page.evaluate(() => window.renders.length)).toBe(before);
		expect(await rendersAfter(page, () => window.spmmViewer.requestRender())).toEqual(counting);
		expect(page.problems).toEqual([]);
	});

	it.each([
		["camera", () => window.spmmViewer.setCamera({ position: [0.26, 0.19, 0.31] })],
		[
			"light",
			() => {
				const viewer = window.spmmViewer;
				viewer.setLights([{ ...viewer.lights[0], intensity: viewer.lights[0].intensity * 0.9 }]);
			},
		],
		["material edit", () => window.spmmViewer.editMaterial("denim", { roughnessScale: 1.2 })],
		["material assignment", () => window.spmmViewer.assignMaterial("shoe", "toe-cap", "denim")],
		["filter knob", () => window.spmmViewer.setMaterialKnobs("denim", { filter: "nearest" })],
		["knob", () => window.spmmViewer.setKnobs({ maxLobes: 2 })],
		["size", () => window.spmmViewer.setSize(100, 72)],
	])("starts again from sample 1 after a %s change", async (_, change) => {
		expect(await rendersAfter(page, change)).toEqual(counting);
	});

	it("goes on from the mean so far when the samples grow, and starts again when they shrink", async () => {
		expect(await rendersAfter(page, () => window.spmmViewer.setSamples(7))).toEqual([6, 7]);
		expect(await rendersAfter(page, () => window.spmmViewer.setSamples(3))).toEqual([1, 2, 3]);
		await expect(page.evaluate(() => window.spmmViewer.setSamples(0))).rejects.toThrow("setSamples");
		await page.evaluate((n) => window.spmmViewer.setSamples(n), SAMPLES);
		await converged(page);
	});

	it("converges to the mean renderSamples(N) gives at once, float for float, unlike one sample", async () => {
		const result = await page.evaluate(async (n) => {
			const viewer = window.spmmViewer;
			// The demo's contact shadow has fractional alpha of its own (issue 15): off here, where
			// the coverage tells jittered edges.
			const shadow = viewer.getScene().shadow;
			viewer.setShadow({ intensity: 0 });
			viewer.requestRender();
			// The restart renders on the next animation frame: wait for it before asking for "converged".
			await new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
			await new Promise((resolve) => {
				const check = () => (viewer.getStats().mode === "converged" ? resolve() : setTimeout(check, 20));
				check();
			});
			const framed = viewer.readMean();
			viewer.renderSamples(n);
			const direct = viewer.readMean();
			viewer.renderSamples(1);
			const one = viewer.readMean();
			let differ = 0;
			let edges = 0;
			for (let i = 0; i < framed.data.length; i++) if (framed.data[i] !== direct.data[i]) differ++;
			// Jitter antialiases: the coverage (alpha) of edge pixels is fractional only with samples.
			for (let i = 3; i < direct.data.length; i += 4) if (direct.data[i] > 0 && direct.data[i] < 1) edges++;
			const oneEdges = one.data.filter((v, i) => i % 4 === 3 && v > 0 && v < 1).length;
			viewer.setShadow(shadow);
			return {
				counts: [framed.count, direct.count],
				size: [direct.width, direct.height],
				differ,
				edges,
				oneEdges,
			};
		}, SAMPLES);
		expect(result.counts).toEqual([SAMPLES, SAMPLES]);
		expect(result.differ).toBe(0);
		expect(result.edges).toBeGreaterThan(20);
		expect(result.oneEdges).toBe(0);
		await page.evaluate(() => window.spmmViewer.requestRender());
		await converged(page);
	});

	it("lowers the render scale while interacting over budget, then returns to 1 and refines", async () => {
		const stats = await page.evaluate(async () => {
			const viewer = window.spmmViewer;
			const frame = () =>
				new Promise((resolve) => viewer.addEventListener("render", resolve, { once: true }));
			viewer.setFrameBudget(1); // no frame meets 1 ms on SwiftShader
			viewer.setInteracting(true);
			const seen = [];
			for (let i = 0; i < 3; i++) {
				const next = frame();
				viewer.setCamera({ position: [0.25 + 0.002 * i, 0.18, 0.32] });
				await next;
				seen.push(viewer.getStats());
			}
			const width = viewer.accumulator.width;
			viewer.setInteracting(false);
			await frame();
			const after = viewer.getStats();
			viewer.setFrameBudget(33);
			return { seen, width, after };
		});
		expect(stats.seen.map((s) => s.mode)).toEqual(["interactive", "interactive", "interactive"]);
		expect(stats.seen[0].renderScale).toBe(1);
		expect(stats.seen[1].renderScale).toBe(0.25); // over 1 ms at any scale
		expect(stats.width).toBe(Math.round(100 * 0.25)); // the canvas is 100 wide since the size case
		expect(stats.seen[1].interactionQuality).toBe("fast"); // over it at 0.25: the cheaper preset next
		expect(stats.seen.every((s) => s.samples === 1)).toBe(true);
		expect(stats.after).toMatchObject({ renderScale: 1, interactionQuality: "full", samples: 1 });
		expect(stats.after.mode).not.toBe("interactive");
		await converged(page);
		// The fast preset while interacting did not change the scene.
		expect(await page.evaluate(() => window.spmmViewer.getScene().quality)).toBe("full");
		expect(page.problems).toEqual([]);
	});

	it("draws at twice the CSS size at device pixel ratio 2, follows the canvas's box, screenshots at 1, caps the ratio at 3", async () => {
		const hi = await openPage(browser, `/?panel=0&samples=1`, {
			width: 120,
			height: 90,
			deviceScaleFactor: 2,
		});
		await hi.waitForFunction(() => document.body.dataset.state === "ready", { timeout: 90_000 });
		const sizes = () =>
			hi.evaluate(() => {
				const viewer = window.spmmViewer;
				return {
					css: [viewer.width, viewer.height],
					buffer: [viewer.canvas.width, viewer.canvas.height],
					pixelRatio: viewer.getStats().pixelRatio,
				};
			});
		expect(await sizes()).toEqual({ css: [120, 90], buffer: [240, 180], pixelRatio: 2 });
		const shot = await hi.evaluate(async () => {
			const png = await window.spmmViewer.screenshot({ samples: 1 });
			const bitmap = await createImageBitmap(new Blob([png], { type: "image/png" }));
			return [bitmap.width, bitmap.height];
		});
		expect(shot).toEqual([120, 90]);
		expect(await sizes()).toMatchObject({ buffer: [240, 180] }); // restored after the screenshot
		await hi.setViewport({ width: 150, height: 100, deviceScaleFactor: 2 }); // the window resizes
		await hi.waitForFunction(() => window.spmmViewer.width === 150, { timeout: 10_000 });
		expect(await sizes()).toEqual({ css: [150, 100], buffer: [300, 200], pixelRatio: 2 });
		await hi.evaluate(() => {
			document.getElementById("viewer").style.width = "64px"; // the box alone
		});
		await hi.waitForFunction(() => window.spmmViewer.width === 64, { timeout: 10_000 });
		expect(await sizes()).toEqual({ css: [64, 100], buffer: [128, 200], pixelRatio: 2 });
		expect(hi.problems).toEqual([]);
		await hi.close();
		// A screen denser than 3 is drawn at 3 (src/viewer/followCanvas.js, MAX_DEVICE_PIXEL_RATIO).
		const dense = await openPage(browser, `/?panel=0&samples=1`, {
			width: 120,
			height: 90,
			deviceScaleFactor: 4,
		});
		await dense.waitForFunction(() => document.body.dataset.state === "ready", { timeout: 90_000 });
		expect(
			await dense.evaluate(() => {
				const viewer = window.spmmViewer;
				return {
					buffer: [viewer.canvas.width, viewer.canvas.height],
					pixelRatio: viewer.getStats().pixelRatio,
				};
			}),
		).toEqual({ buffer: [360, 270], pixelRatio: 3 });
		expect(dense.problems).toEqual([]);
		await dense.close();
	});
});
