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
