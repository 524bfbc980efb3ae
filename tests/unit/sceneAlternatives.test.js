import { readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";
import { upgradeScene } from "../../src/viewer/upgradeScene.js";
import { validateScene } from "../../src/viewer/validateScene.js";

// A slot's alternatives (issue 16: the app's swatch rows; docs/scene.md): ids of the scene's own
// materials, refused with the field named otherwise; kept by upgradeScene for the viewer.
const demo = () => JSON.parse(readFileSync("public/scenes/demo.json", "utf8"));

describe("assignments[].alternatives", () => {
	it("are offered by the demo for two slots, among its materials", () => {
		const scene = demo();
		const offered = Object.fromEntries(
			scene.assignments.filter((a) => a.alternatives).map((a) => [a.slot, a.alternatives]),
		);
		expect(offered).toEqual({ upper: ["denim", "corduroy", "wool-knit"], tongue: ["wool-knit", "denim"] });
		expect(validateScene(scene)).toBe(scene);
		expect(upgradeScene(scene).assignments[0].alternatives).toEqual(["denim", "corduroy", "wool-knit"]);
	});

	it("may list materials no slot shows (fetched only when chosen) and leave out the one shown", () => {
		const scene = demo();
		scene.materials.push({ id: "silk", url: "../materials/silk/manifest.json" });
		scene.assignments[1].alternatives = ["silk"];
		expect(validateScene(scene)).toBe(scene);
	});

	it.each([
		[
			"an id that is not among the scene's materials",
			(a) => (a.alternatives = ["denim", "silk"]),
			"s.json: field assignments/0/alternatives/1: no material silk among the scene's materials",
		],
		["an empty list", (a) => (a.alternatives = []), "s.json: field assignments/0/alternatives"],
		["an id twice", (a) => (a.alternatives = ["denim", "denim"]), "s.json: field assignments/0/alternatives"],
		["a bad id", (a) => (a.alternatives = ["../x"]), "s.json: field assignments/0/alternatives/0"],
		["not a list", (a) => (a.alternatives = "denim"), "s.json: field assignments/0/alternatives"],
		[
			"more than 32",
			(a) => (a.alternatives = Array.from({ length: 33 }, (_, i) => `m${i}`)),
			"s.json: field assignments/0/alternatives",
		],
	])("refuses %s, naming the field", (_, mutate, message) => {
		const scene = demo();
		mutate(scene.assignments[0]);
		expect(() => validateScene(scene, "s.json")).toThrow(message);
	});
});
