import { afterAll, beforeAll, describe, expect, inject, it } from "vitest";
import { launchBrowser } from "./browser.js";

// The app as a shopper's page (issue 16; docs/app.md): on a 390 × 844 phone at device pixel ratio 3
// the product is in view with the panel closed, a one-finger drag orbits, a swatch switches the
// slot's material (fetching it only then), "Reset view" goes back, "Settings" opens the panel as a
// bottom sheet under the product, and the drawing buffer follows a rotation; on a desktop it
// follows the window, the side panel and its button keep clear of each other, panel=0 leaves the
// button out. The scene (tests/e2e/scenes/shopper.json) is a sphere without a camera (framed on
// load) whose slot offers leather, denim and corduroy; one light, no environment, the preset
// lobes and one sample a pixel keep SwiftShader's 3.5-megapixel frames to seconds.
const SCENE = "/tests/e2e/scenes/shopper.json";
const PHONE = { width: 390, height: 844, deviceScaleFactor: 3, isMobile: true, hasTouch: true };

/** A page at `viewport` on `path`, recording problems (as browser.js's openPage) and requests. */
async function openApp(browser, path, viewport) {
	const page = await browser.newPage();
	await page.setViewport(viewport);
	page.problems = [];
	page.requests = [];
	page.on("console", (m) => m.type() === "error" && page.problems.push(`console: ${m.text()}`));
	page.on("pageerror", (e) => page.problems.push(`page error: ${e.message}`));
	page.on("requestfailed", (r) => page.problems.push(`request failed: ${r.url()}`));
	page.on("response", (r) => r.status() >= 400 && page.problems.push(`HTTP ${r.status()}: ${r.url()}`));
	page.on("request", (r) => page.requests.push(new URL(r.url()).pathname));
	await page.goto(new URL(path, inject("baseUrl")).href, { waitUntil: "load" });
	await page.waitForFunction(() => document.body.dataset.state !== "loading", { timeout: 120_000 });
	expect(await page.evaluate(() => document.body.dataset.state)).toBe("ready");
	return page;
}

/** The camera's position and target, and the drawing buffer beside the CSS size. */
const view = (page) =>
	page.evaluate(() => {
		const v = window.spmmViewer;
		return {
			position: v.camera.position.toArray(),
			target: v.controls.target.toArray(),
			css: [v.width, v.height],
			buffer: [v.canvas.width, v.canvas.height],
		};
	});

const distance = (a, b) => Math.hypot(...a.map((x, i) => x - b[i]));

/** Once the picture has converged: the mean colour of the middle tenth of the accumulation. */
const centreColour = (page) =>
	page
		.waitForFunction(() => window.spmmViewer.getStats().mode === "converged", { timeout: 120_000 })
		.then(() =>
			page.evaluate(() => {
				const { width, height, data } = window.spmmViewer.readMean();
				const sum = [0, 0, 0];
				let n = 0;
				for (let y = Math.floor(height * 0.45); y < height * 0.55; y++)
					for (let x = Math.floor(width * 0.45); x < width * 0.55; x++, n++)
						for (let c = 0; c < 3; c++) sum[c] += data[4 * (y * width + x) + c];
				return sum.map((s) => s / n);
			}),
		);

