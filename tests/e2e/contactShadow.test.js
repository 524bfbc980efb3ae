import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// The contact shadow of issue 15 (src/viewer/ContactShadow.js) rendered as the viewer renders:
// one sample of the Accumulator (a float target over transparent black) through a camera looking
// straight down, the model hidden so that the plane under it shows (tests/e2e/contactShadowProbe.js
// has the scene: a 0.2 m box `gap` above y = 0, a 2 cm post standing on y = 0). The plane draws
// rgb 0 and alpha = darkness × opacity; the darkness under the box is the fade of the box's
// bottom face, 1 − (gap + offset) / (offset + fade), offset = 1e-3 × the models' largest
// dimension and fade = their height / 2 at softness 1 (model-viewer's far), read from an 8-bit
// map: DARKNESS_TOLERANCE is its quantisation, twice (the blur passes round again). Opacity is
// exact in float: intensity 0.5 gives half of intensity 1 within HALF_TOLERANCE per pixel.
const DARKNESS_TOLERANCE = 2 / 255;
const HALF_TOLERANCE = 1e-6;
const BOX = 0.2;
const CENTER = { x: -0.1, z: -0.05 };
const FOOTPRINT = { minX: -0.2, maxX: 0, minZ: -0.15, maxZ: 0.05 };
// The models' box: x from the box's -0.2 to the post's 0.26, z from -0.15 to 0.21.
const EXTENT = 0.46;
// The blur's reach at softness 1: taps extent / 64 apart, 4 each side, a pass and one at 0.4.
const REACH = (EXTENT / 64) * 4 * 1.4;

const probe = (page, name, ...args) =>
	page.evaluate((n, a) => window.contactShadowProbe[n](...a), name, args);

/** The picture's alpha and rgb at world (x, z), and helpers over the whole picture. */
function picture({ pixels, data }) {
	const index = (x, z) => {
		const col = Math.floor((x + 0.5) * pixels);
		const row = Math.floor((z + 0.5) * pixels);
		return (row * pixels + col) * 4;
	};
	const world = (i) => [-0.5 + ((i % pixels) + 0.5) / pixels, -0.5 + (Math.floor(i / pixels) + 0.5) / pixels];
	return {
		pixels,
		data,
		alpha: (x, z) => data[index(x, z) + 3],
		rgb: (x, z) => data.slice(index(x, z), index(x, z) + 3),
		/** Per pixel: [x, z, r, g, b, a]. */
		each: () =>
			Array.from({ length: pixels * pixels }, (_, i) => [...world(i), ...data.slice(i * 4, i * 4 + 4)]),
	};
}

const expectedDarkness = (gap) => {
	const height = gap + BOX;
	const offset = 1e-3 * Math.max(EXTENT, height);
	return 1 - (gap + offset) / (offset + height / 2);
};

const median = (values) => [...values].sort((a, b) => a - b)[Math.floor(values.length / 2)];

