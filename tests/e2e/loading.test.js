import { afterAll, beforeAll, describe, expect, inject, it } from "vitest";
import { launchBrowser } from "./browser.js";

// Loading (issue 16): direction tables fetched once by content, one monotonic progress figure.

// The demo's five materials share one direction set (issue 16): the page requests its
// directions.json once, by content (src/material/sharedFiles.js), not once a material; the
// viewer's bytesLoaded counts it once too.
describe("direction tables shared between materials", () => {
	let browser;
	beforeAll(async () => {
		browser = await launchBrowser();
	});
	afterAll(() => browser?.close());

	it("fetches directions.json once for the demo's five materials", async () => {
		const page = await browser.newPage();
		const requests = [];
		const problems = [];
		page.on("request", (r) => requests.push(new URL(r.url()).pathname));
		page.on("console", (m) => m.type() === "error" && problems.push(m.text()));
		await page.goto(new URL("/?panel=0&width=160&height=120&samples=1", inject("baseUrl")).href);
		await page.waitForFunction(() => document.body.dataset.state === "ready", { timeout: 120_000 });
		const manifests = requests.filter((p) => p.endsWith("/manifest.json"));
		const directions = requests.filter((p) => p.endsWith("/directions.json"));
		expect(manifests).toHaveLength(5);
		expect(directions).toHaveLength(1);
		const stats = await page.evaluate(() => window.spmmViewer.getStats());
		expect(stats.materials).toBe(5);
		expect(problems).toEqual([]);
		await page.close();
	});
});

// One monotonic progress figure for a whole load, and a status announced only at milestones
// (issue 16: the bar went 41 % → 75 % → 11 %, and the live status changed 137 times in a load).
describe("loading the demo", () => {
	let browser;
	beforeAll(async () => {
		browser = await launchBrowser();
	});
	afterAll(() => browser?.close());

	it("reports one progress figure that never goes down and ends at 1, and few status changes", async () => {
		const page = await browser.newPage();
		await page.goto(new URL("/?panel=0&width=160&height=120&samples=1", inject("baseUrl")).href);
		await page.waitForFunction(() => document.body.dataset.state === "ready", { timeout: 120_000 });
		const result = await page.evaluate(async () => {
			const viewer = window.spmmViewer;
			const scene = viewer.getScene();
			viewer.clear(); // no material left in the viewer's cache: every one loads again
			const figures = [];
			const statuses = [];
			viewer.addEventListener("progress", ({ detail }) => figures.push(detail.totalProgress));
			const status = document.getElementById("status");
			const observer = new MutationObserver(() => statuses.push(status.textContent));
			observer.observe(status, { childList: true, characterData: true, subtree: true });
			await viewer.loadScene(scene);
			await new Promise((resolve) => setTimeout(resolve, 300)); // the first frame's "ready"
			observer.disconnect();
			return { figures, statuses };
		});
		const { figures, statuses } = result;
		expect(figures.length).toBeGreaterThan(3);
		for (let i = 1; i < figures.length; i++) expect(figures[i]).toBeGreaterThanOrEqual(figures[i - 1]);
		expect(figures.at(-1)).toBe(1);
		expect(figures.slice(0, -1).some((f) => f > 0 && f < 1)).toBe(true);
		expect(statuses.length).toBeLessThanOrEqual(2); // "Loading…", then the scene's name
		await page.close();
	});
});

// No frame in the glTF's placeholder colours (issue 16: a white toe-cap and a pale-blue tongue,
// then a jump): while a slot's SPMM downloads it shows the viewer's neutral grey. On a slow
// network the shoe arrives long before its materials; every frame rendered in between is checked.
describe("the frames before the materials arrive", () => {
	let browser;
	beforeAll(async () => {
		browser = await launchBrowser();
	});
	afterAll(() => browser?.close());

	it("show every assigned slot in the neutral grey or its SPMM, never the glTF's colour", async () => {
		const page = await browser.newPage();
		await page.goto(new URL("/?panel=0&width=160&height=120&samples=1", inject("baseUrl")).href);
		await page.waitForFunction(() => document.body.dataset.state === "ready", { timeout: 120_000 });
		const scene = await page.evaluate(() => {
			const viewer = window.spmmViewer;
			const s = viewer.getScene();
			viewer.clear();
			return s;
		});
		await page.setCacheEnabled(false);
		await page.emulateNetworkConditions({ download: 400_000, upload: 400_000, latency: 40 });
		const frames = await page.evaluate(async (document) => {
			const viewer = window.spmmViewer;
			// In one tier, so that the materials come well after the shoe (streamed, their first tiers
			// may all be in before it: tests/e2e/streaming.test.js checks those frames).
			viewer.streaming = false;
			const seen = [];
			const assigned = new Set(document.assignments.map((a) => a.slot));
			const onRender = () => {
				const model = viewer.models.get("shoe");
				if (!model) return;
				const shown = [...model.slots]
					.filter(([slot]) => assigned.has(slot))
					.flatMap(([, meshes]) => meshes.map((m) => (m.material.isSPMMMaterial ? "spmm" : m.material.name)));
				seen.push([...new Set(shown)].sort().join(","));
			};
			viewer.addEventListener("render", onRender);
			await viewer.loadScene(document);
			await new Promise((resolve) => setTimeout(resolve, 300));
			viewer.removeEventListener("render", onRender);
			return seen;
		}, scene);
		await page.emulateNetworkConditions(null);
		expect(frames.length).toBeGreaterThan(0);
		expect(frames.some((f) => f === "loading")).toBe(true); // frames while the materials were on their way
		expect(frames.every((f) => f === "loading" || f === "spmm")).toBe(true);
		expect(frames.at(-1)).toBe("spmm");
		await page.close();
	});
});
