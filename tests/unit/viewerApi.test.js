import { describe, expect, it } from "vitest";
import { COMMANDS } from "../../src/embed/validateArgs.js";
import { createViewerApi } from "../../src/viewer/viewerApi.js";

const BASE = "https://viewer.example.com/app/embed.html";

/** A stand-in for the Viewer that records the calls it gets (no WebGL). */
function fakeViewer() {
	const calls = [];
	const viewer = {
		calls,
		width: 160,
		height: 120,
		samples: 64,
		frameBudgetMs: 33,
		quality: "full",
		knobs: {},
		models: new Map(),
		materials: new Map(),
		assignments: new Map(),
		async loadScene(scene, options) {
			calls.push(["loadScene", scene, options]);
			this.name = scene.name;
		},
		async loadModel(options) {
			calls.push(["loadModel", options]);
			this.models.set(options.id, { slots: new Map([["upper", []]]) });
			return ["upper"];
		},
		async loadMaterial(id, url, settings) {
			calls.push(["loadMaterial", id, url, settings]);
			const { knobs = {}, ...edits } = settings;
			this.materials.set(id, { edits, knobs: { ...knobs } });
			return {
				name: id,
				physicalSize: { widthMm: 8, heightMm: 8 },
				texels: { width: 16, height: 16 },
				model: { families: ["lambertian"], maxLobes: 3, residual: "lpca", lpcaComponents: 4 },
			};
		},
		assignMaterial(model, slot, material, options) {
			calls.push(["assignMaterial", model, slot, material, options]);
			this.assignments.set(`${model}/${slot}`, { model, slot, material });
		},
		editMaterial(id, edits) {
			calls.push(["editMaterial", id, edits]);
			Object.assign(this.materials.get(id).edits, edits);
		},
		async screenshot(size) {
			calls.push(["screenshot", size]);
			const buffer = new Uint8Array(20).buffer;
			return new Uint8Array(buffer, 4, 8); // a view into a larger buffer: the result must be cut to it
		},
		getStats: () => ({ models: 1 }),
		getScene: () => ({ format: "spmm-scene", camera: { fovDeg: 30 }, lights: [] }),
		setCamera(camera) {
			calls.push(["setCamera", camera]);
		},
		setLights(lights) {
			calls.push(["setLights", lights]);
		},
		setQuality(quality) {
			calls.push(["setQuality", quality]);
			this.quality = quality;
			this.knobs = {};
		},
		setKnobs(knobs) {
			calls.push(["setKnobs", knobs]);
			Object.assign(this.knobs, knobs);
		},
		setSamples(n) {
			calls.push(["setSamples", n]);
			this.samples = n;
		},
		setFrameBudget(ms) {
			calls.push(["setFrameBudget", ms]);
			this.frameBudgetMs = ms;
		},
		setMaterialKnobs(id, knobs) {
			calls.push(["setMaterialKnobs", id, knobs]);
			Object.assign(this.materials.get(id).knobs, knobs);
		},
		reportError(error) {
			calls.push(["reportError", error.message]);
		},
	};
	return viewer;
}

function fakeFetch(responses) {
	const requested = [];
	const fetch = async (url) => {
		requested.push(url);
		const body = responses[url];
		if (body === undefined) return new Response("", { status: 404, statusText: "Not Found" });
		return new Response(body, { status: 200 });
	};
	return { fetch, requested };
}

