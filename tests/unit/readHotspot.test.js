import { describe, expect, it } from "vitest";
import { MAX_LABEL_LENGTH, readHotspot } from "../../src/element/readHotspot.js";

// readHotspot (issue 17): the checks of a hotspot, each failure naming the field.
describe("readHotspot", () => {
	it("copies a hotspot, normalises its normal, keeps the label as text", () => {
		const spec = { id: "toe", position: [0.1, 0, 0], normal: [0, 0, 2], label: "<b>toe</b>" };
		expect(readHotspot(spec)).toEqual({
			id: "toe",
			position: [0.1, 0, 0],
			normal: [0, 0, 1],
			label: "<b>toe</b>",
		});
		expect(readHotspot({ id: "a", position: [0, 0, 0] })).toEqual({
			id: "a",
			position: [0, 0, 0],
			normal: null,
			label: "",
		});
	});

	it.each([
		["no id", { position: [0, 0, 0] }, "field id"],
		["an id with a space", { id: "a b", position: [0, 0, 0] }, "field id"],
		["two numbers", { id: "a", position: [0, 0] }, "field position"],
		["a NaN", { id: "a", position: [0, Number.NaN, 0] }, "field position"],
		["a zero normal", { id: "a", position: [0, 0, 0], normal: [0, 0, 0] }, "field normal"],
		["a label that is not text", { id: "a", position: [0, 0, 0], label: { html: "x" } }, "field label"],
		[
			"a long label",
			{ id: "a", position: [0, 0, 0], label: "x".repeat(MAX_LABEL_LENGTH + 1) },
			"at most 200",
		],
		["an unknown field", { id: "a", position: [0, 0, 0], html: "<b>" }, "unknown field html"],
	])("refuses %s", (_, spec, message) => {
		expect(() => readHotspot(spec, "addHotspot")).toThrow(`addHotspot: `);
		expect(() => readHotspot(spec, "addHotspot")).toThrow(message);
	});
});
