import { PNG } from "pngjs";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// Under real light (issue 15) in the app: the demo opens in the studio environment with a key
// light that casts a shadow map and a contact shadow; lit from behind, the product is not black
// (with the key light alone it is); the environment's SPMM lights, its background and its PMREM
// turn together; exposure, tone mapping and a transparent background; every bad environment file
// gives a clear error and the viewer goes on under the studio environment; version 1 scenes still
// load, without an environment.
const PAGE = "/?width=200&height=150&panel=0&samples=2";
const FIXTURES = "/tests/e2e/fixtures/environments";
// Seen from behind and below the key light (direction [0.5, 0.9, 0.7]): the side it does not reach.
const BEHIND = { position: [-0.2, 0.06, -0.26], target: [0, 0.04, 0], fovDeg: 30 };

/**
 * What the page reported, but the missing file's own 404: an HTTP error the browser logs itself
 * (and its "request failed", which comes later).
 */
const problemsOf = (page) =>
	page.problems.filter((p) => !(p.includes("missing.hdr") || p.includes("status of 404")));

/**
 * In the page: {covered, black} of the mean of `samples` samples over a transparent background,
 * no contact shadow: the product's pixels (alpha > 0.99) and the share of them that are black
 * (linear luminance below 0.002, under 8/255 once displayed).
 */
function productShade(page, samples = 2) {
	return page.evaluate((n) => {
		const viewer = window.spmmViewer;
		viewer.setBackground("transparent");
		viewer.setShadow({ intensity: 0 });
		viewer.renderSamples(n);
		const { data } = viewer.readMean();
		let covered = 0;
		let black = 0;
		let sum = 0;
		for (let i = 0; i < data.length; i += 4) {
			if (data[i + 3] < 0.99) continue;
			covered++;
			const y = 0.2126 * data[i] + 0.7152 * data[i + 1] + 0.0722 * data[i + 2];
			sum += y;
			if (y < 0.002) black++;
		}
		return { covered, black: black / covered, meanLuminance: sum / covered };
	}, samples);
}

