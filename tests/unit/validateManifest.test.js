import { readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";
import { validateDirections, validateManifest } from "../../src/material/validateManifest.js";

const DEMO = "public/materials/demo-weave";
const manifest = () => JSON.parse(readFileSync(`${DEMO}/manifest.json`, "utf8"));

describe("validateManifest", () => {
	it("accepts the demo material written by the Python tool", () => {
		expect(validateManifest(manifest())).toBeTruthy();
		expect(validateDirections(JSON.parse(readFileSync(`${DEMO}/directions.json`, "utf8")))).toBeTruthy();
	});

	it.each([
		["a future version", (m) => (m.version = 3), "field version: 3 is not supported"],
		[
			"a missing field",
			(m) => delete m.clusters,
			'field (root): Instance does not have required property "clusters"',
		],
		["a bad checksum", (m) => (m.files[0].sha256 = "abc"), "field files/0/sha256"],
		[
			"a path that leaves the folder",
			(m) => (m.textures.texels.file = "../x.ktx2"),
			"field textures/texels/file",
		],
		["too many clusters", (m) => (m.clusters = 300), "field clusters"],
		["an unknown lobe family", (m) => (m.model.families = ["phong"]), "field model/families/0"],
		["an unknown texture format", (m) => (m.textures.lobes.format = "rgba8"), "field textures/lobes/format"],
		["an unknown quality tier", (m) => (m.quality = "ultra"), "field quality"],
	])("refuses %s and names the field", (_, mutate, field) => {
		const m = manifest();
		mutate(m);
		expect(() => validateManifest(m, "x/manifest.json")).toThrow(`x/manifest.json: ${field}`);
	});

	it("refuses a direction set below the horizon", () => {
		const d = JSON.parse(readFileSync(`${DEMO}/directions.json`, "utf8"));
		d.anglesDeg[3][0] = 95;
		expect(() => validateDirections(d, "d.json")).toThrow("d.json: field anglesDeg/3/0");
	});

	describe("the relief of issue 14", () => {
		// The demo with relief: level-0 sized textures (16 × 16; its texels atlas is 24 × 16).
		const texture = (file, format, layers) => ({
			file,
			container: "ktx2",
			format,
			width: 16,
			height: 16,
			layers,
			supercompression: "zstd",
			layout: "",
		});
		const relieved = (shadowing = true) => {
			const m = manifest();
			m.relief = { heightMax: 3.5, shadowing, softness: 0.1, steps: 8, refinements: 4 };
			m.textures.height = texture("height.ktx2", "r16f", 0);
			if (shadowing) m.textures.horizon = texture("horizon.ktx2", "rgba16f", 2);
			return m;
		};

		it("accepts the height with or without the horizon map, and steps and refinements left out", () => {
			expect(validateManifest(relieved())).toBeTruthy();
			expect(validateManifest(relieved(false))).toBeTruthy();
			const m = relieved();
			delete m.relief.steps;
			delete m.relief.refinements;
			expect(validateManifest(m)).toBeTruthy();
			expect(m.textures.texels.width).not.toBe(m.textures.height.width); // an atlas: not its size
		});

		it("accepts both relief methods, and a relief without one (rectified)", () => {
			for (const method of ["rectified", "reprojection"]) {
				const m = relieved(method === "rectified");
				m.relief.method = method;
				expect(validateManifest(m), method).toBeTruthy();
			}
			expect(relieved(false).relief.method).toBeUndefined();
		});

		it.each([
			["relief without the height", (m) => delete m.textures.height, "field textures/height: missing"],
			[
				"the height without relief",
				(m) => delete m.relief && delete m.textures.horizon,
				"field relief: missing",
			],
			[
				"the horizon without relief",
				(m) => delete m.relief && delete m.textures.height,
				"field relief: missing; texture horizon",
			],
			["shadowing without the horizon", (m) => delete m.textures.horizon, "field textures/horizon: missing"],
			["the horizon without shadowing", (m) => (m.relief.shadowing = false), "field relief/shadowing: false"],
			["a height of the atlas's size", (m) => (m.textures.height.width = 24), "field textures/height: 24×16"],
			["a horizon of another size", (m) => (m.textures.horizon.height = 8), "field textures/horizon: 16×8"],
			[
				"a height with 4 channels",
				(m) => (m.textures.height.format = "rgba16f"),
				"field textures/height/format",
			],
			["a horizon of 8 layers", (m) => (m.textures.horizon.layers = 8), "field textures/horizon/layers: 8"],
			["a layered height", (m) => (m.textures.height.layers = 1), "field textures/height/layers: 1"],
			["a negative heightMax", (m) => (m.relief.heightMax = -1), "field relief/heightMax"],
			["a softness of 1.6 radians", (m) => (m.relief.softness = 1.6), "field relief/softness"],
			["a softness of 0", (m) => (m.relief.softness = 0), "field relief/softness"],
			["0 steps", (m) => (m.relief.steps = 0), "field relief/steps"],
			["65 steps", (m) => (m.relief.steps = 65), "field relief/steps"],
			["9 refinements", (m) => (m.relief.refinements = 9), "field relief/refinements"],
			["no shadowing field", (m) => delete m.relief.shadowing, "field relief"],
			["an unknown relief field", (m) => (m.relief.offsets = 1), "field relief/offsets"],
			["an unknown relief method", (m) => (m.relief.method = "displaced"), "field relief/method"],
			[
				"reprojection with shadowing",
				(m) => (m.relief.method = "reprojection"),
				"field relief/shadowing: true, but relief.method reprojection",
			],
			[
				"reprojection with a horizon texture",
				(m) => Object.assign(m.relief, { method: "reprojection", shadowing: false }),
				"field textures/horizon: present, but relief.method reprojection",
			],
		])("refuses %s and names the field", (_, mutate, field) => {
			const m = relieved();
			mutate(m);
			expect(() => validateManifest(m, "x/manifest.json")).toThrow(`x/manifest.json: ${field}`);
		});
	});
});
