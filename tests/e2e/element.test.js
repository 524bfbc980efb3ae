import { execFileSync } from "node:child_process";
import { PNG } from "pngjs";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// <spmm-viewer> in a plain HTML page (issue 16; src/element/SpmmViewerElement.js): attributes
// reach the viewer, events come in order (progress monotonic up to 1, then load), toBlob gives a
// PNG of the element's size, a lazy element loads only when scrolled into view, and a bad src
// gives one error event naming it.
describe("<spmm-viewer> in a plain page", () => {
	let browser;
	let page;
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openPage(browser, "/tests/e2e/element/page.html", { width: 800, height: 600 });
		await page.waitForFunction(() => window.events.some((e) => e.id === "eager" && e.type === "load"), {
			timeout: 120_000,
		});
		// One sample a pixel: the accumulation is not under test, and SwiftShader is slow.
		await page.evaluate(() => {
			for (const element of document.querySelectorAll("spmm-viewer")) element.viewer?.setSamples(1);
		});
	});
	afterAll(() => browser?.close());

	it("loads its src, applies its attributes, and fires progress (monotonic, to 1) before load", async () => {
		const { events, state } = await page.evaluate(() => {
			const element = document.getElementById("eager");
			const viewer = element.viewer;
			const orbit = element.getCameraOrbit();
			return {
				events: window.events.filter((e) => e.id === "eager" && e.type !== "camera-change"),
				state: {
					exposure: viewer.exposure,
					shadow: viewer.getScene().shadow.intensity,
					theta: (orbit.theta * 180) / Math.PI,
					phi: (orbit.phi * 180) / Math.PI,
					materials: viewer.materials.size,
				},
			};
		});
		expect(state.exposure).toBe(1.2);
		expect(state.shadow).toBe(0.5);
		expect(state.theta).toBeCloseTo(30, 3);
		expect(state.phi).toBeCloseTo(70, 3);
		expect(state.materials).toBe(5);
		const figures = events.filter((e) => e.type === "progress").map((e) => e.detail.totalProgress);
		expect(figures.length).toBeGreaterThan(2);
		for (let i = 1; i < figures.length; i++) expect(figures[i]).toBeGreaterThanOrEqual(figures[i - 1]);
		expect(figures.at(-1)).toBe(1);
		expect(events.at(-1).type).toBe("load");
		expect(events.filter((e) => e.type === "load")).toHaveLength(1);
		expect(events.some((e) => e.type === "error")).toBe(false);
		expect(page.problems).toEqual([]);
	});

	it("gives a PNG blob of its size from toBlob, and JPEG and WebP", async () => {
		const bytes = await page.evaluate(async () => {
			const blob = await document.getElementById("eager").toBlob({ width: 120, height: 90 });
			return { type: blob.type, data: Array.from(new Uint8Array(await blob.arrayBuffer())) };
		});
		expect(bytes.type).toBe("image/png");
		const image = PNG.sync.read(Buffer.from(bytes.data));
		expect([image.width, image.height]).toEqual([120, 90]);
		// model-viewer's options too (issue 17): a JPEG at a quality, a transparent WebP.
		const others = await page.evaluate(async () => {
			const element = document.getElementById("eager");
			const jpeg = await element.toBlob({
				mimeType: "image/jpeg",
				qualityArgument: 0.5,
				width: 64,
				height: 48,
				samples: 1,
			});
			const webp = await element.toBlob({
				mimeType: "image/webp",
				transparent: true,
				width: 64,
				height: 48,
				samples: 1,
			});
			const head = async (blob, n) => Array.from(new Uint8Array(await blob.arrayBuffer()).subarray(0, n));
			return { jpeg: [jpeg.type, await head(jpeg, 3)], webp: [webp.type, await head(webp, 12)] };
		});
		expect(others.jpeg).toEqual(["image/jpeg", [0xff, 0xd8, 0xff]]);
		expect(others.webp[0]).toBe("image/webp");
		expect(Buffer.from(others.webp[1].slice(8)).toString()).toBe("WEBP");
	});

	it("loads a lazy element only once it is scrolled into view", async () => {
		const before = await page.evaluate(() => ({
			events: window.events.filter((e) => e.id === "lazy").length,
			materials: document.getElementById("lazy").viewer.materials.size,
		}));
		expect(before).toEqual({ events: 0, materials: 0 });
		await page.evaluate(() => document.getElementById("lazy").scrollIntoView());
		await page.waitForFunction(() => window.events.some((e) => e.id === "lazy" && e.type === "load"), {
			timeout: 120_000,
		});
		expect(page.problems).toEqual([]);
	});

	it("fires one error event naming a src that is not there, and shows the message", async () => {
		const result = await page.evaluate(async () => {
			const element = document.createElement("spmm-viewer");
			element.id = "bad";
			element.setAttribute("src", "/scenes/no-such-scene.json");
			document.body.prepend(element);
			await new Promise((resolve) => element.addEventListener("error", resolve, { once: true }));
			await new Promise((resolve) => setTimeout(resolve, 300));
			return {
				errors: window.events.filter((e) => e.id === "bad" && e.type === "error").map((e) => e.detail),
				shown: element.shadowRoot.querySelector(".message").textContent,
			};
		});
		expect(result.errors).toHaveLength(1);
		expect(result.errors[0].message).toContain("no-such-scene.json: HTTP 404");
		expect(result.shown).toContain("HTTP 404");
		page.problems.length = 0; // the browser logs the 404 itself
	});
});

// The package itself (npm run build:element, Vite's library mode): one module, three inside, the
// studio environment inlined, which a page loads with one script tag.
describe("the built <spmm-viewer> package", () => {
	let browser;
	beforeAll(async () => {
		execFileSync("node_modules/.bin/vite", [
			"build",
			"--config",
			"vite.element.config.js",
			"--outDir",
			"test-results/element-package",
			"--logLevel",
			"warn",
		]);
		browser = await launchBrowser();
	});
	afterAll(() => browser?.close());

	it("loads the demo from one script tag, lit by its inlined studio environment", async () => {
		const page = await openPage(browser, "/tests/e2e/element/package.html");
		await page.waitForFunction(() => window.events.length > 0, { timeout: 120_000 });
		const result = await page.evaluate(() => ({
			events: window.events,
			environment: document.querySelector("spmm-viewer").viewer.getStats().environment,
		}));
		expect(result.events).toEqual([{ type: "load", detail: expect.anything() }]);
		expect(result.environment).toMatchObject({ width: 1024, height: 512 });
		expect(page.problems).toEqual([]);
	});
});