describe("the app on a 390 × 844 phone at device pixel ratio 3", () => {
	let browser;
	let page;
	let home;
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openApp(browser, `/?scene=${SCENE}&samples=1`, PHONE);
		home = await view(page);
	}, 180_000);
	afterAll(() => browser?.close());

	it("shows the product: the buffer at 3 × its CSS size, the panel closed, the middle uncovered", async () => {
		expect(home.css).toEqual([390, 844]);
		expect(home.buffer).toEqual([1170, 2532]);
		const layout = await page.evaluate(() => {
			const middle = document.elementFromPoint(innerWidth / 2, innerHeight / 2);
			const controls = [...document.querySelectorAll(".app-button, .swatch")].map((b) => {
				const r = b.getBoundingClientRect();
				return { label: b.getAttribute("aria-label") ?? b.textContent, width: r.width, height: r.height };
			});
			return {
				middle: middle?.id,
				panelHidden: document.getElementById("panel").hidden,
				expanded: document.getElementById("settings").getAttribute("aria-expanded"),
				controls,
			};
		});
		expect(layout.middle).toBe("viewer");
		expect(layout.panelHidden).toBe(true);
		expect(layout.expanded).toBe("false");
		expect(layout.controls.map((c) => c.label)).toEqual([
			"Reset view",
			"Fullscreen",
			"Settings",
			"leather",
			"denim",
			"corduroy",
		]);
		for (const c of layout.controls) {
			expect(c.width, c.label).toBeGreaterThanOrEqual(44);
			expect(c.height, c.label).toBeGreaterThanOrEqual(44);
		}
		// The product, not the background, at the middle of the picture.
		const [r, g, b] = await centreColour(page);
		expect(Math.abs(r - 0.87) + Math.abs(g - 0.88) + Math.abs(b - 0.9)).toBeGreaterThan(0.3);
		expect(page.problems).toEqual([]);
	});

	it("orbits with a one-finger drag", async () => {
		const x = PHONE.width / 2;
		const y = PHONE.height / 2;
		await page.touchscreen.touchStart(x, y);
		for (let i = 1; i <= 6; i++) await page.touchscreen.touchMove(x + 12 * i, y + 3 * i);
		await page.touchscreen.touchEnd();
		await new Promise((resolve) => setTimeout(resolve, 500)); // any damping settles
		const turned = await view(page);
		expect(distance(turned.position, home.position)).toBeGreaterThan(
			0.01 * distance(home.position, home.target),
		);
		// An orbit: the distance to the target stays (no zoom), the target stays (no pan).
		expect(distance(turned.position, turned.target)).toBeCloseTo(distance(home.position, home.target), 3);
		expect(distance(turned.target, home.target)).toBeLessThan(1e-6);
	});

	it("goes back to the scene's view with Reset view", async () => {
		await page.tap(".view-controls .app-button"); // the first: Reset view
		await page.waitForFunction(
			(position) =>
				window.spmmViewer.camera.position.distanceTo({ x: position[0], y: position[1], z: position[2] }) <
				1e-5,
			{ timeout: 60_000 },
			home.position,
		);
		expect(distance((await view(page)).target, home.target)).toBeLessThan(1e-6);
	});

	it("switches the slot's material from its swatch row, fetching that material only then", async () => {
		const manifest = "/materials/denim/manifest.json";
		expect(page.requests).toContain("/materials/denim/preview.png"); // the swatch's image
		expect(page.requests.filter((p) => p.startsWith("/materials/denim/"))).toEqual([
			"/materials/denim/preview.png",
		]);
		const before = await centreColour(page);
		await page.tap('.swatch[data-material="denim"]');
		await page.waitForFunction(
			() => window.spmmViewer.assignments.get("sphere/surface").material === "denim",
			{ timeout: 60_000 },
		);
		expect(page.requests).toContain(manifest);
		const after = await centreColour(page);
		const change = after.reduce((s, c, i) => s + Math.abs(c - before[i]), 0);
		expect(change).toBeGreaterThan(0.05); // leather's brown, then denim's blue
		const pressed = await page.$$eval(".swatch", (all) =>
			all.map((b) => [b.dataset.material, b.getAttribute("aria-pressed")]),
		);
		expect(pressed).toEqual([
			["leather", "false"],
			["denim", "true"],
			["corduroy", "false"],
		]);
		// The saved scene keeps the slot's alternatives and the material not chosen yet.
		const scene = await page.evaluate(() => window.spmmViewer.getScene());
		expect(scene.assignments[0]).toMatchObject({
			material: "denim",
			alternatives: ["leather", "denim", "corduroy"],
		});
		expect(scene.materials.map((m) => m.id).sort()).toEqual(["corduroy", "denim", "leather"]);
		expect(
			page.requests.some((p) => p.startsWith("/materials/corduroy/") && !p.endsWith("preview.png")),
		).toBe(false);
		expect(page.problems).toEqual([]);
	});

	it("opens the panel from Settings as a bottom sheet that leaves the product in view", async () => {
		await page.tap("#settings");
		const sheet = await page.evaluate(() => {
			const panel = document.getElementById("panel");
			const r = panel.getBoundingClientRect();
			return {
				expanded: document.getElementById("settings").getAttribute("aria-expanded"),
				hidden: panel.hidden,
				top: r.top,
				bottom: r.bottom,
				width: r.width,
				scrolls: panel.scrollHeight > panel.clientHeight,
				middle: document.elementFromPoint(innerWidth / 2, innerHeight / 2)?.id,
			};
		});
		expect(sheet).toMatchObject({ expanded: "true", hidden: false, middle: "viewer", scrolls: true });
		expect(sheet.top).toBeGreaterThan(0.5 * PHONE.height);
		expect(sheet.bottom).toBeCloseTo(PHONE.height, 0);
		expect(sheet.width).toBeCloseTo(PHONE.width, 0);
		await page.tap("#settings");
		expect(await page.$eval("#panel", (p) => p.hidden)).toBe(true);
		expect(await page.$eval("#settings", (b) => b.getAttribute("aria-expanded"))).toBe("false");
	});

	it("follows a rotation to landscape with its drawing buffer", async () => {
		await page.setViewport({ ...PHONE, width: 844, height: 390, isLandscape: true });
		await page.waitForFunction(() => window.spmmViewer.width === 844, { timeout: 30_000 });
		expect(await view(page)).toMatchObject({ css: [844, 390], buffer: [2532, 1170] });
		expect(page.problems).toEqual([]);
	});
});

