import { readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";
import {
	EDIT_NAMES,
	effectiveKnobs,
	KNOB_NAMES,
	knobLimits,
	PRESET_NAMES,
	pickEdits,
	presetKnobs,
} from "../../src/material/knobs.js";
import { LOBE_FAMILIES } from "../../src/material/lobeFamilies.js";
import {
	FILTERS,
	QUALITY_PRESETS,
	RELIEF_METHODS,
	reliefMethod,
	spmmDefines,
} from "../../src/material/spmmDefines.js";

// The one model of knobs and edits (src/material/knobs.js): presets name knobs, knobs on top of
// them win one by one, every knob is clamped to what a material packs, and the scene schema holds
// the same names.
const sceneSchema = JSON.parse(readFileSync("schemas/scene.schema.json", "utf8"));
const constants = JSON.parse(readFileSync("schemas/constants.json", "utf8"));
const manifest = (model) => ({
	model: { families: ["lambertian", "ward"], maxLobes: 3, residual: "lpca", lpcaComponents: 4, ...model },
});

describe("knobs and edits", () => {
	it("are the names of the scene schema's knobs and a material's edits", () => {
		expect(Object.keys(sceneSchema.definitions.knobs.properties)).toEqual([...KNOB_NAMES]);
		const material = Object.keys(sceneSchema.properties.materials.items.properties);
		expect(material.filter((k) => !["id", "url", "knobs", "families"].includes(k))).toEqual([...EDIT_NAMES]);
		expect(sceneSchema.definitions.families.items.enum).toEqual([...LOBE_FAMILIES]);
	});

	it("presets are the scene schema's, each a full set of the numeric knobs", () => {
		expect(sceneSchema.properties.quality.oneOf.find((s) => s.enum).enum).toEqual([...PRESET_NAMES]);
		for (const knobs of Object.values(QUALITY_PRESETS)) {
			expect(Object.keys(knobs).sort()).toEqual(["lpcaComponents", "maxLobes", "residual"]);
		}
		expect(QUALITY_PRESETS.full.maxLobes).toBe(constants.maxLobesPerTexel);
		const limits = sceneSchema.definitions.knobs.properties;
		expect(QUALITY_PRESETS.full).toEqual({
			maxLobes: limits.maxLobes.maximum,
			residual: "lpca",
			lpcaComponents: limits.lpcaComponents.maximum,
		});
	});

	it("lobe families come from schemas/constants.json, in id order", () => {
		expect([...LOBE_FAMILIES]).toEqual(constants.lobeFamilies.map((f) => f.name));
	});

	it("limits are what the material packs", () => {
		expect(knobLimits(manifest())).toEqual({
			maxLobes: 3,
			residual: ["none", "mean", "lpca"],
			lpcaComponents: 4,
			families: ["lambertian", "ward"],
			filter: ["nearest", "stochastic", "bilinear"],
			levels: 1,
			parallaxSteps: 0,
			shadowing: false,
		});
		const packed = manifest({ residual: "mean", lpcaComponents: 0, families: ["ward", "lambertian"] });
		expect(knobLimits(packed)).toMatchObject({
			residual: ["none", "mean"],
			families: ["lambertian", "ward"],
			filter: ["nearest", "stochastic", "bilinear"],
			levels: 1,
		});
	});

	it("later layers win knob by knob, and every knob is clamped to what is packed", () => {
		expect(presetKnobs("fast", { maxLobes: 3 }, { residual: "mean" })).toEqual({
			maxLobes: 3,
			residual: "mean",
			lpcaComponents: 1,
		});
		// The defaults: one level, no relief.
		const filters = { filter: "stochastic", pyramid: false, parallaxSteps: 0, shadowing: false };
		expect(effectiveKnobs(manifest(), "full")).toEqual({
			maxLobes: 3,
			residual: "lpca",
			lpcaComponents: 4,
			families: ["lambertian", "ward"],
			...filters,
		});
		expect(effectiveKnobs(manifest(), "balanced", { families: ["ward", "blinn_phong"] })).toEqual({
			maxLobes: 3,
			residual: "lpca",
			lpcaComponents: 2,
			families: ["ward"],
			...filters,
		});
		expect(effectiveKnobs(manifest({ residual: "mean" }), "full", {}, { maxLobes: 1 })).toEqual({
			maxLobes: 1,
			residual: "mean",
			lpcaComponents: 0,
			families: ["lambertian", "ward"],
			...filters,
		});
		expect(() => presetKnobs("ultra")).toThrow(
			"unknown quality preset ultra; known: full, balanced, fast, lobes",
		);
		expect(() => presetKnobs("toString")).toThrow("unknown quality preset");
	});

	it("a preset compiles the same defines as its knobs spelled out", () => {
		for (const [name, knobs] of Object.entries(QUALITY_PRESETS)) {
			expect(spmmDefines(manifest(), presetKnobs(name)).defines).toEqual(
				spmmDefines(manifest(), knobs).defines,
			);
		}
	});

	it("picks the edits among a material's fields", () => {
		expect(
			pickEdits({ id: "d", url: "u", tint: [1, 1, 1], residualStrength: 0, knobs: {}, families: [] }),
		).toEqual({
			tint: [1, 1, 1],
			residualStrength: 0,
		});
	});

	describe("the filter knobs (issue 13)", () => {
		const levels = (n) =>
			Array.from({ length: n }, (_, k) => ({
				level: k,
				x: k ? 32 : 0,
				y: 0,
				width: 32 >> k,
				height: 32 >> k,
				clusters: 1,
				maxLobes: 1,
				lpcaComponents: 0,
				residualLayer: 0,
			}));
		const pyramid = (n) => ({ ...manifest(), levels: levels(n) });
		const defines = (m, knobs) => {
			const { SPMM_FILTER, SPMM_LEVELS } = spmmDefines(m, knobs).defines;
			return { SPMM_FILTER, SPMM_LEVELS };
		};

		it("default to the stochastic filter over every level of the pyramid", () => {
			expect(defines(pyramid(6))).toEqual({ SPMM_FILTER: 1, SPMM_LEVELS: 6 });
			expect(spmmDefines(pyramid(6)).knobs).toMatchObject({ filter: "stochastic", pyramid: true });
		});

		it("compile one level with the nearest filter, without the pyramid, or without levels", () => {
			expect(defines(pyramid(6), { filter: "nearest" })).toEqual({ SPMM_FILTER: 0, SPMM_LEVELS: 1 });
			expect(defines(pyramid(6), { pyramid: false })).toEqual({ SPMM_FILTER: 1, SPMM_LEVELS: 1 });
			expect(defines(manifest())).toEqual({ SPMM_FILTER: 1, SPMM_LEVELS: 1 });
			expect(defines(pyramid(1))).toEqual({ SPMM_FILTER: 1, SPMM_LEVELS: 1 });
			// Clamped to what is packed: no levels, no pyramid, whatever the knob says.
			expect(spmmDefines(manifest(), { pyramid: true }).knobs.pyramid).toBe(false);
			expect(spmmDefines(pyramid(6), { filter: "nearest" }).knobs).toMatchObject({
				filter: "nearest",
				pyramid: true,
			});
		});

		it("compile the bilinear reference over level 0 alone, whatever the pyramid knob", () => {
			expect(defines(pyramid(6), { filter: "bilinear" })).toEqual({ SPMM_FILTER: 2, SPMM_LEVELS: 1 });
			expect(defines(pyramid(6), { filter: "bilinear", pyramid: true })).toEqual({
				SPMM_FILTER: 2,
				SPMM_LEVELS: 1,
			});
			expect(defines(manifest(), { filter: "bilinear" })).toEqual({ SPMM_FILTER: 2, SPMM_LEVELS: 1 });
			expect(spmmDefines(pyramid(6), { filter: "bilinear" }).knobs).toMatchObject({ filter: "bilinear" });
		});

		it("are the scene schema's knobs.filter enum", () => {
			expect(Object.keys(FILTERS).sort()).toEqual(
				[...sceneSchema.definitions.knobs.properties.filter.enum].sort(),
			);
		});

		it("keep their values under every preset, which leaves them alone", () => {
			for (const preset of PRESET_NAMES) {
				expect(effectiveKnobs(pyramid(3), preset, { filter: "nearest" }).filter, preset).toBe("nearest");
				expect(defines(pyramid(3), presetKnobs(preset)), preset).toEqual({ SPMM_FILTER: 1, SPMM_LEVELS: 3 });
			}
		});

		it("refuse an unknown filter and a pyramid that is not a boolean", () => {
			expect(() => spmmDefines(manifest(), { filter: "trilinear" })).toThrow(
				"filter trilinear: expected stochastic, nearest or bilinear",
			);
			expect(() => spmmDefines(manifest(), { filter: "toString" })).toThrow("filter toString");
			expect(() => spmmDefines(manifest(), { pyramid: 1 })).toThrow("pyramid 1: expected true or false");
		});

		it("are limited by the material's levels", () => {
			expect(knobLimits(pyramid(5))).toMatchObject({
				filter: ["nearest", "stochastic", "bilinear"],
				levels: 5,
			});
		});
	});

	describe("the relief knobs (issue 14)", () => {
		const relief = (fields, shadowing = true) => ({
			...manifest(),
			relief: { heightMax: 2.5, shadowing, softness: 0.1, ...fields },
		});
		const defines = (m, knobs) => {
			const { SPMM_PARALLAX, SPMM_SHADOWING } = spmmDefines(m, knobs).defines;
			return { SPMM_PARALLAX, SPMM_SHADOWING };
		};
		const relieved = (m, knobs) => {
			const { parallaxSteps, shadowing } = spmmDefines(m, knobs).knobs;
			return { parallaxSteps, shadowing };
		};

		it("default to the manifest's steps and its shadowing", () => {
			expect(relieved(relief({ steps: 12 }))).toEqual({ parallaxSteps: 12, shadowing: true });
			expect(defines(relief({ steps: 12 }))).toEqual({ SPMM_PARALLAX: 1, SPMM_SHADOWING: 1 });
			expect(relieved(relief({ steps: 12 }, false))).toEqual({ parallaxSteps: 12, shadowing: false });
			expect(defines(relief({ steps: 12 }, false))).toEqual({ SPMM_PARALLAX: 1, SPMM_SHADOWING: 0 });
			// relief.steps absent: the default the manifest schema states.
			const schema = JSON.parse(readFileSync("schemas/manifest.schema.json", "utf8"));
			const stated = Number(/absent: (\d+)/.exec(schema.properties.relief.properties.steps.description)[1]);
			expect(relieved(relief({})).parallaxSteps).toBe(stated);
		});

		it("compile today's shader without relief, whatever the knobs say", () => {
			for (const knobs of [{}, { parallaxSteps: 16, shadowing: true }]) {
				expect(relieved(manifest(), knobs)).toEqual({ parallaxSteps: 0, shadowing: false });
				expect(defines(manifest(), knobs)).toEqual({ SPMM_PARALLAX: 0, SPMM_SHADOWING: 0 });
			}
		});

		it("compile neither the march nor the shadowing at 0 steps", () => {
			expect(relieved(relief({ steps: 8 }), { parallaxSteps: 0, shadowing: true })).toEqual({
				parallaxSteps: 0,
				shadowing: false,
			});
			expect(defines(relief({ steps: 8 }), { parallaxSteps: 0 })).toEqual({
				SPMM_PARALLAX: 0,
				SPMM_SHADOWING: 0,
			});
		});

		it("take any step count from 0 to the shader's loop bound, and shadowing off or on", () => {
			const source = readFileSync("shaders/parallax.glsl", "utf8");
			const bound = Number(/#define SPMM_PARALLAX_MAX_STEPS (\d+)/.exec(source)[1]);
			expect(sceneSchema.definitions.knobs.properties.parallaxSteps.maximum).toBe(bound);
			expect(knobLimits(relief({})).parallaxSteps).toBe(bound);
			for (const steps of [1, 3, bound]) {
				expect(relieved(relief({ steps: 8 }), { parallaxSteps: steps }).parallaxSteps).toBe(steps);
			}
			expect(defines(relief({}), { shadowing: false })).toEqual({ SPMM_PARALLAX: 1, SPMM_SHADOWING: 0 });
			// No horizon map: shadowing stays off.
			expect(defines(relief({}, false), { shadowing: true })).toEqual({
				SPMM_PARALLAX: 1,
				SPMM_SHADOWING: 0,
			});
		});

		it("keep their values under every preset", () => {
			for (const preset of PRESET_NAMES) {
				expect(effectiveKnobs(relief({ steps: 8 }), preset, { parallaxSteps: 5 }), preset).toMatchObject({
					parallaxSteps: 5,
					shadowing: true,
				});
			}
		});

		it("refuse a step count that is not a whole number in range, and a shadowing that is not a boolean", () => {
			for (const steps of [-1, 2.5, 65, "8", Number.NaN]) {
				expect(() => spmmDefines(relief({}), { parallaxSteps: steps }), String(steps)).toThrow(
					`parallaxSteps ${steps}: expected a whole number from 0 to 64`,
				);
			}
			// Refused for a material without relief too: the knob is wrong, not clamped.
			expect(() => spmmDefines(manifest(), { parallaxSteps: 99 })).toThrow("parallaxSteps 99");
			expect(() => spmmDefines(relief({}), { shadowing: 1 })).toThrow("shadowing 1: expected true or false");
		});

		it("compile the relief method: 1 rectified (also where absent), 2 reprojection, never shadowing with it", () => {
			// The values the manifest schema allows, each with its define.
			const schema = JSON.parse(readFileSync("schemas/manifest.schema.json", "utf8"));
			expect(schema.properties.relief.properties.method.enum).toEqual(Object.keys(RELIEF_METHODS));
			expect(defines(relief({ method: "rectified" }))).toEqual({ SPMM_PARALLAX: 1, SPMM_SHADOWING: 1 });
			expect(defines(relief({}))).toEqual(defines(relief({ method: "rectified" })));
			const reprojection = relief({ method: "reprojection", steps: 12 }, false);
			expect(defines(reprojection)).toEqual({ SPMM_PARALLAX: 2, SPMM_SHADOWING: 0 });
			expect(relieved(reprojection)).toEqual({ parallaxSteps: 12, shadowing: false });
			expect(defines(reprojection, { parallaxSteps: 0 })).toEqual({ SPMM_PARALLAX: 0, SPMM_SHADOWING: 0 });
			// Shadowing asked for, even with a (refused) shadowing manifest: clamped to false.
			const shadowed = relief({ method: "reprojection" }, true);
			expect(relieved(shadowed, { shadowing: true })).toEqual({ parallaxSteps: 8, shadowing: false });
			expect(defines(shadowed, { shadowing: true })).toEqual({ SPMM_PARALLAX: 2, SPMM_SHADOWING: 0 });
			expect(knobLimits(shadowed)).toMatchObject({ parallaxSteps: 64, shadowing: false });
			expect([reliefMethod(manifest()), reliefMethod(relief({})), reliefMethod(reprojection)]).toEqual([
				null,
				"rectified",
				"reprojection",
			]);
		});

		it("are limited by the material's relief and horizon map", () => {
			expect(knobLimits(relief({}))).toMatchObject({ parallaxSteps: 64, shadowing: true });
			expect(knobLimits(relief({}, false))).toMatchObject({ parallaxSteps: 64, shadowing: false });
			expect(knobLimits(manifest())).toMatchObject({ parallaxSteps: 0, shadowing: false });
		});
	});
});
