import { execFileSync } from "node:child_process";
import { createHash } from "node:crypto";
import { cpSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { join, relative } from "node:path";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// The viewer refuses bad data, frees what it no longer shows and reports every error
// (docs/limits.md, "The viewer"), in Chromium: a zstd KTX2 whose level claims gigabytes is refused
// before decoding with the JS heap staying small; 20 scene loads keep the GPU textures bounded and
// 100 tiling swaps the material instances; a material with a NaN half and a zero light direction
// are refused with state "error"; a screenshot with the WebGL context lost is refused
// (context-lost), and so are screenshots beyond the embed queue (busy); a failed load ends in the
// error state however many downloads were in flight. The bad inputs are written at test time,
// from small materials packed by the Python tool, under tests/e2e/__output__/ (removed after).
const OUTPUT = "tests/e2e/__output__";
const SIZE = "width=96&height=72&panel=0";
// Level index of a KTX2 file: byteOffset, byteLength, uncompressedByteLength (uint64 each, KTX 2.0 §3.9).
const LEVEL_OFFSET = 80;
const LEVEL_UNCOMPRESSED = 96;

let root; // the temp folder, relative to the repository (the dev server's root)
let browser;

/** Changes `file` of material folder `dir` with `mutate(bytes)` and lists its new size and SHA-256. */
function rewrite(dir, file, mutate) {
	const path = join(root, dir, file);
	const bytes = new Uint8Array(readFileSync(path));
	mutate(bytes, new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength));
	writeFileSync(path, bytes);
	const manifestPath = join(root, dir, "manifest.json");
	const manifest = JSON.parse(readFileSync(manifestPath, "utf8"));
	const entry = manifest.files.find((f) => f.path === file);
	entry.bytes = bytes.byteLength;
	entry.sha256 = createHash("sha256").update(bytes).digest("hex");
	writeFileSync(manifestPath, JSON.stringify(manifest));
}

const url = (path) => `/${relative(".", join(root, path))}`;

/** A scene of the demo sphere in material folder `dir` of the temp folder. */
function sceneOf(dir, extra = {}) {
	return {
		format: "spmm-scene",
		version: 1,
		models: [{ id: "sphere", url: "/models/sphere.glb" }],
		materials: [{ id: dir, url: url(`${dir}/manifest.json`) }],
		assignments: [{ model: "sphere", slot: "surface", material: dir }],
		camera: { position: [0.09, 0.06, 0.12], target: [0, 0, 0], fovDeg: 30 },
		...extra,
	};
}

/** The app page on a scene of the temp folder, once it has loaded. */
async function appOn(scene) {
	const name = `scene-${Math.random().toString(36).slice(2)}.json`;
	writeFileSync(join(root, name), JSON.stringify(scene));
	const page = await openPage(browser, `/?${SIZE}&scene=${encodeURIComponent(url(name))}`);
	await page.waitForFunction(() => document.body.dataset.state !== "loading", { timeout: 90_000 });
	return page;
}

beforeAll(() => {
	mkdirSync(OUTPUT, { recursive: true });
	root = mkdtempSync(join(OUTPUT, "hardening-"));
	execFileSync(".venv/bin/python", ["tests/unit/fixtures/make_materials.py", root]);
	// 2 GiB claimed by a level of a few hundred bytes.
	cpSync(join(root, "zstd"), join(root, "bomb"), { recursive: true });
	rewrite("bomb", "lobes.ktx2", (_, view) => view.setBigUint64(LEVEL_UNCOMPRESSED, 2n ** 31n, true));
	// A NaN lobe parameter (the second half of the lobe table; the first is a family id).
	cpSync(join(root, "ktx2"), join(root, "nan"), { recursive: true });
	rewrite("nan", "lobe-table.ktx2", (_, view) => {
		view.setUint16(Number(view.getBigUint64(LEVEL_OFFSET, true)) + 2, 0x7e00, true);
	});
	// Twenty materials, each under its own URL (the loader caches by URL).
	for (let i = 0; i < 20; i++) cpSync(join(root, "ktx2"), join(root, `m${i}`), { recursive: true });
	return launchBrowser().then((b) => {
		browser = b;
	});
}, 180_000);
afterAll(async () => {
	await browser?.close();
	if (root) rmSync(root, { recursive: true, force: true });
});