describe("the app on a desktop", () => {
	let browser;
	beforeAll(async () => {
		browser = await launchBrowser();
	});
	afterAll(() => browser?.close());

	it("follows the window from 1280 × 800 to 900 × 600; the side panel of panel=1 and its button keep apart", async () => {
		const page = await openApp(browser, `/?scene=${SCENE}&samples=1&panel=1`, { width: 1280, height: 800 });
		expect(await view(page)).toMatchObject({ css: [1280, 800], buffer: [1280, 800] });
		const layout = await page.evaluate(() => {
			const panel = document.getElementById("panel").getBoundingClientRect();
			const bar = document.querySelector(".view-controls").getBoundingClientRect();
			return {
				expanded: document.getElementById("settings").getAttribute("aria-expanded"),
				panel: [panel.left, panel.top, panel.bottom],
				barRight: bar.right,
			};
		});
		expect(layout.expanded).toBe("true");
		expect(layout.panel).toEqual([1280 - 280 - 20, 0, 800]); // 280 px and its padding, full height
		expect(layout.barRight).toBeLessThan(layout.panel[0]);
		await page.setViewport({ width: 900, height: 600 });
		await page.waitForFunction(() => window.spmmViewer.width === 900, { timeout: 30_000 });
		expect(await view(page)).toMatchObject({ css: [900, 600], buffer: [900, 600] });
		expect(page.problems).toEqual([]);
		await page.close();
	});

	it("leaves the Settings button and the panel out with panel=0, and keeps the shopper's controls", async () => {
		const page = await openApp(browser, `/?scene=${SCENE}&samples=1&panel=0&width=200&height=150`, {
			width: 400,
			height: 300,
		});
		const shown = await page.evaluate(() => ({
			settings: document.getElementById("settings"),
			panel: document.getElementById("panel"),
			buttons: [...document.querySelectorAll(".view-controls button")].map((b) => b.textContent),
			swatches: document.querySelectorAll(".swatch").length,
		}));
		expect(shown).toEqual({
			settings: null,
			panel: null,
			buttons: ["Reset view", "Fullscreen"],
			swatches: 3,
		});
		expect(page.problems).toEqual([]);

		// A choice that fails to load says why, and the slot keeps its material: the viewer goes on.
		await page.evaluate(() => {
			const entry = window.spmmViewer.sceneMaterials.get("corduroy");
			window.spmmViewer.sceneMaterials.set("corduroy", {
				...entry,
				url: `${location.origin}/materials/no-such/manifest.json`,
			});
		});
		await page.click('.swatch[data-material="corduroy"]');
		await page.waitForFunction(() => !document.getElementById("error").hidden, { timeout: 30_000 });
		const after = await page.evaluate(() => ({
			error: document.getElementById("error").textContent,
			state: document.body.dataset.state,
			material: window.spmmViewer.assignments.get("sphere/surface").material,
			busy: document.querySelector('.swatch[data-material="corduroy"]').getAttribute("aria-busy"),
		}));
		expect(after).toMatchObject({ state: "ready", material: "leather", busy: null });
		expect(after.error).toMatch(
			/^surface: material corduroy: .*\/materials\/no-such\/manifest.json: HTTP 404/,
		);
		// The browser logs the 404 itself (a console line without the URL).
		expect(page.problems.filter((p) => !p.includes("/materials/no-such/") && !p.includes("404"))).toEqual([]);
		await page.close();
	});
});
