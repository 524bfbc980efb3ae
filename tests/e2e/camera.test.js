import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// The camera (issue 16): a scene without a camera frames its product whole on load, and the
// keyboard zooms the focused canvas (+ nearer, − farther) as the wheel does.
describe("the camera", () => {
	let browser;
	let page;
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openPage(browser, "/?panel=0&width=200&height=150&samples=1");
		await page.waitForFunction(() => document.body.dataset.state === "ready", { timeout: 120_000 });
	});
	afterAll(() => browser?.close());

	it("frames the product of a scene without a camera: all of it in view, filling much of it", async () => {
		const result = await page.evaluate(async () => {
			const viewer = window.spmmViewer;
			const scene = viewer.getScene();
			delete scene.camera;
			viewer.setCamera({ position: [3, 0.2, 0.1], target: [1, 0, 0] }); // far off, looking away
			await viewer.loadScene({ ...scene, background: "transparent", shadow: { intensity: 0 } });
			viewer.renderSamples(1);
			const { width, height, data } = viewer.readMean();
			let covered = 0;
			let edge = 0;
			for (let y = 0; y < height; y++)
				for (let x = 0; x < width; x++) {
					if (data[4 * (y * width + x) + 3] < 0.5) continue;
					covered++;
					if (x === 0 || y === 0 || x === width - 1 || y === height - 1) edge++;
				}
			return { share: covered / (width * height), edge, target: viewer.getScene().camera.target };
		});
		expect(result.edge).toBe(0); // nothing cut off by the frame
		expect(result.share).toBeGreaterThan(0.15);
		expect(result.target[1]).toBeGreaterThan(0); // the shoe's centre, above the ground
		expect(page.problems).toEqual([]);
	});

	it("zooms with + and − on the focused canvas", async () => {
		const distance = () =>
			page.evaluate(() => {
				const v = window.spmmViewer;
				return v.camera.position.distanceTo(v.controls.target);
			});
		await page.focus("#viewer");
		const start = await distance();
		await page.keyboard.press("+");
		const nearer = await distance();
		await page.keyboard.press("-");
		await page.keyboard.press("-");
		const farther = await distance();
		expect(nearer).toBeCloseTo(start * 0.9, 6);
		expect(farther).toBeCloseTo(start / 0.9, 6);
		expect(page.problems).toEqual([]);
	});
});
