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
import { FILTERS, QUALITY_PRESETS, spmmDefines } from "../../src/material/spmmDefines.js";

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
		expect(presetKnobs("fast", { maxLobes: 3 }, { residual: "lpca" })).toEqual({
			maxLobes: 3,
			residual: "lpca",
			lpcaComponents: 0,
		});
		const filters = { filter: "stochastic", pyramid: false }; // the defaults; one level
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
});
