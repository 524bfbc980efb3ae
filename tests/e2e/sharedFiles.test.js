import { afterAll, beforeAll, describe, expect, inject, it } from "vitest";
import { launchBrowser } from "./browser.js";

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