describe("under real light (issue 15)", () => {
	let browser;
	let page;
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openPage(browser, PAGE);
		await page.waitForFunction(() => document.body.dataset.state !== "loading", { timeout: 120_000 });
	});
	afterAll(() => browser?.close());

	it("opens the demo in the studio environment, with a key light's shadow map and a contact shadow", async () => {
		expect(await page.evaluate(() => document.body.dataset.state)).toBe("ready");
		const { scene, stats } = await page.evaluate(() => ({
			scene: window.spmmViewer.getScene(),
			stats: window.spmmViewer.getStats(),
		}));
		expect(scene.version).toBe(2);
		expect(scene.background).toBe("#eef0f3");
		expect(scene.environment).toMatchObject({ lights: 16, sampling: "accumulate" });
		expect(scene.lights.filter((l) => l.castShadow)).toHaveLength(1);
		expect(scene.shadow.intensity).toBeGreaterThan(0);
		expect(stats.environment).toMatchObject({ lights: 16, width: 1024, height: 512 });
		expect(problemsOf(page)).toEqual([]);
	});

	it("lit from behind, the product is not black; with the key light alone most of it is", async () => {
		await page.evaluate((camera) => window.spmmViewer.setCamera(camera), BEHIND);
		const lit = await productShade(page);
		expect(lit.covered).toBeGreaterThan(2000);
		expect(lit.black).toBeLessThan(0.01);
		await page.evaluate(() => window.spmmViewer.setEnvironment(null));
		const dark = await productShade(page);
		expect(dark.covered).toBe(lit.covered);
		expect(dark.black).toBeGreaterThan(0.5);
		expect(lit.meanLuminance).toBeGreaterThan(5 * dark.meanLuminance);
		await page.evaluate(() => window.spmmViewer.setEnvironment({}));
		expect(problemsOf(page)).toEqual([]);
	});

	it("turns the SPMMs' lights and the background together with the environment's rotation", async () => {
		const result = await page.evaluate(async (url) => {
			const viewer = window.spmmViewer;
			viewer.setShadow({ intensity: 0 });
			viewer.setBackground("environment");
			const out = [];
			for (const rotationDeg of [0, 90]) {
				await viewer.setEnvironment({ url, lights: 4, rotationDeg });
				const [brightest] = viewer.environment.lightsFor(0);
				const d = brightest.direction;
				// Look along the light's direction from 2 m above the models, at the sky there.
				const looks = [];
				for (const sign of [1, -1]) {
					viewer.setCamera({
						position: [0, 2, 0],
						target: [sign * d.x, 2 + sign * d.y, sign * d.z],
						fovDeg: 10,
					});
					viewer.renderSamples(1);
					const { width, height, data } = viewer.readMean();
					const i = 4 * ((height >> 1) * width + (width >> 1));
					looks.push(data[i]);
				}
				out.push({ rotationDeg, direction: [d.x, d.y, d.z], toward: looks[0], away: looks[1] });
			}
			return out;
		}, `${FIXTURES}/spot.hdr`);
		// The spot is at azimuth 0 on the horizon: +x; three's rotation about +y by 90° takes +x to −z.
		expect(result[0].direction[0]).toBeCloseTo(1, 1);
		expect(result[1].direction[2]).toBeCloseTo(-1, 1);
		for (const r of result) {
			expect(r.toward).toBeGreaterThan(10); // the spot's radiance is 50
			expect(r.away).toBeLessThan(0.01);
		}
		await page.evaluate(async (camera) => {
			window.spmmViewer.setCamera(camera);
			await window.spmmViewer.setEnvironment({});
		}, BEHIND);
		expect(problemsOf(page)).toEqual([]);
	});

	it.each([
		["truncated.hdr", /truncated\.hdr: .*(truncated|malformed)/i],
		["one-texel.hdr", /one-texel\.hdr: .*at least 16 × 8/],
		["one-texel.exr", /one-texel\.exr: .*at least 16 × 8/],
		["nan.exr", /nan\.exr: .*NaN/],
		["not-an-image.hdr", /not-an-image\.hdr: .*not .*(HDR|EXR)/i],
		["missing.hdr", /missing\.hdr: HTTP 404/],
	])("refuses %s with a clear error and goes on under the studio environment", async (file, message) => {
		const result = await page.evaluate(async (url) => {
			const viewer = window.spmmViewer;
			const errors = [];
			const onError = (e) => errors.push(e.detail.message);
			viewer.addEventListener("error", onError);
			let thrown = null;
			try {
				await viewer.setEnvironment({ url });
			} catch (error) {
				thrown = error.message;
			}
			viewer.removeEventListener("error", onError);
			viewer.renderSamples(1);
			return { thrown, errors, stats: viewer.getStats().environment, studio: viewer.environment.url };
		}, `${FIXTURES}/${file}`);
		expect(result.thrown).toMatch(message);
		expect(result.errors).toEqual([result.thrown]);
		expect(result.stats).toMatchObject({ width: 1024, height: 512, lights: 16 });
		expect(result.studio).toMatch(/studio.*\.hdr/);
		expect(problemsOf(page)).toEqual([]);
	});

	it("brightens with exposure, and compiles every tone mapping", async () => {
		const means = await page.evaluate(async () => {
			const viewer = window.spmmViewer;
			const out = {};
			for (const [name, exposure] of [
				["neutral", 1],
				["neutral", 2],
				["aces", 1],
				["agx", 1],
			]) {
				viewer.setToneMapping(name);
				viewer.setExposure(exposure);
				const png = await viewer.screenshot({ samples: 1 });
				out[`${name}-${exposure}`] = Array.from(png);
			}
			viewer.setToneMapping("neutral");
			viewer.setExposure(1);
			return out;
		});
		const average = (bytes) => {
			const { data } = PNG.sync.read(Buffer.from(bytes));
			let sum = 0;
			for (let i = 0; i < data.length; i += 4) sum += data[i] + data[i + 1] + data[i + 2];
			return sum / (data.length * 0.75);
		};
		const a = Object.fromEntries(Object.entries(means).map(([k, v]) => [k, average(v)]));
		expect(a["neutral-2"]).toBeGreaterThan(a["neutral-1"] + 10);
		expect(Math.abs(a["aces-1"] - a["neutral-1"])).toBeGreaterThan(1);
		expect(Math.abs(a["agx-1"] - a["neutral-1"])).toBeGreaterThan(1);
		expect(problemsOf(page)).toEqual([]);
	});

	it("shows the page through a transparent background", async () => {
		const bytes = await page.evaluate(async () => {
			window.spmmViewer.setCamera({ position: [0.26, 0.17, 0.3], target: [0, 0.04, 0], fovDeg: 30 });
			window.spmmViewer.setBackground("transparent");
			return Array.from(await window.spmmViewer.screenshot({ samples: 1 }));
		});
		const { data, width } = PNG.sync.read(Buffer.from(bytes));
		expect(data[3]).toBe(0); // a corner: nothing there
		const centre = 4 * (75 * width + 100);
		expect(data[centre + 3]).toBe(255); // the shoe
		await page.evaluate(() => window.spmmViewer.setBackground("#eef0f3"));
	});

	it("shadows the SPMMs with the key light's shadow map", async () => {
		const share = await page.evaluate(async () => {
			const viewer = window.spmmViewer;
			viewer.jitter = false;
			viewer.setShadow({ intensity: 0 });
			viewer.setBackground("#000000");
			viewer.setCamera({ position: [0.26, 0.17, 0.3], target: [0, 0.04, 0], fovDeg: 30 });
			const lights = viewer.getScene().lights;
			const picture = (castShadow) => {
				viewer.setLights(lights.map((l) => ({ ...l, castShadow })));
				viewer.renderSamples(1);
				return viewer.readMean().data;
			};
			const shadowed = picture(true);
			const open = picture(false);
			let darker = 0;
			let brighter = 0;
			let covered = 0;
			for (let i = 0; i < open.length; i += 4) {
				if (open[i + 3] < 0.99) continue;
				covered++;
				if (shadowed[i + 1] < open[i + 1] - 1e-3) darker++;
				if (shadowed[i + 1] > open[i + 1] + 1e-6) brighter++;
			}
			viewer.setLights(lights);
			viewer.jitter = true;
			return { darker: darker / covered, brighter: brighter / covered };
		});
		expect(share.darker).toBeGreaterThan(0.005);
		expect(share.brighter).toBe(0);
		expect(problemsOf(page)).toEqual([]);
	});

	it("shadows the SPMMs with the environment's strongest lights' shadow maps", async () => {
		const result = await page.evaluate(async () => {
			const viewer = window.spmmViewer;
			const lights = viewer.getScene().lights;
			viewer.jitter = false;
			viewer.setLights([]);
			viewer.setShadow({ intensity: 0 });
			viewer.setCamera({ position: [0.26, 0.17, 0.3], target: [0, 0.04, 0], fovDeg: 30 });
			const picture = async (shadows) => {
				await viewer.setEnvironment({ shadows });
				viewer.renderSamples(1);
				return viewer.readMean().data;
			};
			const open = await picture(0);
			const shadowed = await picture(2);
			const shadowLights = viewer.environmentShadowGroup.children.filter((l) => l.castShadow).length;
			let darker = 0;
			let brighter = 0;
			for (let i = 0; i < open.length; i += 4) {
				if (shadowed[i + 1] < open[i + 1] - 1e-3) darker++;
				if (shadowed[i + 1] > open[i + 1] + 1e-5) brighter++;
			}
			await viewer.setEnvironment({});
			viewer.setLights(lights);
			viewer.jitter = true;
			return {
				darker: darker / (open.length / 4),
				brighter,
				shadowLights,
				saved: viewer.getScene().environment,
			};
		});
		expect(result.shadowLights).toBe(2);
		expect(result.darker).toBeGreaterThan(0.002);
		expect(result.brighter).toBe(0);
		expect(problemsOf(page)).toEqual([]);
	});

	it("loads a version 1 scene without an environment, and saves version 2", async () => {
		const result = await page.evaluate(async () => {
			const viewer = window.spmmViewer;
			const scene = viewer.getScene();
			const v1 = { ...scene, version: 1, background: "#102030", lights: [{ direction: [0, 1, 0] }] };
			for (const key of ["environment", "exposure", "toneMapping", "shadow"]) delete v1[key];
			await viewer.loadScene(v1);
			const saved = viewer.getScene();
			await viewer.loadScene(scene); // back to the demo
			return {
				saved,
				stats: viewer.getStats().environment,
				again: viewer.getScene().environment,
				before: scene.environment,
			};
		});
		expect(result.saved.version).toBe(2);
		expect(result.saved.environment).toBeNull();
		expect(result.saved.background).toBe("#102030");
		expect(result.again).toEqual(result.before);
		expect(result.stats).toMatchObject({ lights: 16, width: 1024 });
		expect(problemsOf(page)).toEqual([]);
	});
});