describe("the viewer under bad data", () => {
	it("refuses a zstd KTX2 whose level claims 2 GiB before decoding, with the heap staying small", async () => {
		const page = await appOn(sceneOf("ktx2"));
		expect(await page.evaluate(() => document.body.dataset.state)).toBe("ready");
		const before = (await page.metrics()).JSHeapUsedSize;
		const message = await page.evaluate(
			(u) =>
				window.spmmViewer.loadMaterial("bomb", u).then(
					() => "loaded",
					(e) => e.message,
				),
			url("bomb/manifest.json"),
		);
		expect(message).toContain("lobes.ktx2: level 0 declares 2147483648 bytes uncompressed");
		const after = await page.evaluate(() => ({
			heap: performance.memory.usedJSHeapSize,
			total: performance.memory.totalJSHeapSize,
		}));
		expect(after.heap - before).toBeLessThan(32 * 1024 * 1024);
		expect(after.total).toBeLessThan(256 * 1024 * 1024);
		expect(page.problems).toEqual([]);
		await page.close();
	});

	it("keeps GPU textures bounded over 20 scene loads, and material instances over 100 swaps", async () => {
		const page = await appOn(sceneOf("m0"));
		const counts = await page.evaluate(
			async (scenes) => {
				const viewer = window.spmmViewer;
				const frame = () =>
					new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
				const textures = [];
				for (const scene of scenes) {
					await viewer.loadScene(scene);
					viewer.render();
					await frame();
					textures.push(viewer.renderer.info.memory.textures);
				}
				const instances = () => [...viewer.materials.values()].reduce((n, m) => n + m.instances.size, 0);
				const swaps = [];
				for (let i = 0; i < 100; i++) {
					viewer.assignMaterial("sphere", "surface", viewer.assignments.get("sphere/surface").material, {
						scale: 1 + (i % 21) / 10,
					});
					viewer.render();
					swaps.push(instances());
				}
				return {
					textures,
					geometries: viewer.renderer.info.memory.geometries,
					swaps,
					programs: viewer.renderer.info.programs.length,
				};
			},
			Array.from({ length: 20 }, (_, i) => sceneOf(`m${i}`)),
		);
		expect(counts.textures).toHaveLength(20);
		expect(counts.textures[0]).toBeGreaterThan(0);
		expect(Math.max(...counts.textures)).toBe(counts.textures[0]); // one material's textures at a time
		expect(counts.geometries).toBeLessThanOrEqual(2);
		expect(Math.max(...counts.swaps)).toBe(1); // one slot, one instance
		// At most 2 SPMM programs, plus the accumulation's 2 (src/viewer/Accumulator.js: the running
		// mean and the display), which every scene shares.
		expect(counts.programs).toBeLessThanOrEqual(2 + 2);
		expect(page.problems).toEqual([]);
		await page.close();
	});

	it("refuses a material holding a NaN half: an error naming file, texture and index, state error", async () => {
		const page = await appOn(sceneOf("nan"));
		expect(await page.evaluate(() => document.body.dataset.state)).toBe("error");
		const shown = await page.$eval("#error", (e) => e.textContent);
		expect(shown).toContain("lobe-table.ktx2: texture lobeTable: value 1 (texel 0, channel 1) is NaN");
		expect(page.problems.filter((p) => !p.includes("lobe-table.ktx2"))).toEqual([]);
		await page.close();
	});

	it("refuses a zero light direction, in a scene and from setLights, naming the field", async () => {
		const page = await appOn(sceneOf("ktx2", { lights: [{ direction: [0, 0, 0] }] }));
		expect(await page.evaluate(() => document.body.dataset.state)).toBe("error");
		expect(await page.$eval("#error", (e) => e.textContent)).toContain(
			"field lights/0/direction: [0, 0, 0] has length 0",
		);
		const thrown = await page.evaluate(() => {
			try {
				window.spmmViewer.setLights([{ direction: [0, 0, 0] }]);
				return null;
			} catch (error) {
				return error.message;
			}
		});
		expect(thrown).toContain("setLights: field lights/0/direction");
		const scene = await page.evaluate(() => window.spmmViewer.getScene());
		// No number became null (environment null is the scene's own: none).
		expect(JSON.stringify({ ...scene, environment: undefined })).not.toContain("null");
		await page.close();
	});

	it("refuses a screenshot while the WebGL context is lost, and takes one once it is back", async () => {
		const page = await appOn(sceneOf("ktx2"));
		const result = await page.evaluate(async () => {
			const viewer = window.spmmViewer;
			const lose = viewer.renderer.getContext().getExtension("WEBGL_lose_context");
			const lost = new Promise((resolve) => viewer.addEventListener("contextlost", resolve, { once: true }));
			lose.loseContext();
			await lost;
			const refused = await viewer.screenshot().then(
				() => null,
				(e) => ({ code: e.code, message: e.message }),
			);
			// Restore from a later task: Chromium does not honour a restore asked for while the loss
			// is being dispatched.
			await new Promise((resolve) => setTimeout(resolve, 100));
			const restored = new Promise((resolve) =>
				viewer.addEventListener("contextrestored", resolve, { once: true }),
			);
			lose.restoreContext();
			await restored;
			const png = await viewer.screenshot();
			return { refused, pngBytes: png.byteLength };
		});
		expect(result.refused).toEqual({
			code: "context-lost",
			message: expect.stringContaining("context is lost"),
		});
		expect(result.pngBytes).toBeGreaterThan(100);
		expect(page.problems.filter((p) => !p.includes("CONTEXT_LOST"))).toEqual([]);
		await page.close();
	});

	it("ends a failed load in the error state, with no progress after the error", async () => {
		const page = await appOn(sceneOf("ktx2"));
		// The demo's leather (1 MB) downloads slowly while a missing material fails at once.
		await page.emulateNetworkConditions({ download: 100_000, upload: 100_000, latency: 20 });
		const outcome = await page.evaluate(async (missing) => {
			const viewer = window.spmmViewer;
			const events = [];
			viewer.addEventListener("progress", () => events.push("progress"));
			viewer.addEventListener("error", () => events.push("error"));
			const scene = {
				format: "spmm-scene",
				version: 1,
				models: [{ id: "sphere", url: "/models/sphere.glb" }],
				materials: [
					{ id: "leather", url: "/materials/leather/manifest.json" },
					{ id: "gone", url: missing },
				],
				assignments: [
					{ model: "sphere", slot: "surface", material: "leather" },
					{ model: "sphere", slot: "surface", material: "gone" },
				],
			};
			const message = await viewer.loadScene(scene).then(
				() => null,
				(e) => e.message,
			);
			await new Promise((resolve) => setTimeout(resolve, 3000)); // downloads would still be running
			return {
				message,
				after: events.slice(events.indexOf("error") + 1),
				state: document.body.dataset.state,
				status: document.getElementById("status").textContent,
			};
		}, url("no-such/manifest.json"));
		await page.emulateNetworkConditions(null);
		expect(outcome.message).toContain("no-such/manifest.json: HTTP 404");
		expect(outcome.after).toEqual([]);
		expect(outcome.state).toBe("error");
		expect(outcome.status).not.toMatch(/Loading/);
		await page.close();
	});

	it("refuses screenshots beyond the embed queue with code busy", async () => {
		const page = await openPage(browser, "/tests/e2e/embedHost.html");
		await page.evaluate(() => window.host.ready);
		const codes = await page.evaluate(async () => {
			const { host } = window;
			const ids = Array.from({ length: 7 }, (_, i) => `s${i}`);
			for (const id of ids) {
				host.post({
					protocol: "spmm-viewer",
					version: 1,
					type: "command",
					id,
					command: "screenshot",
					args: { width: 64, height: 64 },
				});
			}
			const replies = await Promise.all(ids.map((id) => host.reply(id, 60_000)));
			return replies.map((r) => (r.ok ? "ok" : r.error.code));
		});
		expect(codes.slice(0, 4)).toEqual(["ok", "ok", "ok", "ok"]);
		expect(codes.slice(4)).toEqual(["busy", "busy", "busy"]);
		await page.close();
	});
});