describe("createViewerApi", () => {
	it("has one frozen async function per protocol command", () => {
		const api = createViewerApi(fakeViewer(), { baseUrl: BASE });
		// The hotspot commands come with a layer to show them (the element's): none here.
		expect(Object.keys(api)).toEqual(COMMANDS.filter((name) => !name.endsWith("Hotspot")));
		expect(Object.isFrozen(api)).toBe(true);
	});

	it("resolves relative URLs against its base and passes the rest on", async () => {
		const viewer = fakeViewer();
		const api = createViewerApi(viewer, { baseUrl: BASE });
		expect(await api.loadModel({ id: "shoe", url: "../models/shoe.glb", scale: 2 })).toEqual({
			id: "shoe",
			slots: ["upper"],
		});
		const material = await api.loadMaterial({
			id: "denim",
			url: "materials/denim/manifest.json",
			tint: [1, 1, 1],
		});
		expect(material).toMatchObject({ id: "denim", families: ["lambertian"], maxLobes: 3, lpcaComponents: 4 });
		expect(await api.assignMaterial({ model: "shoe", slot: "upper", material: "denim" })).toEqual({
			model: "shoe",
			slot: "upper",
			material: "denim",
		});
		expect(await api.editMaterial({ id: "denim", roughnessScale: 2 })).toEqual({
			id: "denim",
			tint: [1, 1, 1],
			roughnessScale: 2,
		});
		expect(viewer.calls.slice(0, 2)).toEqual([
			["loadModel", { id: "shoe", url: "https://viewer.example.com/models/shoe.glb", scale: 2 }],
			[
				"loadMaterial",
				"denim",
				"https://viewer.example.com/app/materials/denim/manifest.json",
				{ tint: [1, 1, 1] },
			],
		]);
	});

	it("fetches a scene by URL and reads its URLs against the scene file", async () => {
		const viewer = fakeViewer();
		const scene = { format: "spmm-scene", version: 1, name: "s", models: [], materials: [], assignments: [] };
		const { fetch } = fakeFetch({ "https://viewer.example.com/scenes/s.json": JSON.stringify(scene) });
		const api = createViewerApi(viewer, { baseUrl: BASE, fetch });
		expect(await api.loadScene({ url: "/scenes/s.json" })).toEqual({ name: "s", models: [], materials: [] });
		expect(viewer.calls[0]).toEqual([
			"loadScene",
			scene,
			// Under Node there is no page, so no origin of its own: messages name the whole URL.
			{
				baseUrl: "https://viewer.example.com/scenes/s.json",
				where: "https://viewer.example.com/scenes/s.json",
			},
		]);
		await api.loadScene({ scene, baseUrl: "https://cdn.example.com/x/" });
		expect(viewer.calls[1][2]).toEqual({ baseUrl: "https://cdn.example.com/x/" });
	});

	it("reports a scene that cannot be fetched as an error event and a rejection", async () => {
		const viewer = fakeViewer();
		const api = createViewerApi(viewer, { baseUrl: BASE, fetch: fakeFetch({}).fetch });
		const message = "https://viewer.example.com/app/none.json: HTTP 404 Not Found";
		await expect(api.loadScene({ url: "none.json" })).rejects.toThrow(message);
		expect(viewer.calls).toEqual([["reportError", message]]);
	});

	it("refuses a scene file that is not JSON or larger than 1 MB", async () => {
		const viewer = fakeViewer();
		const { fetch } = fakeFetch({
			"https://viewer.example.com/app/bad.json": "{ not json",
			"https://viewer.example.com/app/big.json": " ".repeat(1024 * 1024 + 1),
		});
		const api = createViewerApi(viewer, { baseUrl: BASE, fetch });
		await expect(api.loadScene({ url: "bad.json" })).rejects.toThrow("/app/bad.json: not valid JSON");
		await expect(api.loadScene({ url: "big.json" })).rejects.toThrow(
			"/app/big.json: larger than 1048576 bytes",
		);
		expect(viewer.calls.map((c) => c[0])).toEqual(["reportError", "reportError"]);
	});

	it("returns screenshot bytes as an ArrayBuffer of exactly the PNG", async () => {
		const viewer = fakeViewer();
		const api = createViewerApi(viewer, { baseUrl: BASE });
		const shot = await api.screenshot({ width: 64 });
		expect(shot).toMatchObject({ mimeType: "image/png", width: 64, height: 120, samples: 64 });
		expect(shot.bytes).toBeInstanceOf(ArrayBuffer);
		expect(shot.bytes.byteLength).toBe(8);
		expect(await api.screenshot({ samples: 3 })).toMatchObject({ width: 160, samples: 3 });
		const file = { mimeType: "image/png", quality: undefined, bitDepth: 8, transparent: false };
		expect(viewer.calls).toEqual([
			["screenshot", { width: 64, height: 120, samples: 64, ...file }],
			["screenshot", { width: 160, height: 120, samples: 3, ...file }],
		]);
	});

	it("sets the samples and the frame budget, and answers with both", async () => {
		const viewer = fakeViewer();
		const api = createViewerApi(viewer, { baseUrl: BASE });
		expect(await api.setSamples({ samples: 8 })).toEqual({ samples: 8, frameBudgetMs: 33 });
		expect(await api.setSamples({ frameBudgetMs: 50 })).toEqual({ samples: 8, frameBudgetMs: 50 });
		await expect(api.setSamples({})).rejects.toMatchObject({ code: "bad-args" });
		expect(viewer.calls).toEqual([
			["setSamples", 8],
			["setFrameBudget", 50],
		]);
	});

	it("rejects bad args with bad-args before the viewer sees them", async () => {
		const viewer = fakeViewer();
		const api = createViewerApi(viewer, { baseUrl: BASE });
		await expect(api.setCamera({ fovDeg: 0 })).rejects.toMatchObject({ code: "bad-args" });
		await expect(api.loadModel({ id: "x", url: "javascript:alert(1)" })).rejects.toMatchObject({
			code: "bad-args",
		});
		await expect(api.setQuality()).rejects.toMatchObject({ code: "bad-args" });
		expect(viewer.calls).toEqual([]);
		expect(await api.setQuality({ quality: "fast" })).toEqual({ quality: "fast", knobs: {} });
	});

	it("sets knobs of every material or of one, apart from the edits", async () => {
		const viewer = fakeViewer();
		const api = createViewerApi(viewer, { baseUrl: BASE });
		await api.loadMaterial({ id: "denim", url: "m.json", knobs: { maxLobes: 2 } });
		expect(await api.setKnobs({ residual: "mean" })).toEqual({ knobs: { residual: "mean" } });
		expect(await api.setKnobs({ material: "denim", families: ["lambertian"] })).toEqual({
			material: "denim",
			knobs: { maxLobes: 2, families: ["lambertian"] },
		});
		expect(await api.editMaterial({ id: "denim", residualStrength: 0.5 })).toEqual({
			id: "denim",
			residualStrength: 0.5,
			knobs: { maxLobes: 2, families: ["lambertian"] },
		});
		expect(viewer.calls.slice(1)).toEqual([
			["setKnobs", { residual: "mean" }],
			["setMaterialKnobs", "denim", { families: ["lambertian"] }],
			["editMaterial", "denim", { residualStrength: 0.5 }],
		]);
		// A preset replaces the viewer's knobs.
		expect(await api.setQuality({ quality: "lobes" })).toEqual({ quality: "lobes", knobs: {} });
	});

	it("reads the older forms: quality as knobs, families as an edit", async () => {
		const viewer = fakeViewer();
		const api = createViewerApi(viewer, { baseUrl: BASE });
		expect(await api.setQuality({ quality: { maxLobes: 2, residual: "mean" } })).toEqual({
			quality: "full",
			knobs: { maxLobes: 2, residual: "mean" },
		});
		await api.loadMaterial({ id: "denim", url: "m.json" });
		expect(await api.editMaterial({ id: "denim", families: ["ward"] })).toEqual({
			id: "denim",
			knobs: { families: ["ward"] },
		});
		expect(viewer.calls).toEqual([
			["setQuality", "full"],
			["setKnobs", { maxLobes: 2, residual: "mean" }],
			["loadMaterial", "denim", "https://viewer.example.com/app/m.json", {}],
			["setMaterialKnobs", "denim", { families: ["ward"] }],
		]);
		await expect(api.editMaterial({ id: "silk", families: ["ward"] })).rejects.toThrow(
			"editMaterial: no material silk",
		);
	});

	it("answers version 2's getters and setters (issue 17)", async () => {
		const viewer = fakeViewer();
		Object.assign(viewer, {
			background: "#20242a",
			getCamera: () => ({ position: [0, 0, 1], target: [0, 0, 0], fovDeg: 30 }),
			setBackground(background) {
				calls.push(["setBackground", background]);
				this.background = background;
			},
			removeModel(id) {
				calls.push(["removeModel", id]);
				this.models.delete(id);
			},
			effectiveKnobs: () => ({ maxLobes: 3 }),
		});
		const { calls } = viewer;
		const manifest = {
			name: "Denim",
			model: { families: ["lambertian"], maxLobes: 3, residual: "none", lpcaComponents: 0 },
			textures: {},
		};
		viewer.models.set("shoe", {
			slots: new Map([
				["upper", []],
				["sole", []],
			]),
		});
		viewer.materials.set("denim", { url: "d.json", asset: { manifest, tier: "full" }, knobs: {}, edits: {} });
		viewer.assignments.set("shoe/upper", { model: "shoe", slot: "upper", material: "denim", scale: 2 });
		const api = createViewerApi(viewer, { baseUrl: BASE });
		expect(await api.getCamera()).toEqual({ position: [0, 0, 1], target: [0, 0, 0], fovDeg: 30 });
		expect(await api.setBackground({ background: "transparent" })).toEqual({ background: "transparent" });
		const list = await api.getMaterialList();
		expect(list.slots).toEqual([
			{ model: "shoe", slot: "upper", material: "denim", scale: 2 },
			{ model: "shoe", slot: "sole", material: null },
		]);
		expect(list.materials).toEqual([
			expect.objectContaining({
				id: "denim",
				name: "Denim",
				tier: "full",
				tiers: ["full"],
				knobs: { maxLobes: 3 },
				limits: expect.objectContaining({ maxLobes: 3, residual: ["none"] }),
			}),
		]);
		expect(await api.removeModel({ id: "shoe" })).toEqual({ models: [] });
		await expect(api.removeModel({ id: "shoe" })).rejects.toThrow("removeModel: no model shoe");
		expect(calls.filter((c) => c[0] !== "setCamera")).toEqual([
			["setBackground", "transparent"],
			["removeModel", "shoe"],
		]);
	});

	it("has hotspot commands with a layer, which checks them", async () => {
		const added = new Map();
		const hotspots = {
			add: (spec) => added.set(spec.id, spec) && { ...spec, visible: true },
			remove: (id) => added.delete(id),
			list: () => [...added.values()],
		};
		const api = createViewerApi(fakeViewer(), { baseUrl: BASE, hotspots });
		expect(await api.addHotspot({ id: "toe", position: [0, 0, 0], label: "Toe" })).toMatchObject({
			id: "toe",
			visible: true,
		});
		await expect(api.addHotspot({ id: "toe", position: [0, 0] })).rejects.toMatchObject({ code: "bad-args" });
		expect(await api.removeHotspot({ id: "toe" })).toEqual({ hotspots: [] });
		await expect(api.removeHotspot({ id: "toe" })).rejects.toThrow("no hotspot toe");
	});
});
