import { execFileSync } from "node:child_process";
import { copyFileSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { basename, join } from "node:path";
import { PNG } from "pngjs";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { serveStatic } from "../../bench/loading/staticServer.js";
import { compressModels, QUADRANT_COLORS } from "../../scripts/models/compressModels.mjs";
import { gltfExtensionsUsed } from "../../src/viewer/gltfExtensionsUsed.js";
import { CONTENT_SECURITY_POLICY } from "../../vite.config.js";
import { launchBrowser, openPage } from "./browser.js";

// glTF decoders (issue 17; docs/models.md): Draco- and meshopt-compressed copies of the demo shoe
// render as the original does, a standard material's KTX2 (Basis Universal) texture shows its
// colours, a decoder that fails names the model and the extension, the decoders are fetched only
// for a model that needs them and their workers are shared, and all of it runs in the built app
// and in the <spmm-viewer> package under the strict CSP (vite.config.js).
const OUT = "tests/e2e/__output__/decoders";
const MODELS = join(OUT, "models"); // written by scripts/models/compressModels.mjs on each run
const SIZE = "width=240&height=180&panel=0&samples=4";
const DEMO = JSON.parse(readFileSync("public/scenes/demo.json", "utf8"));
const DECODER_FILE = /draco_decoder|draco_wasm_wrapper|basis_transcoder|\/decoders\/|Decoder-|Transcoder-/;

/**
 * The bound for "the same image" (issue 17). Quantisation (Draco: positions 14 bits, normals 10;
 * meshopt: positions 14 bits, normals 8) moves a vertex by at most ~10 µm and turns a normal by
 * under a degree, which moves silhouette pixels and shading by a little: the mean absolute
 * difference over all pixels and channels stays under MAX_MEAN_DIFFERENCE (of 255), and under
 * MAX_CHANGED_SHARE of the pixels change by more than CHANGED_BY in any channel. A control
 * (the original moved by 1 mm) must fail the same bound, so the bound can tell.
 */
const MAX_MEAN_DIFFERENCE = 0.5;
const CHANGED_BY = 24;
const MAX_CHANGED_SHARE = 0.002;

/** {mean, changedShare} of two PNGs of the same size. */
function imageDifference(a, b) {
	const x = PNG.sync.read(a);
	const y = PNG.sync.read(b);
	expect([x.width, x.height]).toEqual([y.width, y.height]);
	let sum = 0;
	let changed = 0;
	for (let i = 0; i < x.data.length; i += 4) {
		let most = 0;
		for (let c = 0; c < 3; c++) {
			const d = Math.abs(x.data[i + c] - y.data[i + c]);
			sum += d;
			most = Math.max(most, d);
		}
		if (most > CHANGED_BY) changed++;
	}
	const pixels = x.width * x.height;
	return { mean: sum / (3 * pixels), changedShare: changed / pixels };
}

const withinBound = ({ mean, changedShare }) =>
	mean <= MAX_MEAN_DIFFERENCE && changedShare <= MAX_CHANGED_SHARE;

/** The demo scene (public/scenes/demo.json) with its shoe from `url`, relative to the scene. */
function demoWith(url) {
	return { ...DEMO, models: [{ id: "shoe", url }] };
}

/** The poster (a KTX2-textured square) alone, straight on, lit from the front. */
function posterScene(url) {
	return {
		format: "spmm-scene",
		version: 2,
		name: "KTX2 poster",
		background: "#808080",
		models: [{ id: "poster", url }],
		materials: [],
		assignments: [],
		lights: [{ direction: [0, 0, 1], color: [1, 1, 1], intensity: 2 }],
		camera: { position: [0, 0.1, 0.5], target: [0, 0.1, 0], fovDeg: 30 },
	};
}

/** Loads `scene` (its URLs relative to `baseUrl`, default the page) in the page's viewer; a PNG of it. */
async function render(page, scene, baseUrl) {
	const bytes = await page.evaluate(
		async (s, base) => {
			await window.spmmViewer.loadScene(s, { baseUrl: base ?? location.href });
			return Array.from(await window.spmmViewer.screenshot());
		},
		scene,
		baseUrl,
	);
	return Buffer.from(bytes);
}

/** A PNG of what the page's viewer shows. */
async function shot(page) {
	return Buffer.from(await page.evaluate(async () => Array.from(await window.spmmViewer.screenshot())));
}

/**
 * Replaces the page's shoe `from` by the model at `url` as `to`, with the demo's materials on its
 * slots; a PNG of it. The new model takes the materials before the old one goes, so their
 * shaders are not compiled again (a scene load would: tens of seconds on SwiftShader).
 */
async function swapShoe(page, from, to, url, position) {
	await page.evaluate(
		async (from, to, url, position, assignments) => {
			const viewer = window.spmmViewer;
			await viewer.loadModel({
				id: to,
				url: new URL(url, location.href).href,
				...(position ? { position } : {}),
			});
			for (const a of assignments) viewer.assignMaterial(to, a.slot, a.material);
			viewer.removeModel(from);
		},
		from,
		to,
		url,
		position,
		DEMO.assignments,
	);
	return shot(page);
}

/** The poster's map as the page's viewer has it. */
function posterTexture(page) {
	return page.evaluate(() => {
		let map = null;
		window.spmmViewer.models.get("poster").root.traverse((o) => {
			if (o.isMesh) map = o.material.map;
		});
		return map && { mimeType: map.userData.mimeType, compressed: map.isCompressedTexture === true };
	});
}

/** The RGB of the pixel at (x, y) as a share of the width and height. */
function pixelAt(png, x, y) {
	const image = PNG.sync.read(png);
	const i = 4 * (Math.round(y * image.height) * image.width + Math.round(x * image.width));
	return [image.data[i], image.data[i + 1], image.data[i + 2]];
}

/** The poster's four quadrants show their colours: the texel's largest channels stay largest. */
function expectQuadrants(png) {
	// The poster covers the middle 0.2 m of the 0.27 m the camera sees: quadrant centres at ±0.05 m.
	const at = {
		topLeft: [0.35, 0.31],
		topRight: [0.65, 0.31],
		bottomLeft: [0.35, 0.69],
		bottomRight: [0.65, 0.69],
	};
	for (const [key, [x, y]] of Object.entries(at)) {
		const seen = pixelAt(png, x, y);
		const want = QUADRANT_COLORS[key];
		const order = (rgb) => [0, 1, 2].sort((a, b) => rgb[b] - rgb[a]);
		// The lit, tone-mapped colour keeps the texel's order of channels, clearly apart.
		expect({ key, order: order(seen) }).toEqual({ key, order: order(want) });
		const sorted = [...seen].sort((a, b) => b - a);
		expect(sorted[0] - sorted[2], `${key}: ${seen}`).toBeGreaterThan(60);
	}
}

let files;
beforeAll(async () => {
	files = await compressModels(MODELS);
});

describe("glTF decoders on the dev server", () => {
	let browser;
	let page;
	const requests = [];
	const workers = [];
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openPage(browser, `/?${SIZE}`);
		page.on("request", (r) => requests.push(r.url()));
		page.on("workercreated", (w) => workers.push(w.url()));
		await page.waitForFunction(() => document.body.dataset.state !== "loading", { timeout: 120_000 });
	});
	afterAll(() => browser?.close());

	it("writes fixtures that use the extensions", () => {
		// A copy: a small file's Buffer is a view into a shared pool.
		const used = (file) => gltfExtensionsUsed(new Uint8Array(readFileSync(file)).buffer);
		expect(used("public/models/shoe.glb")).toEqual([]);
		expect(used(files.draco)).toContain("KHR_draco_mesh_compression");
		expect(used(files.meshopt)).toContain("EXT_meshopt_compression");
		expect(used(files.ktx2)).toContain("KHR_texture_basisu");
		// Compressed indeed: the shoe is 281 kB.
		expect(readFileSync(files.draco).byteLength).toBeLessThan(120_000);
		expect(readFileSync(files.meshopt).byteLength).toBeLessThan(150_000);
	});

	it("renders the Draco and the meshopt shoe as the original, and fetches decoders only for them", async () => {
		expect(await page.evaluate(() => document.body.dataset.state)).toBe("ready");
		const original = await shot(page);
		// The demo (no compressed model) fetched no decoder: they are not in the first load.
		expect(requests.filter((url) => DECODER_FILE.test(url))).toEqual([]);
		const image = PNG.sync.read(original);
		expect(Math.abs(image.data[4 * (90 * 240 + 120)] - image.data[0])).toBeGreaterThan(10); // the shoe

		let shown = "shoe";
		const swap = async (id, url, position) => {
			const png = await swapShoe(page, shown, id, url, position);
			shown = id;
			return png;
		};
		const moved = imageDifference(original, await swap("moved", "/models/shoe.glb", [0.001, 0, 0]));
		console.log(`the shoe moved by 1 mm against the original: ${JSON.stringify(moved)}`);
		expect(withinBound(moved)).toBe(false);

		for (const name of ["draco", "meshopt"]) {
			const png = await swap(name, `/${files[name]}`);
			const difference = imageDifference(original, png);
			console.log(`the ${name} shoe against the original: ${JSON.stringify(difference)}`);
			if (!withinBound(difference)) writeFileSync(join(OUT, `shoe-${name}.actual.png`), png);
			expect(difference.mean).toBeLessThanOrEqual(MAX_MEAN_DIFFERENCE);
			expect(difference.changedShare).toBeLessThanOrEqual(MAX_CHANGED_SHARE);
		}
		expect(requests.some((url) => /draco_decoder\.wasm/.test(url))).toBe(true);
		expect(page.problems).toEqual([]);
	});

	it("shows a standard material's KTX2 (Basis Universal) texture", async () => {
		const shot = await render(page, posterScene(`/${files.ktx2}`));
		writeFileSync(join(OUT, "poster-ktx2.png"), shot);
		expect(await posterTexture(page)).toMatchObject({ mimeType: "image/ktx2" });
		expectQuadrants(shot);
		expect(requests.some((url) => /basis_transcoder\.wasm/.test(url))).toBe(true);
		expect(page.problems).toEqual([]);
	});

	it("names the model and the extension when a decoder fails", async () => {
		// The Draco copy with its first compressed primitive's "DRACO" signature overwritten.
		const bytes = new Uint8Array(readFileSync(files.draco));
		const view = new DataView(bytes.buffer);
		const jsonLength = view.getUint32(12, true);
		const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
		const bufferView =
			json.bufferViews[json.meshes[0].primitives[0].extensions.KHR_draco_mesh_compression.bufferView];
		const bin = 20 + jsonLength + 8; // the BIN chunk's data
		bytes.fill(0, bin + (bufferView.byteOffset ?? 0), bin + (bufferView.byteOffset ?? 0) + 5);
		const broken = join(MODELS, "shoe-draco-broken.glb");
		writeFileSync(broken, bytes);
		const message = await page.evaluate(async (url) => {
			try {
				await window.spmmViewer.loadModel({ id: "broken", url: new URL(url, location.href).href });
				return "loaded";
			} catch (error) {
				return error.message;
			}
		}, `/${broken}`);
		expect(message).toContain("shoe-draco-broken.glb");
		expect(message).toContain("KHR_draco_mesh_compression: the Draco decoder failed");
	});

	it("shares its decoders' workers between models", async () => {
		// Draco and Basis have at most 2 workers each (src/viewer/decoders/), whatever the models.
		const before = workers.length;
		expect(before).toBeGreaterThan(0);
		expect(before).toBeLessThanOrEqual(4);
		await page.evaluate(async (url) => {
			await window.spmmViewer.loadModel({ id: "again", url: new URL(url, location.href).href });
		}, `/${files.draco}`);
		expect(workers.length).toBe(before);
	});
});

