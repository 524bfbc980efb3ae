import { afterAll, beforeAll, describe, expect, inject, it } from "vitest";
import { launchBrowser } from "./browser.js";

// Streaming tiers (issue 16; src/material/firstTier.js): the demo's materials show every lobe
// as soon as their small first tier is in, and upgrade in place when the residuals (5.7 of the
// demo's 5.8 MB) arrive. The residual and LPCA downloads are held back by request interception,
// so the first tier is seen alone: its picture is exactly the preset `lobes` of the whole
// materials, no frame shows a glTF placeholder colour, and the upgraded picture is the one a
// scene loaded in one tier converges to.

const DEFERRED = /\/(residual|lpca)\.ktx2$/;

/** Renders again in the page until converged; returns the mean (linear RGBA floats). */
const convergedMean = () =>
	new Promise((resolve) => {
		const viewer = window.spmmViewer;
		const onRender = () => {
			if (viewer.getStats().mode !== "converged") return;
			viewer.removeEventListener("render", onRender);
			resolve(Array.from(viewer.readMean().data));
		};
		viewer.addEventListener("render", onRender);
		viewer.requestRender(); // the accumulation starts again: its mean is deterministic
	});

function maxDifference(a, b) {
	expect(a.length).toBe(160 * 120 * 4);
	expect(b.length).toBe(a.length);
	let worst = 0;
	for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]));
	return worst;
}

describe("streaming the demo's materials in two tiers", () => {
	let browser;
	let page;
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await browser.newPage();
		await page.goto(new URL("/tests/e2e/streamingProbe.html", inject("baseUrl")).href);
		await page.waitForFunction(() => window.spmmViewer, { timeout: 60_000 });
	}, 180_000);
	afterAll(() => browser?.close());

	it("shows the first tier alone, then upgrades in place to the full picture", async () => {
		const scene = await page.evaluate(() => window.demoScene);
		const held = [];
		const requested = [];
		let holding = true;
		await page.setRequestInterception(true); // (this also turns the page's cache off)
		page.on("request", (request) => {
			const path = new URL(request.url()).pathname;
			requested.push(path);
			if (holding && DEFERRED.test(path)) held.push(request);
			else request.continue();
		});

		// The load starts; the page records what every frame shows on the assigned slots.
		await page.evaluate((document) => {
			const viewer = window.spmmViewer;
			const assigned = new Set(document.assignments.map((a) => a.slot));
			window.streamLog = { frames: [], events: [], progress: [], bytesBefore: viewer.getStats().bytesLoaded };
			viewer.addEventListener("render", () => {
				const model = viewer.models.get("shoe");
				if (!model) return;
				const shown = [...model.slots]
					.filter(([slot]) => assigned.has(slot))
					.flatMap(([, meshes]) =>
						meshes.map((m) =>
							m.material.isSPMMMaterial ? `spmm-${m.material.asset.tier}` : m.material.name,
						),
					);
				window.streamLog.frames.push([...new Set(shown)].sort().join(","));
			});
			for (const type of ["preview", "upgrade", "loaded"])
				viewer.addEventListener(type, () => window.streamLog.events.push(type));
			viewer.addEventListener("progress", ({ detail }) =>
				window.streamLog.progress.push(detail.totalProgress),
			);
			window.streamLoad = viewer
				.loadScene(document, { baseUrl: new URL("/scenes/demo.json", location.href).href })
				.then(
					() => "loaded",
					(error) => error.message,
				);
		}, scene);

		// Every material's first tier is in: the picture converges without any residual.
		await page.waitForFunction(() => window.streamLog.events.includes("preview"), { timeout: 120_000 });
		const firstMean = await page.evaluate(convergedMean);
		const atPreview = await page.evaluate(() => ({
			progress: window.streamLog.progress.at(-1),
			frames: [...window.streamLog.frames],
			events: [...window.streamLog.events],
			knobs: window.spmmViewer.effectiveKnobs("denim"),
			bytes: window.spmmViewer.getStats().bytesLoaded,
		}));
		expect(atPreview.events).toEqual(["preview"]);
		expect(atPreview.frames.at(-1)).toBe("spmm-first");
		expect(atPreview.knobs).toMatchObject({ residual: "none", lpcaComponents: 0 });
		expect(atPreview.progress).toBeGreaterThan(0);
		expect(atPreview.progress).toBeLessThan(1);
		// The residuals were asked for only after every first tier was in, and are held.
		expect(held.length).toBe(10); // the five materials' residual.ktx2 and lpca.ktx2

		// Released: every material upgrades in place; the load resolves.
		holding = false;
		for (const request of held.splice(0)) request.continue();
		expect(await page.evaluate(() => window.streamLoad)).toBe("loaded");
		const fullMean = await page.evaluate(convergedMean);
		const log = await page.evaluate(() => window.streamLog);
		expect(log.events.filter((e) => e === "upgrade")).toHaveLength(5);
		// The first frame needed under 15 % of the bytes (the aim; the model is refetched too).
		const bytes = await page.evaluate(() => window.spmmViewer.getStats().bytesLoaded);
		expect((atPreview.bytes - log.bytesBefore) / (bytes - log.bytesBefore)).toBeLessThan(0.15);
		expect(log.events.at(-1)).toBe("loaded");
		expect(log.frames.at(-1)).toBe("spmm-full");
		// No frame ever showed the glTF's own colours: grey, the first tier, or the whole material.
		// (A frame may show some materials upgraded and others not yet: they upgrade one by one.)
		const allowed = new Set(["loading", "spmm-first", "spmm-full"]);
		expect(log.frames.every((f) => f.split(",").every((shown) => allowed.has(shown)))).toBe(true);
		for (let i = 1; i < log.progress.length; i++)
			expect(log.progress[i]).toBeGreaterThanOrEqual(log.progress[i - 1]);
		expect(log.progress.at(-1)).toBe(1);
		expect(requested.filter((p) => p.endsWith("/directions.json"))).toHaveLength(1);

		// The first tier's picture is the whole materials' preset `lobes`, and the upgraded picture
		// is the preset full's: the same pixels (the same shaders on the same texels).
		await page.evaluate(() => window.spmmViewer.setQuality("lobes"));
		const lobes = await page.evaluate(convergedMean);
		expect(maxDifference(firstMean, lobes)).toBeLessThan(1e-6);
		await page.evaluate(() => window.spmmViewer.setQuality("full"));
		const full = await page.evaluate(convergedMean);
		expect(maxDifference(fullMean, full)).toBeLessThan(1e-6);
		expect(maxDifference(firstMean, fullMean)).toBeGreaterThan(1e-3); // the residual shows
	}, 300_000);
});
