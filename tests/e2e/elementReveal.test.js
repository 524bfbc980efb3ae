import { PNG } from "pngjs";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// <spmm-viewer>'s reveal attribute and poster methods (issue 16, as model-viewer's;
// src/element/SpmmViewerElement.js): reveal="auto" shows the scene at its first frame; "manual"
// keeps the poster up, the canvas hidden behind it, after load, until dismissPoster();
// showPoster() brings the poster back. Checked in what the page shows: the poster of
// tests/e2e/element/reveal.html is one flat magenta, which the sphere in leather never is.
const isMagenta = ([r, g, b]) => r > 200 && g < 60 && b > 200;

describe("<spmm-viewer reveal>", () => {
	let browser;
	let page;
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openPage(browser, "/tests/e2e/element/reveal.html", { width: 800, height: 600 });
		await page.waitForFunction(
			() => ["manual", "auto"].every((id) => window.events.some((e) => e.id === id && e.type === "load")),
			{ timeout: 120_000 },
		);
		await page.evaluate(() => {
			for (const element of document.querySelectorAll("spmm-viewer")) element.viewer.setSamples(1);
		});
	});
	afterAll(() => browser?.close());

	/** What element `id` shows: the poster's and the canvas's state, and the page's centre pixel of it. */
	async function look(id) {
		await page.evaluate(
			() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))),
		);
		const state = await page.evaluate((id) => {
			const element = document.getElementById(id);
			const box = element.getBoundingClientRect();
			return {
				poster: !element.shadowRoot.querySelector(".poster").hidden,
				canvas: getComputedStyle(element.shadowRoot.querySelector("canvas")).visibility,
				centre: { x: Math.round(box.left + box.width / 2), y: Math.round(box.top + box.height / 2) },
			};
		}, id);
		const bytes = await page.screenshot({ clip: { ...state.centre, width: 1, height: 1 } });
		const { data } = PNG.sync.read(Buffer.from(bytes));
		return { poster: state.poster, canvas: state.canvas, pixel: [data[0], data[1], data[2]] };
	}

	it('shows the scene at its first frame with reveal "auto" (the default), the poster gone', async () => {
		const shown = await look("auto");
		expect(shown).toMatchObject({ poster: false, canvas: "visible" });
		expect(isMagenta(shown.pixel)).toBe(false);
	});

	it('keeps the poster up with reveal "manual" after load, until dismissPoster(); showPoster() brings it back', async () => {
		const rendered = await page.evaluate(() => document.getElementById("manual").viewer.getStats().samples);
		expect(rendered).toBeGreaterThan(0); // it loaded and drew, behind the poster
		const waiting = await look("manual");
		expect(waiting).toMatchObject({ poster: true, canvas: "hidden" });
		expect(isMagenta(waiting.pixel)).toBe(true);

		await page.evaluate(() => document.getElementById("manual").dismissPoster());
		const revealed = await look("manual");
		expect(revealed).toMatchObject({ poster: false, canvas: "visible" });
		expect(isMagenta(revealed.pixel)).toBe(false);

		await page.evaluate(() => document.getElementById("manual").showPoster());
		const again = await look("manual");
		expect(again).toMatchObject({ poster: true, canvas: "hidden" });
		expect(isMagenta(again.pixel)).toBe(true);

		await page.evaluate(() => document.getElementById("manual").dismissPoster());
		expect(await look("manual")).toMatchObject({ poster: false, canvas: "visible" });
		expect(page.problems).toEqual([]);
	});

	it("starts a lazy element's load on dismissPoster(), out of view", async () => {
		const before = await page.evaluate(() => ({
			events: window.events.filter((e) => e.id === "lazy").length,
			materials: document.getElementById("lazy").viewer.materials.size,
		}));
		expect(before).toEqual({ events: 0, materials: 0 });
		await page.evaluate(() => document.getElementById("lazy").dismissPoster());
		await page.waitForFunction(() => window.events.some((e) => e.id === "lazy" && e.type === "load"), {
			timeout: 120_000,
		});
		const after = await page.evaluate(() => {
			const element = document.getElementById("lazy");
			return {
				outOfView: element.getBoundingClientRect().top > window.innerHeight,
				canvas: getComputedStyle(element.shadowRoot.querySelector("canvas")).visibility,
			};
		});
		expect(after).toEqual({ outOfView: true, canvas: "visible" });
		expect(page.problems).toEqual([]);
	});
});
