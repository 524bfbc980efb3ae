import { describe, expect, it } from "vitest";
import { previewUrl, slotChoices } from "../../src/app/slotChoices.js";

// The swatch rows of a scene (issue 16): one per assigned slot with alternatives, each choice
// with the preview.png beside its manifest (docs/format.md), the shown material always offered.
const BASE = "https://shop.example/materials/";
const urlOf = (id) => (id === "gone" ? null : `${BASE}${id}/manifest.json`);
const assignments = new Map([
	["shoe/upper", { model: "shoe", slot: "upper", material: "denim" }],
	["shoe/sole", { model: "shoe", slot: "sole", material: "corduroy" }],
	["shoe/tongue", { model: "shoe", slot: "tongue", material: "wool-knit", scale: 2 }],
]);

describe("slotChoices", () => {
	it("gives a row for each slot with alternatives, in the assignments' order", () => {
		const alternatives = new Map([
			["shoe/tongue", ["wool-knit", "denim"]],
			["shoe/upper", ["denim", "corduroy", "wool-knit"]],
		]);
		const rows = slotChoices(assignments, alternatives, urlOf);
		expect(rows.map((r) => [r.key, r.material, r.choices.map((c) => c.id)])).toEqual([
			["shoe/upper", "denim", ["denim", "corduroy", "wool-knit"]],
			["shoe/tongue", "wool-knit", ["wool-knit", "denim"]],
		]);
		expect(rows[0].choices[1].preview).toBe(`${BASE}corduroy/preview.png`);
		expect(rows[1]).toMatchObject({ model: "shoe", slot: "tongue" });
	});

	it("puts the shown material first when its alternatives leave it out", () => {
		const rows = slotChoices(assignments, new Map([["shoe/sole", ["leather"]]]), urlOf);
		expect(rows[0].choices.map((c) => c.id)).toEqual(["corduroy", "leather"]);
	});

	it("leaves out unknown materials, and rows with nothing to choose between", () => {
		expect(slotChoices(assignments, new Map([["shoe/sole", ["corduroy"]]]), urlOf)).toEqual([]);
		expect(slotChoices(assignments, new Map([["shoe/sole", ["gone"]]]), urlOf)).toEqual([]);
		expect(slotChoices(assignments, undefined, urlOf)).toEqual([]);
		expect(slotChoices(new Map(), new Map([["shoe/sole", ["leather"]]]), urlOf)).toEqual([]);
	});

	it("names the preview beside a manifest, whatever the manifest is called", () => {
		expect(previewUrl("https://x.example/m/wool/manifest.json?v=2")).toBe(
			"https://x.example/m/wool/preview.png",
		);
		expect(previewUrl("https://x.example/m/wool/abc123.manifest.json")).toBe(
			"https://x.example/m/wool/preview.png",
		);
	});
});
