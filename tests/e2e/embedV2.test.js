import { afterAll, beforeAll, describe, expect, inject, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";
import { startHostServer } from "./hostServer.js";

// Version 2 of embed.html's protocol (issue 17; docs/embedding.md), from a host page of another
// origin (another port of 127.0.0.1: tests/e2e/hostServer.js says why), as a CAD integrator
// drives it: the ready message, every new command, the camera events of a move and of a drag,
// select at known pixels with the world normal, hotspots (text labels, occlusion, clicks),
// screenshots as PNG, 16-bit PNG, JPEG and WebP with a transparent background, malformed version 2
// messages refused with the field named, and not one console warning on the host or in the frame
// over the whole sequence (version 1 posted every message to every allowed origin, and Chromium
// warned for each copy whose origin did not match).
//
// Known pixels for select: the centre of a slot's bounding box, projected by the viewer's camera
// from a view that has that part in front (the toe-cap from ahead, the heel counter from behind,
// as tests/e2e/elementSelect.test.js).
const VIEWS = {
	"toe-cap": { position: [0.005, 0.05, 0.6], target: [0.005, 0.05, 0], fovDeg: 30 },
	"heel-counter": { position: [0, 0.065, -0.6], target: [0, 0.065, 0], fovDeg: 30 },
};
const V2_COMMANDS = [
	"getCamera",
	"getMaterialList",
	"setBackground",
	"removeModel",
	"addHotspot",
	"removeHotspot",
];
const SIZE = { width: 320, height: 240 };

/** A version 2 command from the host page; resolves to its reply. */
const send = (page, command, args) =>
	page.evaluate((c, a) => window.host.send(c, a, { version: 2 }), command, args);

/** In the frame: the page pixel (in the frame) of the centre of a slot's bounding box. */
function slotPixel(slot) {
	const viewer = window.spmmViewer;
	const { camera, models } = viewer;
	const meshes = models.get("shoe").slots.get(slot);
	meshes[0].geometry.computeBoundingBox();
	const world = meshes[0].geometry.boundingBox.clone().makeEmpty();
	for (const mesh of meshes) {
		mesh.updateWorldMatrix(true, false);
		mesh.geometry.computeBoundingBox();
		world.union(mesh.geometry.boundingBox.clone().applyMatrix4(mesh.matrixWorld));
	}
	camera.updateMatrixWorld();
	const ndc = world.getCenter(camera.position.clone()).project(camera);
	const rect = viewer.canvas.getBoundingClientRect();
	return { x: rect.left + ((ndc.x + 1) / 2) * rect.width, y: rect.top + ((1 - ndc.y) / 2) * rect.height };
}

describe("embed.html's protocol version 2, from a host of another origin", () => {
	const base = new URL(inject("baseUrl"));
	let hostServer;
	let browser;
	let page;
	let frame;
	let ready;
	let offset; // the frame's top left in the host page
	const consoleMessages = []; // every console message of the host and the frame but debug ones

	const received = (from) => page.evaluate((n) => window.host.received.slice(n), from);
	const mark = () => page.evaluate(() => window.host.received.length);
	/** Waits for event `name` after message `from`; fails listing what came instead. */
	const waitForEvent = async (from, name, timeoutMs) => {
		const end = Date.now() + timeoutMs;
		for (;;) {
			const list = await received(from);
			if (list.some((m) => m.event === name)) return list;
			if (Date.now() > end)
				expect(
					list.map((m) => `${m.type} ${m.event}`),
					`no ${name} came`,
				).toContain(name);
			await new Promise((resolve) => setTimeout(resolve, 100));
		}
	};
	const events = async (from, name) =>
		(await received(from)).filter((m) => m.type === "event" && m.event === name);

	beforeAll(async () => {
		hostServer = await startHostServer();
		browser = await launchBrowser();
		const viewer = `${base.origin}/embed.html?origins=${encodeURIComponent(hostServer.origin)}`;
		const host = `${hostServer.origin}/embedHost.html?size=${SIZE.width}x${SIZE.height}&viewer=${encodeURIComponent(viewer)}`;
		page = await openPage(browser, host);
		page.on("console", (message) => {
			if (message.type() !== "debug") consoleMessages.push(`${message.type()}: ${message.text()}`);
		});
		ready = await page.evaluate(() => window.host.ready);
		frame = page.frames().find((f) => new URL(f.url()).pathname === "/embed.html");
		await frame.waitForFunction(() => window.spmm, { timeout: 60_000 });
		offset = await page.evaluate(() => {
			const r = document.getElementById("viewer").getBoundingClientRect();
			return { x: r.left, y: r.top };
		});
	});
	afterAll(async () => {
		await browser?.close();
		await hostServer?.close();
	});

	it("is cross-origin, and its ready message names version 2, the versions it reads and every command", () => {
		expect(new URL(frame.url()).origin).not.toBe(new URL(page.url()).origin);
		expect(ready.origin).toBe(base.origin);
		expect(ready.message).toMatchObject({
			protocol: "spmm-viewer",
			version: 2,
			type: "ready",
			versions: [1, 2],
		});
		expect(ready.message.commands).toEqual(expect.arrayContaining(V2_COMMANDS));
	});

	it("loads the demo scene, lists its slots and materials, and gets the camera", async () => {
		const loaded = await send(page, "loadScene", { url: "scenes/demo.json" });
		expect(loaded).toMatchObject({ version: 2, ok: true });
		const list = (await send(page, "getMaterialList")).result;
		const slots = Object.fromEntries(list.slots.map((s) => [s.slot, s.material]));
		expect(slots).toMatchObject({ upper: "denim", "toe-cap": "leather", sole: "corduroy" });
		const leather = list.materials.find((m) => m.id === "leather");
		expect(leather.url).toMatch(/leather\/manifest\.json$/);
		expect(leather.tiers).toEqual(["first", "full"]);
		expect(leather.limits.maxLobes).toBeGreaterThan(0);
		expect(leather.knobs.maxLobes).toBeLessThanOrEqual(leather.limits.maxLobes);
		const camera = (await send(page, "getCamera")).result;
		expect(camera).toEqual({ position: [0.3, 0.15, 0.36], target: [0, 0.04, 0], fovDeg: 30 });
	});

	it("sends camerastart, throttled camerachange and camerastop for an eased move, and the move lands", async () => {
		const from = await mark();
		const goal = { ...VIEWS["toe-cap"], durationMs: 600, easing: "linear" };
		const reply = await send(page, "setCamera", goal);
		expect(reply.result).toEqual(VIEWS["toe-cap"]);
		await waitForEvent(from, "camerastop", 10_000);
		const camera = (await received(from)).filter((m) => m.event?.startsWith("camera")).map((m) => m);
		const names = camera.map((m) => m.event);
		expect(names[0]).toBe("camerastart");
		expect(names.at(-1)).toBe("camerastop");
		const changes = camera.filter((m) => m.event === "camerachange");
		expect(changes.length).toBeGreaterThan(0);
		// Throttled: at most one each 100 ms of a 600 ms move, and the first and last.
		expect(changes.length).toBeLessThanOrEqual(600 / 100 + 2);
		expect(changes.at(-1).detail.position).toEqual(VIEWS["toe-cap"].position);
		expect(camera.at(-1).detail).toMatchObject({ ...VIEWS["toe-cap"], source: expect.any(String) });
		expect(camera.every((m) => m.version === 2)).toBe(true);
	});

	it("sends the camera events of a user's drag, with source user-interaction", async () => {
		const from = await mark();
		const x = offset.x + SIZE.width / 2;
		const y = offset.y + SIZE.height / 2;
		await page.mouse.move(x, y);
		await page.mouse.down();
		for (let i = 1; i <= 8; i++) await page.mouse.move(x + i * 8, y, { steps: 1 });
		await page.mouse.up();
		await waitForEvent(from, "camerastop", 15_000);
		const camera = (await received(from)).filter((m) => m.event?.startsWith("camera"));
		expect(camera[0]).toMatchObject({ event: "camerastart", detail: { source: "user-interaction" } });
		expect(camera.filter((m) => m.event === "camerachange").length).toBeGreaterThan(0);
		expect(camera.at(-1).event).toBe("camerastop");
		expect(camera.at(-1).detail.position).not.toEqual(VIEWS["toe-cap"].position);
	});

	it("sends select with the slot at known pixels and a unit normal facing the camera", async () => {
		for (const [slot, view] of Object.entries(VIEWS)) {
			await send(page, "setCamera", view);
			const at = await frame.evaluate(slotPixel, slot);
			const from = await mark();
			await page.mouse.click(offset.x + at.x, offset.y + at.y);
			await waitForEvent(from, "select", 10_000);
			const [select] = await events(from, "select");
			expect(select.detail).toMatchObject({ model: "shoe", slot });
			const { point, normal } = select.detail;
			expect(Math.hypot(...normal)).toBeCloseTo(1, 6);
			const toCamera = view.position.map((p, i) => p - point[i]);
			expect(normal.reduce((sum, n, i) => sum + n * toCamera[i], 0)).toBeGreaterThan(0);
		}
		// The corner of the view: nothing there, every field null.
		const from = await mark();
		await page.mouse.click(offset.x + 3, offset.y + 3);
		await waitForEvent(from, "select", 10_000);
		const [miss] = await events(from, "select");
		expect(miss.detail).toMatchObject({ model: null, slot: null, normal: null });
	});

	it("shows a hotspot's label as text, hides it behind the model, and sends hotspotclick", async () => {
		await send(page, "setCamera", VIEWS["toe-cap"]);
		const at = await frame.evaluate(slotPixel, "toe-cap");
		const picked = await frame.evaluate(({ x, y }) => window.spmmViewer.pick(x, y), at);
		expect(picked.slot).toBe("toe-cap");
		const label = '<img src="x" onerror="alert(1)"> Toe cap';
		const added = await send(page, "addHotspot", { id: "toe", position: picked.point, label });
		expect(added.result).toMatchObject({ id: "toe", label, visible: true });
		const dom = await frame.evaluate(() => {
			const root = document.getElementById("viewer").shadowRoot;
			const button = root.querySelector('[part="hotspot"][data-id="toe"]');
			return {
				text: button.textContent,
				images: root.querySelectorAll("img:not(.poster)").length,
				visible: button.hasAttribute("data-visible"),
				box: (({ left, top, width, height }) => ({ left, top, width, height }))(
					button.getBoundingClientRect(),
				),
			};
		});
		expect(dom).toMatchObject({ text: label, images: 0, visible: true });
		// The dot sits on the point: the button's left middle is the hotspot's pixel.
		expect(Math.abs(dom.box.left + 7 - at.x)).toBeLessThan(12);

		// From behind, the shoe is between the camera and the toe: hidden, and not clickable.
		await send(page, "setCamera", VIEWS["heel-counter"]);
		await frame.waitForFunction(
			() =>
				!document
					.getElementById("viewer")
					.shadowRoot.querySelector('[data-id="toe"]')
					.hasAttribute("data-visible"),
			{ timeout: 10_000 },
		);
		const behind = await frame.evaluate(() => document.getElementById("viewer").hotspots()[0]);
		expect(behind.visible).toBe(false);
		const opacity = await frame.evaluate(
			() =>
				getComputedStyle(document.getElementById("viewer").shadowRoot.querySelector('[data-id="toe"]'))
					.pointerEvents,
		);
		expect(opacity).toBe("none");

		// In front again: seen, and a click on it is a hotspotclick (not a select).
		await send(page, "setCamera", VIEWS["toe-cap"]);
		await frame.waitForFunction(
			() =>
				document
					.getElementById("viewer")
					.shadowRoot.querySelector('[data-id="toe"]')
					.hasAttribute("data-visible"),
			{ timeout: 10_000 },
		);
		const from = await mark();
		const button = await frame.evaluate(() => {
			const r = document
				.getElementById("viewer")
				.shadowRoot.querySelector('[data-id="toe"] .hotspot-label')
				.getBoundingClientRect();
			return { x: r.left + r.width / 2, y: r.top + r.height / 2 };
		});
		await page.mouse.click(offset.x + button.x, offset.y + button.y);
		await waitForEvent(from, "hotspotclick", 10_000);
		expect((await events(from, "hotspotclick"))[0].detail).toEqual({ id: "toe" });
		expect(await events(from, "select")).toEqual([]);
		expect((await send(page, "removeHotspot", { id: "toe" })).result).toEqual({ hotspots: [] });
		expect((await send(page, "removeHotspot", { id: "toe" })).error.message).toContain("no hotspot toe");
	});

	it("takes screenshots as toBlob would: PNG, 16-bit PNG, JPEG and WebP, with a transparent background", async () => {
		const shot = async (args) => {
			const reply = await send(page, "screenshot", { width: 64, height: 48, samples: 1, ...args });
			expect(reply.ok, reply.error?.message).toBe(true);
			return { ...reply.result, bytes: Buffer.from(reply.result.bytes.base64, "base64") };
		};
		const png = await shot({ transparent: true });
		expect(png.bytes.subarray(1, 4).toString()).toBe("PNG");
		expect(png.bytes[24]).toBe(8); // bit depth in IHDR
		expect(png.bytes[25]).toBe(6); // RGBA
		const png16 = await shot({ bitDepth: 16 });
		expect(png16.bytes[24]).toBe(16);
		const jpeg = await shot({ mimeType: "image/jpeg", quality: 0.8 });
		expect([...jpeg.bytes.subarray(0, 3)]).toEqual([0xff, 0xd8, 0xff]);
		const webp = await shot({ mimeType: "image/webp", transparent: true });
		expect(webp.bytes.subarray(8, 12).toString()).toBe("WEBP");
		// The background stays what it was after a transparent shot.
		expect((await send(page, "getScene")).result.background).not.toBe("transparent");
	});

	it("sets the background and removes a model", async () => {
		expect((await send(page, "setBackground", { background: "#336699" })).result).toEqual({
			background: "#336699",
		});
		expect((await send(page, "setBackground", { background: "transparent" })).result.background).toBe(
			"transparent",
		);
		const removed = await send(page, "removeModel", { id: "shoe" });
		expect(removed.result).toEqual({ models: [] });
		expect((await send(page, "getMaterialList")).result.slots).toEqual([]);
		expect((await send(page, "removeModel", { id: "shoe" })).error).toMatchObject({ code: "failed" });
	});

	it("refuses malformed version 2 messages with the field named", async () => {
		const answers = await page.evaluate(async () => {
			const { host } = window;
			const base = { protocol: "spmm-viewer", version: 2, type: "command" };
			const cases = [
				{ ...base, id: "m1", command: "addHotspot", args: { id: "a", position: [0, "1", 0] } },
				{ ...base, id: "m2", command: "setCamera", args: { durationMs: 100, easing: "bounce" } },
				{ ...base, id: "m3", command: "screenshot", args: { mimeType: "image/jpeg", transparent: true } },
				{ ...base, id: "m4", command: "getCamera", args: {}, extra: true },
				{ ...base, id: "m5", version: 3, command: "getCamera" },
				{ ...base, id: "m6", command: "removeModel", args: { id: "no such" } },
			];
			for (const c of cases) host.post(c);
			return Promise.all(cases.map((c) => host.reply(c.id, 10_000)));
		});
		const errors = answers.map((a) => [a.version, a.error.code, a.error.message]);
		expect(errors[0]).toEqual([2, "bad-args", expect.stringContaining("addHotspot: field position")]);
		expect(errors[1]).toEqual([2, "bad-args", expect.stringContaining("setCamera: field easing")]);
		expect(errors[2]).toEqual([2, "bad-args", expect.stringContaining("field transparent")]);
		expect(errors[3]).toEqual([2, "bad-message", expect.stringContaining("unknown field extra")]);
		expect(errors[4]).toEqual([2, "bad-message", expect.stringContaining("field version")]);
		expect(errors[5]).toEqual([2, "bad-args", expect.stringContaining("removeModel: field id")]);
	});

	it("put not one warning or error in the console over the whole sequence", async () => {
		expect(consoleMessages.filter((m) => !m.startsWith("log:") && !m.startsWith("info:"))).toEqual([]);
		expect(page.problems).toEqual([]);
		// The watch sees the frame's warnings: a post to an origin that is not the parent's makes one.
		await frame.evaluate((origin) => window.parent.postMessage({ probe: true }, origin), base.origin);
		await page.waitForFunction(() => true, { timeout: 1000 });
		await new Promise((resolve) => setTimeout(resolve, 500));
		expect(consoleMessages.some((m) => m.includes("does not match"))).toBe(true);
	});
});