describe("the contact shadow", () => {
	let browser;
	let page;
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openPage(browser, "/tests/e2e/contactShadowProbe.html");
		await page.waitForFunction(() => window.contactShadowProbeReady === true);
	});
	afterAll(() => browser?.close());

	it("darkens under the box, falls off outside its footprint and is 0 far away", async () => {
		const state = await probe(page, "setup", { gap: 0.02, intensity: 1 });
		expect(state.visible).toBe(true);
		expect(state.opacity).toBe(1);
		// Under the models' bottom (y = 0) by the offset, centred on their box, the margin around it.
		expect(state.position[1]).toBeCloseTo(-1e-3 * EXTENT, 6);
		expect(state.position[0]).toBeCloseTo(0.03, 6);
		expect(state.position[2]).toBeCloseTo(0.03, 6);
		const margin = (state.scale[0] - EXTENT) / 2;
		expect(margin).toBeGreaterThan(REACH);
		expect(margin).toBeLessThan(REACH + (3 * EXTENT) / 512);
		expect(state.mapSize.width).toBe(512);

		const p = picture(await probe(page, "renderTop"));
		const centre = p.alpha(CENTER.x, CENTER.z);
		expect(Math.abs(centre - expectedDarkness(0.02))).toBeLessThanOrEqual(DARKNESS_TOLERANCE);
		expect(centre).toBeGreaterThan(0.75);

		// Along -x from the centre across the footprint's edge at x = -0.2: never rising, half at the edge.
		const step = 1 / p.pixels;
		const profile = [];
		for (let x = CENTER.x; x > FOOTPRINT.minX - REACH - 2 * step; x -= step)
			profile.push([x, p.alpha(x, CENTER.z)]);
		for (let i = 1; i < profile.length; i++) {
			expect(profile[i][1], `alpha at x = ${profile[i][0]}`).toBeLessThanOrEqual(profile[i - 1][1] + 1 / 255);
		}
		const edge = p.alpha(FOOTPRINT.minX + step / 2, CENTER.z); // the pixel just inside the edge
		expect(edge / centre).toBeGreaterThan(0.3);
		expect(edge / centre).toBeLessThan(0.8);
		expect(p.alpha(FOOTPRINT.minX - REACH / 2, CENTER.z) / centre).toBeLessThan(0.25);
		// Beyond the blur's reach (and a pixel) nothing at all.
		expect(p.alpha(FOOTPRINT.minX - REACH - step, CENTER.z)).toBe(0);

		// Far from the models inside the plane, and everywhere outside it: exactly 0. Black everywhere.
		expect(p.alpha(0.29, -0.18)).toBe(0);
		const [px, , pz] = state.position;
		const [sx, , sz] = state.scale;
		let outside = 0;
		let darkOutside = 0;
		let sum = 0;
		let cx = 0;
		let cz = 0;
		for (const [x, z, r, g, b, a] of p.each()) {
			expect(r === 0 && g === 0 && b === 0).toBe(true);
			sum += a;
			cx += a * x;
			cz += a * z;
			if (Math.abs(x - px) > sx / 2 + step || Math.abs(z - pz) > sz / 2 + step) {
				outside++;
				if (a !== 0) darkOutside++;
			}
		}
		expect(outside).toBeGreaterThan(p.pixels * p.pixels * 0.5);
		expect(darkOutside).toBe(0);
		// The shadow's centroid is under the box (a map mirrored about the plane's centre would put
		// it at x = 0.16, z = 0.11); the post adds about 1 %.
		expect(Math.abs(cx / sum - CENTER.x)).toBeLessThan(0.01);
		expect(Math.abs(cz / sum - CENTER.z)).toBeLessThan(0.01);
		console.log(
			`contact shadow at gap 0.02 m: centre alpha ${centre.toFixed(4)} (expected ${expectedDarkness(0.02).toFixed(4)}), ` +
				`at the edge ${(edge / centre).toFixed(3)} of it, half the reach out ${(p.alpha(FOOTPRINT.minX - REACH / 2, CENTER.z) / centre).toFixed(3)}; ` +
				`plane ${sx.toFixed(4)} × ${sz.toFixed(4)} m, map ${state.mapSize.width} × ${state.mapSize.height}`,
		);
		expect(page.problems).toEqual([]);
	});

	it("scales with the intensity, and intensity 0 leaves nothing", async () => {
		await probe(page, "setup", { gap: 0.02, intensity: 1 });
		const full = (await probe(page, "renderTop")).data;
		expect((await probe(page, "setIntensity", 0.5)).opacity).toBe(0.5);
		const half = (await probe(page, "renderTop")).data;
		let worst = 0;
		let dark = 0;
		for (let i = 3; i < full.length; i += 4) {
			worst = Math.max(worst, Math.abs(half[i] - 0.5 * full[i]));
			if (full[i] > 0.1) dark++;
		}
		expect(worst).toBeLessThanOrEqual(HALF_TOLERANCE);
		expect(dark).toBeGreaterThan(500); // not vacuous: the footprint is about 1000 pixels
		const off = await probe(page, "setIntensity", 0);
		expect(off.visible).toBe(false);
		expect((await probe(page, "renderTop")).data.every((v) => v === 0)).toBe(true);
		expect((await probe(page, "setIntensity", 1)).visible).toBe(true);
		expect((await probe(page, "renderTop")).data).toEqual(full);
		console.log(
			`intensity 0.5 against half of 1: largest difference ${worst.toExponential(2)} (bound ${HALF_TOLERANCE})`,
		);
		expect(page.problems).toEqual([]);
	});

	it("fades as the box rises", async () => {
		await probe(page, "setup", { gap: 0.02, intensity: 1 });
		const gaps = [0.02, 0.05, 0.1, 0.15, 0.2];
		const centres = [];
		for (const gap of gaps) {
			await probe(page, "place", gap);
			const centre = picture(await probe(page, "renderTop")).alpha(CENTER.x, CENTER.z);
			centres.push(centre);
			expect(Math.abs(centre - expectedDarkness(gap)), `gap ${gap}`).toBeLessThanOrEqual(DARKNESS_TOLERANCE);
		}
		for (let i = 1; i < gaps.length; i++) expect(centres[i]).toBeLessThan(centres[i - 1]);
		expect(centres.at(-1)).toBe(0); // at the fade height
		console.log(
			`centre alpha by gap ${JSON.stringify(gaps)} m: ${centres.map((c) => c.toFixed(4)).join(", ")}`,
		);
		expect(page.problems).toEqual([]);
	});

	it("darkens opaque pixels by its alpha", async () => {
		await probe(page, "setup", { gap: 0.02, intensity: 1 });
		const alone = picture(await probe(page, "renderTop"));
		const over = picture(await probe(page, "renderTop", { showGround: true }));
		const a = alone.each();
		const g = over.each();
		let worst = 0;
		for (let i = 0; i < a.length; i++) {
			expect(g[i][5]).toBe(1);
			for (let c = 2; c < 5; c++) worst = Math.max(worst, Math.abs(g[i][c] - (1 - a[i][5])));
		}
		expect(worst).toBeLessThanOrEqual(1e-6);
		expect(over.rgb(CENTER.x, CENTER.z)[0]).toBeLessThan(0.25);
		expect(page.problems).toEqual([]);
	});

	it("softness 0 is a hard shadow drawn at 0.3 of the intensity", async () => {
		await probe(page, "setup", { gap: 0.02, intensity: 1 });
		const soft = await probe(page, "setSoftness", 0);
		expect(soft.needsUpdate).toBe(true);
		expect(soft.opacity).toBeCloseTo(0.3, 12);
		const state = await probe(page, "place", 0.02);
		expect((state.scale[0] - EXTENT) / 2).toBeCloseTo((2 * EXTENT) / 512, 6); // the pad alone
		const p = picture(await probe(page, "renderTop"));
		const step = 1 / p.pixels;
		// Pixel centres half a pixel either side of the edge x = -0.2.
		const fade = 1 - (0.02 + 1e-3 * EXTENT) / (1e-3 * EXTENT + 0.22); // fade = the height at softness 0
		expect(Math.abs(p.alpha(FOOTPRINT.minX + step / 2, CENTER.z) - 0.3 * fade)).toBeLessThanOrEqual(
			0.3 * DARKNESS_TOLERANCE,
		);
		expect(p.alpha(FOOTPRINT.minX - step / 2, CENTER.z)).toBe(0);
		expect(page.problems).toEqual([]);
	});

	it("hides the plane without models, and restores the renderer's state", async () => {
		await probe(page, "setup", { gap: 0.02, intensity: 1 });
		expect((await probe(page, "updateWith", "none")).visible).toBe(false);
		expect((await probe(page, "updateWith", "empty")).visible).toBe(false);
		expect((await probe(page, "renderTop")).data.every((v) => v === 0)).toBe(true);
		expect((await probe(page, "updateWith", "model")).visible).toBe(true);
		const { before, after } = await probe(page, "stateAroundUpdate");
		expect(before).toEqual({
			target: true,
			clearColor: 0x336699,
			clearAlpha: 0.25,
			autoClear: false,
			xr: false,
			shadowMap: { enabled: true, autoUpdate: false, needsUpdate: true },
			override: true,
			background: true,
			viewport: [0, 0, 4, 4],
			planeVisible: true,
		});
		expect(after).toEqual(before);
		expect(page.problems).toEqual([]);
	});

	it("gives back its targets, materials and geometries on dispose", async () => {
		const { before, used, after } = await probe(page, "memoryAroundDispose");
		expect(used.textures).toBeGreaterThan(before.textures);
		expect(used.geometries).toBeGreaterThan(before.geometries);
		expect(after).toEqual(before);
		expect(page.problems).toEqual([]);
	});

	it("costs one update of a few passes, and one quad a frame", async () => {
		await probe(page, "setup", { gap: 0.02, intensity: 1, resolution: 512 });
		const times = (await probe(page, "timeUpdates", 6)).slice(1); // the first compiles nothing new, but warms
		const { counts, ms, darkened } = await probe(page, "planeCost", 512, 5);
		expect(darkened).toBeGreaterThan(0.01);
		expect(counts.with.calls - counts.without.calls).toBe(1);
		expect(counts.with.triangles - counts.without.triangles).toBe(2);
		console.log(
			`ContactShadow.update() at 512 on SwiftShader: median ${median(times).toFixed(1)} ms of ` +
				`${times.map((t) => t.toFixed(1)).join(", ")}; a 512² frame with the plane ` +
				`${median(ms.with).toFixed(1)} ms, without ${median(ms.without).toFixed(1)} ms (medians of 5), ` +
				`+${counts.with.calls - counts.without.calls} draw call, +${counts.with.triangles - counts.without.triangles} triangles; ` +
				`the plane darkens ${(100 * darkened).toFixed(1)} % of the pixels`,
		);
		expect(page.problems).toEqual([]);
	});
});