describe("glTF decoders in the built app, under its CSP", () => {
	const DIST = join(OUT, "dist");
	let server;
	let browser;
	beforeAll(async () => {
		execFileSync("node_modules/.bin/vite", [
			"build",
			"--outDir",
			DIST,
			"--emptyOutDir",
			"--logLevel",
			"error",
		]);
		// The compressed models and their scenes, as a site of its own would add them.
		for (const file of Object.values(files)) copyFileSync(file, join(DIST, "models", basename(file)));
		mkdirSync(join(DIST, "scenes"), { recursive: true });
		const scenes = {
			draco: demoWith("../models/shoe-draco.glb"),
			ktx2: posterScene("../models/poster-ktx2.glb"),
		};
		// The <spmm-viewer> package (decoders inlined as data: URLs) on a page of its own under the
		// same CSP, showing the Draco shoe (out of view) and the poster with their glTF materials.
		execFileSync("node_modules/.bin/vite", [
			"build",
			"--config",
			"vite.element.config.js",
			"--outDir",
			join(DIST, "element"),
			"--emptyOutDir",
			"--logLevel",
			"error",
		]);
		scenes.both = {
			...posterScene("../models/poster-ktx2.glb"),
			models: [
				{ id: "shoe", url: "../models/shoe-draco.glb", position: [0.5, 0, 0] },
				{ id: "poster", url: "../models/poster-ktx2.glb" },
			],
		};
		writeFileSync(
			join(DIST, "element-decoders.html"),
			`<!doctype html><html lang="en"><head><meta http-equiv="Content-Security-Policy" content="${CONTENT_SECURITY_POLICY}" />` +
				`<meta charset="utf-8" /><title>decoders</title><link rel="icon" href="data:," />` +
				`<link rel="stylesheet" href="element-decoders.css" /><script type="module" src="element/spmm-viewer.js"></script>` +
				`</head><body><spmm-viewer src="scenes/decoders-both.json"></spmm-viewer></body></html>`,
		);
		writeFileSync(join(DIST, "element-decoders.css"), "spmm-viewer { width: 240px; height: 180px; }\n");
		for (const [name, scene] of Object.entries(scenes))
			writeFileSync(join(DIST, "scenes", `decoders-${name}.json`), JSON.stringify(scene));
		server = await serveStatic(DIST);
		browser = await launchBrowser();
	});
	afterAll(async () => {
		await browser?.close();
		await server?.close();
	});

	it("loads the Draco, meshopt and KTX2 models with no CSP violation or console error", async () => {
		const page = await browser.newPage();
		const requests = [];
		const problems = [];
		page.on("request", (r) => requests.push(r.url()));
		page.on("console", (m) => m.type() === "error" && problems.push(m.text()));
		page.on("pageerror", (e) => problems.push(e.message));
		await page.evaluateOnNewDocument(() => {
			document.addEventListener("securitypolicyviolation", (e) =>
				console.error(`CSP violation: ${e.violatedDirective} ${e.blockedURI}`),
			);
		});
		await page.goto(`${server.origin}/index.html?scene=scenes/decoders-draco.json&${SIZE}`);
		await page.waitForFunction(() => document.body.dataset.state !== "loading", { timeout: 120_000 });
		const error = await page.$eval("#error", (e) => e.textContent);
		expect(await page.evaluate(() => document.body.dataset.state), error).toBe("ready");
		const csp = await page.$eval('meta[http-equiv="Content-Security-Policy"]', (m) => m.content);
		expect(csp).toContain("script-src 'self' 'wasm-unsafe-eval'");
		// The built app ships the decoder, with a hashed name, and fetched it from its own folder.
		expect(requests.some((url) => /\/assets\/draco_decoder-[\w-]+\.wasm$/.test(url))).toBe(true);
		const outside = requests.filter((url) => !/^(data|blob):/.test(url) && !url.startsWith(server.origin));
		expect(outside).toEqual([]);

		const load = async (name) => {
			const url = `${server.origin}/scenes/decoders-${name}.json`;
			return render(page, JSON.parse(readFileSync(join(DIST, "scenes", `decoders-${name}.json`))), url);
		};
		await swapShoe(page, "shoe", "meshopt", "models/shoe-meshopt.glb");
		expectQuadrants(await load("ktx2"));
		expect(requests.some((url) => /\/assets\/basis_transcoder-[\w-]+\.wasm$/.test(url))).toBe(true);
		expect(problems).toEqual([]);
		await page.close();
	}, 240_000);

	it("loads them in the <spmm-viewer> package too, under the same CSP", async () => {
		const page = await browser.newPage();
		const problems = [];
		page.on("console", (m) => m.type() === "error" && problems.push(m.text()));
		page.on("pageerror", (e) => problems.push(e.message));
		await page.evaluateOnNewDocument(() => {
			window.events = [];
			for (const type of ["load", "error"])
				document.addEventListener(
					type,
					(e) => e.target.localName === "spmm-viewer" && window.events.push(type),
					true,
				);
			document.addEventListener("securitypolicyviolation", (e) =>
				console.error(`CSP violation: ${e.violatedDirective} ${e.blockedURI}`),
			);
		});
		await page.goto(`${server.origin}/element-decoders.html`);
		await page.waitForFunction(() => window.events.length > 0, { timeout: 120_000 });
		expect(await page.evaluate(() => window.events)).toEqual(["load"]);
		const png = await page.evaluate(async () =>
			Array.from(await document.querySelector("spmm-viewer").viewer.screenshot()),
		);
		expectQuadrants(Buffer.from(png));
		expect(problems).toEqual([]);
		await page.close();
	});
});
