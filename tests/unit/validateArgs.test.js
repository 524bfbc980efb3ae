import { readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";
import { COMMANDS, MAX_BYTES, validateArgs } from "../../src/embed/validateArgs.js";

// The command list and each command's argument schema (src/embed/validateArgs.js): a valid call
// of every command, the alternatives, and one malformed case per check, named by its field.
const demoScene = () => JSON.parse(readFileSync("public/scenes/demo.json", "utf8"));

// One valid args object per command: the malformed cases below change one thing in these.
const VALID = {
	loadScene: { scene: demoScene() },
	loadModel: { id: "shoe", url: "models/shoe.glb", position: [0, 0, 0], rotationDeg: [0, 90, 0], scale: 1 },
	loadMaterial: { id: "denim", url: "materials/denim/manifest.json", tint: [1, 0.9, 0.8] },
	assignMaterial: { model: "shoe", slot: "upper", material: "denim", scale: 2 },
	setCamera: {
		position: [0.3, 0.2, 0.3],
		target: [0, 0.04, 0],
		fovDeg: 35,
		durationMs: 400,
		easing: "linear",
	},
	setLights: { lights: [{ direction: [0, 1, 0], color: [1, 1, 1], intensity: 3 }] },
	setLighting: {
		environment: {
			url: "env/studio.hdr",
			intensity: 1.5,
			rotationDeg: 90,
			lights: 32,
			sampling: "median-cut",
		},
		background: "environment",
		exposure: 1.2,
		toneMapping: "agx",
		shadow: { intensity: 0.5, softness: 0.3 },
	},
	setQuality: { quality: "fast" },
	setKnobs: { material: "denim", maxLobes: 3, families: ["lambertian"] },
	setSamples: { samples: 16, frameBudgetMs: 50 },
	editMaterial: { id: "denim", roughnessScale: 1.5, families: ["lambertian"] },
	screenshot: {
		width: 256,
		height: 128,
		samples: 4,
		mimeType: "image/webp",
		quality: 0.9,
		transparent: true,
	},
	getStats: {},
	getScene: {},
	// Version 2 (issue 17).
	getCamera: {},
	getMaterialList: {},
	setBackground: { background: "transparent" },
	removeModel: { id: "shoe" },
	addHotspot: { id: "toe", position: [0.1, 0.02, 0], normal: [1, 0, 0], label: "Toe cap <b>not bold</b>" },
	removeHotspot: { id: "toe" },
};

describe("validateArgs", () => {
	it("covers every command and accepts a valid call of each", () => {
		expect(Object.keys(VALID).sort()).toEqual([...COMMANDS].sort());
		for (const [name, args] of Object.entries(VALID)) expect(validateArgs(name, args)).toEqual(args);
	});

	it("takes missing args as {} and other alternatives of the commands", () => {
		expect(validateArgs("getStats")).toEqual({});
		expect(validateArgs("screenshot", {})).toEqual({});
		expect(validateArgs("loadScene", { url: "scenes/demo.json" })).toEqual({ url: "scenes/demo.json" });
		expect(validateArgs("loadScene", { scene: demoScene(), baseUrl: "https://x.example/s/" }).baseUrl).toBe(
			"https://x.example/s/",
		);
		expect(validateArgs("setQuality", { quality: { maxLobes: 2, residual: "mean" } }).quality.maxLobes).toBe(
			2,
		);
		expect(validateArgs("setLights", { lights: [] })).toEqual({ lights: [] });
		expect(validateArgs("setKnobs", { lpcaComponents: 2 })).toEqual({ lpcaComponents: 2 });
		// The knobs of issue 13: on their own, they are knobs enough.
		expect(validateArgs("setKnobs", { filter: "nearest" })).toEqual({ filter: "nearest" });
		expect(validateArgs("setKnobs", { material: "d", pyramid: false })).toEqual({
			material: "d",
			pyramid: false,
		});
		expect(validateArgs("setSamples", { samples: 1 })).toEqual({ samples: 1 });
		expect(validateArgs("setSamples", { frameBudgetMs: 16.7 })).toEqual({ frameBudgetMs: 16.7 });
		expect(validateArgs("screenshot", { samples: 4096 })).toEqual({ samples: 4096 });
		const knobs = { maxLobes: 2, residual: "lpca", lpcaComponents: 1, families: ["ward"] };
		expect(validateArgs("loadMaterial", { id: "d", url: "m.json", knobs }).knobs).toEqual(knobs);
	});

	it("takes the older forms of the knobs: quality as knobs, families as an edit", () => {
		expect(validateArgs("setQuality", { quality: { lpcaComponents: 1 } })).toEqual({
			quality: { lpcaComponents: 1 },
		});
		expect(validateArgs("editMaterial", { id: "denim", families: ["ward"] })).toEqual({
			id: "denim",
			families: ["ward"],
		});
		expect(validateArgs("loadMaterial", { id: "d", url: "m.json", families: ["ward"] }).families).toEqual([
			"ward",
		]);
	});

	it("takes model bytes as an ArrayBuffer, or copies a typed view to one", () => {
		const buffer = new ArrayBuffer(16);
		expect(validateArgs("loadModel", { id: "m", bytes: buffer }).bytes).toBe(buffer);
		const view = new Uint8Array(new ArrayBuffer(32), 8, 4);
		view.set([1, 2, 3, 4]);
		const copied = validateArgs("loadModel", { id: "m", bytes: view }).bytes;
		expect(copied).toBeInstanceOf(ArrayBuffer);
		expect([...new Uint8Array(copied)]).toEqual([1, 2, 3, 4]);
	});

	it.each(
		[
			["loadScene", { scene: { ...demoScene(), version: 3 } }, "version: 3 is not supported"],
			["setLighting", {}, "give at least one lighting field"],
			["setLighting", { exposure: -1 }, "field exposure"],
			["setLighting", { toneMapping: "filmic" }, "field toneMapping"],
			["setLighting", { environment: { url: "JavaScript:alert(1)" } }, "environment/url"],
			["setLighting", { environment: { lights: 100 } }, "field environment"],
			["setLighting", { shadow: { softness: 2 } }, "field shadow/softness"],
			["setLighting", { fog: 1 }, "unknown field fog"],
			["loadScene", { scene: { ...demoScene(), models: "shoe" } }, "field models"],
			[
				"loadScene",
				{ scene: { ...demoScene(), assignments: [{ model: "x", slot: "a", material: "denim" }] } },
				"no model x",
			],
			["loadScene", { scene: demoScene(), url: "scenes/demo.json" }, "exactly one of scene and url"],
			["loadScene", {}, "exactly one of scene and url"],
			["loadScene", { url: "scenes/demo.json", baseUrl: "https://x.example/" }, "baseUrl goes with scene"],
			["loadScene", { url: "javascript:alert(1)" }, "field url: String does not match pattern"],
			["loadScene", { url: "file:///etc/passwd" }, "only http and https"],
			["loadScene", { url: 42 }, "field url"],
			["loadScene", { url: "scenes/demo.json", extra: 1 }, "unknown field extra"],
			["loadModel", { id: "shoe" }, "exactly one of url and bytes"],
			["loadModel", { id: "shoe", url: "a.glb", bytes: new ArrayBuffer(4) }, "exactly one of url and bytes"],
			["loadModel", { id: "bad id!", url: "a.glb" }, "field id"],
			["loadModel", { id: "shoe", url: "a.glb", scale: -1 }, "field scale"],
			["loadModel", { id: "shoe", url: "a.glb", position: [0, 0] }, "field position"],
			["loadModel", { id: "shoe", url: "a.glb", position: [0, Number.NaN, 0] }, "not a finite number"],
			["loadModel", { id: "shoe", url: "data:text/html,<b>x</b>" }, "field url"],
			["loadModel", { id: "shoe", url: "ftp://x.example/a.glb" }, "only http and https"],
			["loadModel", { id: "shoe", bytes: "Z2xURg==" }, "not an ArrayBuffer"],
			["loadModel", { id: "shoe", bytes: [1, 2, 3] }, "not an ArrayBuffer"],
			["loadModel", { id: "shoe", bytes: new ArrayBuffer(0) }, "empty"],
			["loadModel", { id: "shoe", bytes: new ArrayBuffer(MAX_BYTES + 1) }, `at most ${MAX_BYTES}`],
			["loadModel", { id: "shoe", url: "a.glb", colour: "red" }, "unknown field colour"],
			["loadMaterial", { id: "denim" }, "required property"],
			["loadMaterial", { id: "denim", url: "m.json", tint: [1, 1] }, "field tint"],
			["loadMaterial", { id: "denim", url: "m.json", roughnessScale: 100 }, "field roughnessScale"],
			["loadMaterial", { id: "denim", url: "m.json", when: new Date(0) }, "not JSON data"],
			["assignMaterial", { model: "shoe", slot: "upper" }, 'required property "material"'],
			["assignMaterial", { model: "shoe", slot: "", material: "denim" }, "field slot"],
			["assignMaterial", { model: "shoe", slot: "upper", material: "denim", scale: 0 }, "field scale"],
			["assignMaterial", { model: 3, slot: "upper", material: "denim" }, "field model"],
			["setCamera", { fovDeg: 500 }, "field fovDeg"],
			["setCamera", { position: [0, 0, Number.POSITIVE_INFINITY] }, "not a finite number"],
			["setCamera", { position: "0,0,1" }, "field position"],
			["setCamera", { zoom: 2 }, "unknown field zoom"],
			["setCamera", { fovDeg: 35, durationMs: -1 }, "field durationMs"],
			["setCamera", { durationMs: 60_000 }, "field durationMs"],
			["setLights", {}, 'required property "lights"'],
			["setLights", { lights: [{ color: [1, 1, 1] }] }, 'required property "direction"'],
			["setLights", { lights: Array.from({ length: 17 }, () => ({ direction: [0, 1, 0] })) }, "field lights"],
			["setLights", { lights: [{ direction: [0, 1, 0], intensity: -1 }] }, "field lights/0/intensity"],
			["setQuality", { quality: "ultra" }, "field quality"],
			["setQuality", { quality: { maxLobes: 0 } }, "field quality/maxLobes"],
			["setQuality", {}, 'required property "quality"'],
			["setQuality", { quality: { tint: [1, 1, 1] } }, "field quality"],
			["setKnobs", {}, "give at least one knob: maxLobes, residual, lpcaComponents, families"],
			["setKnobs", { material: "denim" }, "give at least one knob"],
			["setKnobs", { maxLobes: 17 }, "field maxLobes"],
			["setKnobs", { maxLobes: 1.5 }, "field maxLobes"],
			["setKnobs", { residual: "full" }, "field residual"],
			["setKnobs", { lpcaComponents: 65 }, "field lpcaComponents"],
			["setKnobs", { families: ["ward", "ward"] }, "field families"],
			["setKnobs", { tint: [1, 1, 1] }, "unknown field tint"],
			["setKnobs", { material: "bad id!", maxLobes: 1 }, "field material"],
			["editMaterial", { id: "denim", maxLobes: 2 }, "unknown field maxLobes"],
			["editMaterial", { id: "denim", knobs: { maxLobes: 2 } }, "unknown field knobs"],
			[
				"loadMaterial",
				{ id: "d", url: "m.json", knobs: { lpcaComponents: -1 } },
				"field knobs/lpcaComponents",
			],
			[
				"loadMaterial",
				{ id: "d", url: "m.json", families: ["ward"], knobs: { families: ["ward"] } },
				"the older form of knobs.families, given with it",
			],
			["editMaterial", { id: "denim" }, "give at least one edit: tint, roughnessScale, residualStrength"],
			["editMaterial", { id: "denim", families: ["phong"] }, "field families/0"],
			["editMaterial", { id: "denim", url: "other.json" }, "unknown field url"],
			["editMaterial", { id: "denim", residualStrength: "2" }, "field residualStrength"],
			["screenshot", { width: 8, height: 8 }, "field width"],
			["screenshot", { width: 100000 }, "field width"],
			["screenshot", { width: 128.5 }, "field width"],
			["screenshot", { format: "jpeg" }, "unknown field format"],
			["screenshot", { samples: 0 }, "field samples"],
			["screenshot", { samples: 4097 }, "field samples"],
			["screenshot", { samples: 2.5 }, "field samples"],
			["setSamples", {}, "give at least one setting: samples, frameBudgetMs"],
			["setSamples", { samples: 0 }, "field samples"],
			["setSamples", { frameBudgetMs: 0.5 }, "field frameBudgetMs"],
			["setSamples", { frameBudgetMs: 2000 }, "field frameBudgetMs"],
			["setSamples", { samples: 4, quality: "fast" }, "unknown field quality"],
			["setKnobs", { filter: "trilinear" }, "field filter"],
			["setKnobs", { pyramid: "yes" }, "field pyramid"],
			["getStats", { verbose: true }, "unknown field verbose"],
			["getScene", [], "args must be an object"],
			["setCamera", null, "args must be an object"],
			["setCamera", new Map(), "args must be an object"],
		].map(([name, args, message]) => [name, message, args]),
	)("%s refuses bad args: %s", (name, message, args) => {
		expect(() => validateArgs(name, args)).toThrow(expect.objectContaining({ code: "bad-args" }));
		expect(() => validateArgs(name, args)).toThrow(message);
	});

	it("refuses deep nesting and floods of values", () => {
		let deep = [0, 1, 2];
		for (let i = 0; i < 40; i++) deep = [deep];
		expect(() => validateArgs("setCamera", { position: deep })).toThrow("nested deeper");
		const many = { lights: Array.from({ length: 30_000 }, () => 0) };
		expect(() => validateArgs("setLights", many)).toThrow("more than 20000 values");
	});

	it("refuses unknown commands with their own code", () => {
		expect(() => validateArgs("deleteEverything", {})).toThrow(
			expect.objectContaining({ code: "unknown-command" }),
		);
		expect(() => validateArgs("toString", {})).toThrow(expect.objectContaining({ code: "unknown-command" }));
		expect(() => validateArgs("__proto__", {})).toThrow(expect.objectContaining({ code: "unknown-command" }));
	});
});
