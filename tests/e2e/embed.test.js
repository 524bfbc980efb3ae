import { existsSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { PNG } from "pngjs";
import { afterAll, beforeAll, describe, expect, inject, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// embed.html driven by a partner page in another frame (docs/embedding.md): the ready handshake,
// every command with its reply, events, the screenshot bytes, malformed messages, a page of another
// origin (localhost against 127.0.0.1: the same server, another origin), and wheel events that
// scroll the host until the frame has focus.
//
// Assets: the demo shoe (public/models/shoe.glb) or sphere, else a sphere the host page builds,
// written under tests/e2e/__output__/embed/; the materials of public/materials; the demo scene when
// all it refers to is there, else a scene written there too.
const OUTPUT = "tests/e2e/__output__/embed";
const COMMANDS = [
	"loadScene",
	"loadModel",
	"loadMaterial",
	"assignMaterial",
	"setCamera",
	"setLights",
	"setLighting",
	"setQuality",
	"setKnobs",
	"setSamples",
	"editMaterial",
	"screenshot",
	"getStats",
	"getScene",
	"getCamera",
	"getMaterialList",
	"setBackground",
	"removeModel",
	"addHotspot",
	"removeHotspot",
];
const MISSING = "no-such"; // in the URLs the tests fail to load on purpose

const send = (page, command, args, options) =>
	page.evaluate((c, a, o) => window.host.send(c, a, o), command, args, options);

/** The viewer's frame of a host page, once its window.spmm is there. */
async function viewerFrame(page) {
	const frame = await page.waitForFrame((f) => new URL(f.url()).pathname === "/embed.html", {
		timeout: 30_000,
	});
	await frame.waitForFunction(() => window.spmm, { timeout: 60_000 });
	return frame;
}

/**
 * Chromium reports every HEAD fetch to puppeteer as failed with net::ERR_ABORTED although it
 * answers 200. Those are not problems: page.heads lists them so that the checks can leave them out.
 */
function watchHeads(page) {
	page.heads = new Set();
	page.on("requestfailed", (request) => {
		if (request.method() === "HEAD" && request.failure()?.errorText === "net::ERR_ABORTED") {
			page.heads.add(`request failed: ${request.url()}`);
		}
	});
}

const realProblems = (page) =>
	page.problems.filter(
		(p) =>
			!page.heads.has(p) &&
			// Chromium logs a fetch that failed on purpose as a console error without its URL.
			!p.includes(MISSING) &&
			!p.includes("CONTEXT_LOST") && // the context loss above, on purpose
			!p.includes("the server responded with a status of 404"),
	);

function decodePng(reply) {
	const bytes = Buffer.from(reply.result.bytes.base64, "base64");
	return { bytes, image: PNG.sync.read(bytes) };
}

/** The standard deviation of the red channel: 0 for a picture of one colour. */
function spread(image) {
	let sum = 0;
	let sum2 = 0;
	const n = image.width * image.height;
	for (let i = 0; i < n; i++) {
		sum += image.data[4 * i];
		sum2 += image.data[4 * i] ** 2;
	}
	return Math.sqrt(sum2 / n - (sum / n) ** 2);
}

describe("embed.html and its postMessage protocol", () => {
	const base = new URL(inject("baseUrl"));
	const other = new URL(base);
	other.hostname = "localhost";
	let browser;
	let page;
	let frame;
	let ready;
	const assets = {};

	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openPage(browser, "/tests/e2e/embedHost.html");
		watchHeads(page);
		ready = await page.evaluate(() => window.host.ready);
		frame = await viewerFrame(page);

		const materials = ["demo-weave", "wool-knit", "denim", "leather", "corduroy"].filter((m) =>
			existsSync(`public/materials/${m}/manifest.json`),
		);
		assets.materials = materials.map((m) => ({ id: m, url: `/materials/${m}/manifest.json` }));
		const model = ["shoe", "sphere"].find((m) => existsSync(`public/models/${m}.glb`));
		if (model) {
			assets.modelUrl = `/models/${model}.glb`;
		} else {
			mkdirSync(OUTPUT, { recursive: true });
			const glb = await page.evaluate(async () => window.host.portable(await window.host.sphereGlb()));
			writeFileSync(`${OUTPUT}/sphere.glb`, Buffer.from(glb.base64, "base64"));
			assets.modelUrl = `/${OUTPUT}/sphere.glb`;
		}
	});
	afterAll(() => browser?.close());

	it("posts ready to its parent, at the parent's origin, with the commands", () => {
		expect(ready.origin).toBe(base.origin);
		// Version 2's ready (issue 17): it reads version 1's commands, which this file sends.
		expect(ready.message).toEqual({
			protocol: "spmm-viewer",
			version: 2,
			type: "ready",
			versions: [1, 2],
			commands: COMMANDS,
		});
	});

	it("loads materials by URL and a model by URL and from transferred bytes", async () => {
		for (const m of assets.materials.slice(0, 2)) {
			const reply = await send(page, "loadMaterial", { ...m, tint: [1, 0.95, 0.9] });
			expect(reply).toMatchObject({ protocol: "spmm-viewer", version: 1, type: "reply", ok: true });
			expect(reply.result).toMatchObject({ id: m.id, name: expect.any(String) });
			expect(reply.result.physicalSize.widthMm).toBeGreaterThan(0);
		}
		const byUrl = await send(page, "loadModel", { id: "byUrl", url: assets.modelUrl, position: [0, 0, 0] });
		expect(byUrl.ok).toBe(true);
		expect(byUrl.result.slots.length).toBeGreaterThan(0);
		assets.slots = byUrl.result.slots;

		const byBytes = await page.evaluate(async (url) => {
			const bytes = await (await fetch(url)).arrayBuffer();
			const size = bytes.byteLength;
			const reply = await window.host.send(
				"loadModel",
				{ id: "byBytes", bytes, position: [0.2, 0, 0] },
				{ transfer: [bytes] },
			);
			return { reply, size, after: bytes.byteLength };
		}, assets.modelUrl);
		expect(byBytes.size).toBeGreaterThan(0);
		expect(byBytes.after).toBe(0); // moved to the frame, not copied
		expect(byBytes.reply.ok).toBe(true);
		expect(byBytes.reply.result).toEqual({ id: "byBytes", slots: assets.slots });
	});

	it("assigns materials, sets camera, lights and quality, edits a material; getScene shows each", async () => {
		const [first, second] = assets.materials;
		const slot = assets.slots[0];
		const assign = await send(page, "assignMaterial", { model: "byUrl", slot, material: first.id, scale: 3 });
		expect(assign.result).toEqual({ model: "byUrl", slot, material: first.id, scale: 3 });
		expect((await send(page, "assignMaterial", { model: "byBytes", slot, material: second.id })).ok).toBe(
			true,
		);

		const camera = { position: [0.1, 0.25, 0.45], target: [0.1, 0.04, 0], fovDeg: 35 };
		expect((await send(page, "setCamera", camera)).result).toEqual(camera);
		const lights = [
			{ direction: [0.4, 0.9, 0.6], color: [1, 0.9, 0.8], intensity: 3 },
			{ direction: [-0.7, 0.3, 0.2], color: [0.5, 0.6, 1], intensity: 1 },
		];
		expect((await send(page, "setLights", { lights })).result).toEqual(lights);
		expect((await send(page, "setQuality", { quality: "balanced" })).result).toEqual({
			quality: "balanced",
			knobs: {},
		});
		expect((await send(page, "setKnobs", { maxLobes: 2 })).result).toEqual({ knobs: { maxLobes: 2 } });
		const knobs = await send(page, "setKnobs", { material: second.id, residual: "mean" });
		expect(knobs.result).toEqual({ material: second.id, knobs: { residual: "mean" } });
		const compiled = await frame.evaluate((id) => window.spmmViewer.effectiveKnobs(id), second.id);
		expect(compiled).toMatchObject({ maxLobes: 2, residual: "mean", lpcaComponents: 0 });
		const edit = await send(page, "editMaterial", {
			id: first.id,
			roughnessScale: 1.4,
			residualStrength: 0.5,
		});
		expect(edit.result).toEqual({
			id: first.id,
			tint: [1, 0.95, 0.9],
			roughnessScale: 1.4,
			residualStrength: 0.5,
		});

		const scene = (await send(page, "getScene")).result;
		expect(scene).toMatchObject({
			format: "spmm-scene",
			version: 2,
			camera,
			lights,
			quality: "balanced",
			knobs: { maxLobes: 2 },
		});
		expect(scene.materials.find((m) => m.id === second.id).knobs).toEqual({ residual: "mean" });
		expect(scene.models.map((m) => m.id)).toEqual(["byUrl", "byBytes"]);
		expect(scene.materials.find((m) => m.id === first.id)).toMatchObject({ roughnessScale: 1.4 });
		expect(scene.assignments).toEqual([
			{ model: "byUrl", slot, material: first.id, scale: 3 },
			{ model: "byBytes", slot, material: second.id },
		]);
	});

	it("sets the samples per pixel and the frame budget; the accumulation converges to them", async () => {
		const reply = await send(page, "setSamples", { samples: 3, frameBudgetMs: 40 });
		expect(reply.result).toEqual({ samples: 3, frameBudgetMs: 40 });
		await frame.waitForFunction(() => window.spmmViewer.getStats().mode === "converged", { timeout: 60_000 });
		const { result } = await send(page, "getStats");
		expect(result).toMatchObject({ samples: 3, targetSamples: 3, frameBudgetMs: 40, renderScale: 1 });
		expect((await send(page, "getScene")).result).toMatchObject({ samples: 3, frameBudgetMs: 40 });
		const bad = await send(page, "setSamples", { samples: 5000 });
		expect(bad).toMatchObject({ ok: false, error: { code: "bad-args" } });
	});

	it("sets the lighting of issue 15: environment, background, exposure, tone mapping, contact shadow", async () => {
		const lighting = {
			environment: { intensity: 1.5, rotationDeg: 45, lights: 8, sampling: "median-cut" },
			background: "transparent",
			exposure: 1.25,
			toneMapping: "agx",
			shadow: { intensity: 0.6, softness: 0.5 },
		};
		const reply = await send(page, "setLighting", lighting);
		expect(reply).toMatchObject({ ok: true, result: lighting });
		expect((await send(page, "getStats")).result.environment).toMatchObject({ lights: 8, width: 1024 });
		expect((await send(page, "getScene")).result).toMatchObject(lighting);
		const bad = await send(page, "setLighting", {
			environment: { url: "/tests/e2e/fixtures/environments/nan.exr" },
		});
		expect(bad).toMatchObject({
			ok: false,
			error: { code: "failed", message: expect.stringMatching(/nan\.exr: .*NaN/) },
		});
		expect((await send(page, "getStats")).result.environment).toMatchObject({ width: 1024, height: 512 });
		const off = await send(page, "setLighting", {
			environment: null,
			background: "#20242a",
			toneMapping: "neutral",
			exposure: 1,
			shadow: { intensity: 0, softness: 1 },
		});
		expect(off.result).toMatchObject({ environment: null, background: "#20242a" });
		expect((await send(page, "setLighting", { exposure: 0 })).error.code).toBe("bad-args");
	});

	it("takes a screenshot: PNG bytes of the asked size in an ArrayBuffer, not one colour", async () => {
		const reply = await send(page, "screenshot", { width: 128, height: 96 });
		expect(reply.ok).toBe(true);
		expect(reply.result).toMatchObject({ mimeType: "image/png", width: 128, height: 96, samples: 3 });
		expect(reply.result.bytes.arrayBuffer).toBeGreaterThan(100); // came as an ArrayBuffer
		const { bytes, image } = decodePng(reply);
		mkdirSync(OUTPUT, { recursive: true });
		writeFileSync(`${OUTPUT}/screenshot.png`, bytes); // to look at; not compared with a golden
		expect([...bytes.subarray(0, 8)]).toEqual([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
		expect([image.width, image.height]).toEqual([128, 96]);
		expect(spread(image)).toBeGreaterThan(5);
		// The frame keeps its own size.
		expect((await send(page, "getScene")).result.canvas).toEqual({ width: 160, height: 120 });
	});

	it("takes a screenshot of the samples asked for: the same bytes twice, and not those of one sample", async () => {
		const shots = [];
		for (const samples of [4, 4, 1]) {
			const reply = await send(page, "screenshot", { width: 96, height: 72, samples });
			expect(reply.result).toMatchObject({ width: 96, height: 72, samples });
			shots.push(decodePng(reply).bytes);
		}
		expect(shots[1].equals(shots[0])).toBe(true);
		expect(shots[2].equals(shots[0])).toBe(false);
		const bad = await send(page, "screenshot", { samples: 0 });
		expect(bad).toMatchObject({ ok: false, error: { code: "bad-args" } });
	});

	it("reports stats", async () => {
		const { result } = await send(page, "getStats");
		expect(result).toMatchObject({ models: 2, lights: 2 });
		expect(result.materials).toBeGreaterThanOrEqual(2);
		expect(result.triangles).toBeGreaterThan(100);
		expect(result.bytesLoaded).toBeGreaterThan(1000);
	});

	it("loads a scene from a document and from a URL, with progress and loaded events", async () => {
		const before = await page.evaluate(() => window.host.received.length);
		const document = {
			format: "spmm-scene",
			version: 1,
			name: "from a message",
			models: [{ id: "m", url: assets.modelUrl }],
			materials: assets.materials,
			assignments: assets.slots.map((slot, i) => ({
				model: "m",
				slot,
				material: assets.materials[i % assets.materials.length].id,
			})),
			quality: "fast",
		};
		const fromDocument = await send(page, "loadScene", { scene: document });
		expect(fromDocument.ok).toBe(true);
		const used = [...new Set(document.assignments.map((a) => a.material))]; // only those are fetched
		expect(fromDocument.result.materials.sort()).toEqual(used.sort());
		expect(fromDocument.result).toMatchObject({
			name: "from a message",
			models: [{ id: "m", slots: assets.slots }],
		});
		expect((await send(page, "getScene")).result).toMatchObject({ name: "from a message", quality: "fast" });

		// The demo scene when all it needs is there, else the same scene as above from a file.
		const demo = JSON.parse(readFileSync("public/scenes/demo.json", "utf8"));
		const complete = [...demo.models, ...demo.materials].every((m) =>
			existsSync(new URL(m.url, "file:///public/scenes/").pathname.slice(1)),
		);
		let sceneUrl = "/scenes/demo.json";
		if (!complete) {
			mkdirSync(OUTPUT, { recursive: true });
			writeFileSync(`${OUTPUT}/scene.json`, JSON.stringify({ ...document, name: "from a file" }));
			sceneUrl = `/${OUTPUT}/scene.json`;
		}
		const fromUrl = await send(page, "loadScene", { url: sceneUrl });
		expect(fromUrl.ok).toBe(true);
		expect(fromUrl.result.models.length).toBe(1);
		const events = await page.evaluate((n) => window.host.received.slice(n), before);
		const loaded = events.filter((m) => m.type === "event" && m.event === "loaded");
		expect(loaded).toHaveLength(2);
		expect(loaded[0].origin).toBe(base.origin);
		const progress = events.filter((m) => m.event === "progress");
		expect(progress.length).toBeGreaterThan(0);
		expect(progress[0].detail).toMatchObject({ loaded: expect.any(Number) });
	});

	it("answers malformed messages with error codes, ignores those without an id, and changes nothing", async () => {
		const scene = (await send(page, "getScene")).result;
		const results = await page.evaluate(async () => {
			const { host } = window;
			const envelope = { protocol: "spmm-viewer", version: 1, type: "command" };
			const cases = {
				protocol: { ...envelope, protocol: "other", id: "m1", command: "getStats" },
				version: { ...envelope, version: 3, id: "m2", command: "getStats" },
				type: { ...envelope, type: "query", id: "m3", command: "getStats" },
				unknown: { ...envelope, id: "m4", command: "eval", args: {} },
				args: { ...envelope, id: "m5", command: "setCamera", args: { fovDeg: 1000 } },
				types: { ...envelope, id: "m6", command: "setLights", args: { lights: "bright" } },
				markup: {
					...envelope,
					id: "m7",
					command: "loadModel",
					args: { id: "<img src=x onerror=alert(1)>", url: "a.glb" },
				},
			};
			for (const message of Object.values(cases)) host.post(message);
			const big = new ArrayBuffer(64 * 1024 * 1024 + 1);
			host.post({ ...envelope, id: "m8", command: "loadModel", args: { id: "big", bytes: big } }, [big]);
			// Without an id nothing can answer: these are dropped.
			host.post({ ...envelope, command: "setCamera", args: { fovDeg: 90 } });
			host.post({ ...envelope, id: { nested: 1 }, command: "setQuality", args: { quality: "lobes" } });
			host.post("not an object");
			const replies = {};
			for (const [name, i] of [...Object.keys(cases), "big"].map((n, i) => [n, i + 1])) {
				replies[name] = await host.reply(`m${i}`, 30_000);
			}
			return replies;
		});
		const codes = Object.fromEntries(Object.entries(results).map(([k, r]) => [k, r?.error?.code]));
		expect(codes).toEqual({
			protocol: "bad-message",
			version: "bad-message",
			type: "bad-message",
			unknown: "unknown-command",
			args: "bad-args",
			types: "bad-args",
			markup: "bad-args",
			big: "bad-args",
		});
		for (const [name, reply] of Object.entries(results)) {
			// In the command's version; one of an unknown version in the viewer's (issue 17).
			const version = name === "version" ? 2 : 1;
			expect(reply).toMatchObject({ protocol: "spmm-viewer", version, type: "reply", ok: false });
			expect(reply.error.message).toEqual(expect.any(String));
		}
		expect(results.big.error.message).toContain("at most 67108864");
		expect(results.version.error.message).toContain("field version: 3 is not supported");

		// Commands that fail: unknown model, a material that is not there (and so an error event).
		const failed = await send(page, "assignMaterial", { model: "nobody", slot: "x", material: "weave" });
		expect(failed.error).toEqual({ code: "failed", message: "assignMaterial: no model nobody" });
		const noMaterial = await send(page, "loadMaterial", {
			id: "gone",
			url: `/materials/${MISSING}/manifest.json`,
		});
		expect(noMaterial.error.code).toBe("failed");
		const noScene = await send(page, "loadScene", { url: `/scenes/${MISSING}.json` });
		expect(noScene.error).toMatchObject({ code: "failed", message: expect.stringContaining("HTTP 404") });
		const errors = await page.evaluate(() => window.host.received.filter((m) => m.event === "error"));
		expect(errors.at(-1).detail.message).toContain("HTTP 404");

		await new Promise((resolve) => setTimeout(resolve, 500)); // time for anything dropped to act
		expect((await send(page, "getScene")).result).toEqual(scene);
		expect(await frame.evaluate(() => document.body.innerHTML.includes("<img"))).toBe(false);
	});

	it("a page of another origin gets no ready and no reply and changes nothing; one allowed by origins= does", async () => {
		const viewer = (origins) => `${base.origin}/embed.html?origins=${encodeURIComponent(origins)}`;
		const hostAt = (origins) =>
			`${other.origin}/tests/e2e/embedHost.html?viewer=${encodeURIComponent(viewer(origins))}`;

		// Allowed: the frame of 127.0.0.1 lists the host of localhost.
		const allowed = await openPage(browser, hostAt(other.origin));
		const allowedReady = await allowed.evaluate(() => window.host.ready);
		expect(allowedReady.origin).toBe(base.origin);
		const stats = await send(allowed, "getStats");
		expect(stats).toMatchObject({ ok: true, result: { models: 0 } });
		await allowed.close();

		// Not allowed: the frame lists only its own origin.
		const stranger = await openPage(browser, hostAt(base.origin));
		watchHeads(stranger);
		const strangerFrame = await viewerFrame(stranger);
		const before = await strangerFrame.evaluate(() => window.spmm.getScene());
		const replies = await stranger.evaluate(async () => {
			const { host } = window;
			const noReady = await Promise.race([host.ready, new Promise((r) => setTimeout(() => r(null), 1000))]);
			const answers = await Promise.all([
				host.send("setCamera", { fovDeg: 90, position: [1, 1, 1] }, { timeoutMs: 3000 }),
				host.send("setQuality", { quality: "lobes" }, { timeoutMs: 3000 }),
				host.send("getScene", {}, { timeoutMs: 3000 }),
				host.send("eval", {}, { timeoutMs: 3000 }), // not even an error reply
			]);
			return { noReady, answers, received: host.received };
		});
		expect(replies).toEqual({ noReady: null, answers: [null, null, null, null], received: [] });
		expect(await strangerFrame.evaluate(() => window.spmm.getScene())).toEqual(before);
		expect(realProblems(stranger)).toEqual([]);
		await stranger.close();
	});

	it("leaves the wheel to the host page until the frame has focus, then zooms", async () => {
		const distance = () =>
			frame.evaluate(() => {
				const { camera, controls } = window.spmmViewer;
				return camera.position.distanceTo(controls.target);
			});
		await page.evaluate(() => window.scrollTo(0, 0));
		await page.evaluate(() => document.activeElement?.blur?.());
		const start = await distance();
		await page.mouse.move(80, 60);
		await page.mouse.wheel({ deltaY: 200 });
		await expect.poll(() => page.evaluate(() => window.scrollY), { timeout: 10_000 }).toBeGreaterThan(0);
		expect(await distance()).toBeCloseTo(start, 9);

		await page.evaluate(() => window.scrollTo(0, 0));
		await page.mouse.click(80, 60);
		await expect.poll(() => frame.evaluate(() => document.body.hasAttribute("data-focused"))).toBe(true);
		await page.mouse.wheel({ deltaY: 200 });
		await expect.poll(distance, { timeout: 10_000 }).toBeGreaterThan(start * 1.01);
		expect(await page.evaluate(() => window.scrollY)).toBe(0);
	});

	it("offers the same functions and checks as window.spmm", async () => {
		const result = await frame.evaluate(async () => {
			const { spmm } = window;
			const bad = await spmm.setCamera({ fovDeg: 1000 }).catch((error) => error.code);
			const shot = await spmm.screenshot({ width: 64, height: 48 });
			return {
				names: Object.keys(spmm),
				frozen: Object.isFrozen(spmm),
				bad,
				shot: { width: shot.width, height: shot.height, isBuffer: shot.bytes instanceof ArrayBuffer },
			};
		});
		expect(result).toEqual({
			names: COMMANDS,
			frozen: true,
			bad: "bad-args",
			shot: { width: 64, height: 48, isBuffer: true },
		});
	});

	it("tells the parent when the WebGL context is lost and restored", async () => {
		const before = await page.evaluate(() => window.host.received.length);
		await frame.evaluate(async () => {
			const viewer = window.spmmViewer;
			const lose = viewer.renderer.getContext().getExtension("WEBGL_lose_context");
			const lost = new Promise((resolve) => viewer.addEventListener("contextlost", resolve, { once: true }));
			lose.loseContext();
			await lost;
			await new Promise((resolve) => setTimeout(resolve, 0)); // restoring is allowed once the loss is handled
			const back = new Promise((resolve) =>
				viewer.addEventListener("contextrestored", resolve, { once: true }),
			);
			lose.restoreContext();
			await back;
		});
		const events = () =>
			page.evaluate((n) => window.host.received.slice(n).map((m) => `${m.type} ${m.event}`), before);
		await expect.poll(events, { timeout: 30_000 }).toEqual(["event contextlost", "event contextrestored"]);
		expect((await send(page, "getStats")).ok).toBe(true);
	});

	it("logs no console error other than the loads that fail on purpose", () => {
		expect(realProblems(page)).toEqual([]);
	});
});
