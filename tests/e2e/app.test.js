import { PNG } from "pngjs";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";
import { compareImages } from "./compareImages.js";

// The app on its demo scene: it loads and renders the shoe in five SPMMs; a material swap, a knob
// of the panel and an added light change the picture; the panel shows each material's knobs
// within what it packs; the scene saved by getScene() loads back to the same picture; a lost
// WebGL context is restored to the same picture, with events.
const SIZE = "?width=240&height=180&panel=1&samples=2"; // few samples: accumulation is not under test here

async function shot(page) {
	const bytes = await page.evaluate(async () => Array.from(await window.spmmViewer.screenshot()));
	return Buffer.from(bytes);
}

function differingShare(a, b) {
	const x = PNG.sync.read(a);
	const y = PNG.sync.read(b);
	let differ = 0;
	for (let i = 0; i < x.data.length; i += 4) {
		if (Math.abs(x.data[i] - y.data[i]) + Math.abs(x.data[i + 1] - y.data[i + 1]) > 6) differ++;
	}
	return differ / (x.width * x.height);
}

describe("the viewer app", () => {
	let browser;
	let page;
	let first;
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openPage(browser, `/${SIZE}`);
		await page.waitForFunction(() => document.body.dataset.state !== "loading", { timeout: 90_000 });
	});
	afterAll(() => browser?.close());

	it("loads the demo scene: a shoe with five different SPMMs, rendered", async () => {
		expect(await page.evaluate(() => document.body.dataset.state)).toBe("ready");
		const scene = await page.evaluate(() => window.spmmViewer.getScene());
		const used = new Set(scene.assignments.map((a) => a.material));
		expect(used.size).toBeGreaterThanOrEqual(5);
		expect(scene.assignments.every((a) => a.model === "shoe")).toBe(true);
		first = await shot(page);
		const image = PNG.sync.read(first);
		expect([image.width, image.height]).toEqual([240, 180]);
		const centre = ((90 * 240 + 120) * 4) | 0;
		expect(Math.abs(image.data[centre] - image.data[0])).toBeGreaterThan(10); // not the background
		const stats = await page.evaluate(() => window.spmmViewer.getStats());
		expect(stats.materials).toBe(5);
		expect(stats.bytesLoaded).toBeGreaterThan(100_000);
		expect(await page.$eval("#panel", (p) => p.textContent)).toContain("Lights");
		expect(page.problems).toEqual([]);
	});

	it("swaps a material and shows it in the next frame", async () => {
		await page.evaluate(() => window.spmmViewer.assignMaterial("shoe", "upper", "corduroy"));
		const swapped = await shot(page);
		expect(differingShare(first, swapped)).toBeGreaterThan(0.02);
		await page.evaluate(() => window.spmmViewer.assignMaterial("shoe", "upper", "denim"));
		expect(compareImages(await shot(page), first).ok).toBe(true);
	});

	it("shows a material's knobs within what it packs, and a knob from the panel changes the picture", async () => {
		const panel = await page.evaluate(() => {
			const viewer = window.spmmViewer;
			const knobs = [...document.querySelectorAll("#panel fieldset")].find((f) =>
				f.querySelector("legend").textContent.startsWith("knobs"),
			);
			const id = [...document.querySelectorAll("#panel .panel-row")]
				.find((r) => r.firstChild.textContent === "material")
				.querySelector("select").value;
			const labels = [...knobs.querySelectorAll(".panel-row span")].map((s) => s.textContent);
			const numbers = [...knobs.querySelectorAll("input[type=number]")].map((n) => [n.min, n.max, n.value]);
			const model = viewer.materials.get(id).asset.manifest.model;
			return {
				id,
				labels,
				numbers,
				model,
				checkboxes: knobs.querySelectorAll("input[type=checkbox]").length,
			};
		});
		const { model } = panel;
		expect(panel.labels.slice(0, 3)).toEqual([
			`lobes (of ${model.maxLobes})`,
			"residual",
			`LPCA terms (of ${model.lpcaComponents})`,
		]);
		expect(panel.numbers).toEqual([
			["1", String(model.maxLobes), String(model.maxLobes)],
			["0", String(model.lpcaComponents), String(model.lpcaComponents)],
		]);
		expect(panel.checkboxes).toBe(model.families.length);

		const knobs = await page.evaluate((id) => {
			const residual = [...document.querySelectorAll("#panel .panel-row")]
				.find((r) => r.firstChild.textContent === "residual")
				.querySelector("select");
			residual.value = "none";
			residual.dispatchEvent(new Event("change"));
			return window.spmmViewer.effectiveKnobs(id);
		}, panel.id);
		expect(knobs.residual).toBe("none");
		expect(differingShare(first, await shot(page))).toBeGreaterThan(0.002);
		await page.evaluate((id) => window.spmmViewer.setMaterialKnobs(id, { residual: "lpca" }), panel.id);
		expect(compareImages(await shot(page), first).ok).toBe(true);
		expect(page.problems).toEqual([]);
	});

	it("adds a light from the panel and its picture changes", async () => {
		const before = await page.evaluate(() => window.spmmViewer.lights.length);
		const [button] = await page.$$("xpath/.//button[text()='add light']");
		await button.click();
		expect(await page.evaluate(() => window.spmmViewer.lights.length)).toBe(before + 1);
		const lit = await shot(page);
		expect(differingShare(first, lit)).toBeGreaterThan(0.02);
		await page.evaluate((n) => window.spmmViewer.setLights(window.spmmViewer.lights.slice(0, n)), before);
	});

	it("sets the tone mapping, the environment's lights and the contact shadow from the panel", async () => {
		const result = await page.evaluate(async () => {
			const rows = [...document.querySelectorAll("#panel .panel-row")];
			const control = (group, label) =>
				rows
					.filter((r) => r.closest("fieldset")?.querySelector("legend").textContent === group)
					.find((r) => r.firstChild.textContent === label)
					.querySelector("select, input");
			const change = (node, value, event = "change") => {
				node.value = value;
				node.dispatchEvent(new Event(event));
			};
			const viewer = window.spmmViewer;
			change(control("picture", "tone mapping"), "agx");
			change(control("environment", "lights"), "8");
			change(control("contact shadow", "intensity"), "0.3", "input");
			await new Promise((resolve) => setTimeout(resolve, 200)); // the environment's is async
			const seen = {
				toneMapping: viewer.toneMapping,
				lights: viewer.getStats().environment.lights,
				shadow: viewer.getScene().shadow.intensity,
			};
			change(control("picture", "tone mapping"), "neutral");
			change(control("environment", "lights"), "16");
			change(control("contact shadow", "intensity"), "0.7", "input");
			await new Promise((resolve) => setTimeout(resolve, 200));
			return seen;
		});
		expect(result).toEqual({ toneMapping: "agx", lights: 8, shadow: 0.3 });
		expect(compareImages(await shot(page), first).ok).toBe(true);
		expect(page.problems).toEqual([]);
	});

	it("saves its state as a scene that loads back to the same picture", async () => {
		const again = await page.evaluate(async () => {
			const viewer = window.spmmViewer;
			await viewer.loadScene(viewer.getScene());
			return Array.from(await viewer.screenshot());
		});
		expect(compareImages(Buffer.from(again), first).ok).toBe(true);
	});

	it("recovers from a lost WebGL context and renders the same picture", async () => {
		const events = await page.evaluate(async () => {
			const viewer = window.spmmViewer;
			const seen = [];
			const lose = viewer.renderer.getContext().getExtension("WEBGL_lose_context");
			const wait = (name) =>
				new Promise((resolve) =>
					viewer.addEventListener(name, () => resolve(seen.push(name)), { once: true }),
				);
			const lost = wait("contextlost");
			lose.loseContext();
			await lost;
			// Restore from a later task: a restore requested while the loss is being dispatched is
			// not honoured by Chromium.
			await new Promise((resolve) => setTimeout(resolve, 100));
			const restored = wait("contextrestored");
			lose.restoreContext();
			await restored;
			return seen;
		});
		expect(events).toEqual(["contextlost", "contextrestored"]);
		expect(compareImages(await shot(page), first).ok).toBe(true);
		expect(page.problems.filter((p) => !p.includes("CONTEXT_LOST"))).toEqual([]);
	});
});
