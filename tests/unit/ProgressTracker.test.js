import { describe, expect, it } from "vitest";
import { ProgressTracker } from "../../src/viewer/ProgressTracker.js";

// One monotonic progress figure over a load's files (issue 16; src/viewer/ProgressTracker.js).
describe("ProgressTracker", () => {
	it("weighs tasks by their bytes and holds back the share of tasks whose size is unknown", () => {
		const t = new ProgressTracker(["model", "a", "b"]);
		expect(t.update("a", 0, 900)).toBe(0);
		expect(t.update("model", 50, 100)).toBeCloseTo((50 / 1000) * (2 / 3));
		const before = t.value;
		expect(t.update("b", 0, 1000)).toBe(before); // its size lowers the raw share (50 / 2000): held
		expect(t.update("b", 0, 3000)).toBe(before); // a larger size would lower it: held
		expect(t.update("b", 0, 1000)).toBe(before); // sizes never shrink
		expect(t.update("a", 900, 900)).toBeCloseTo(950 / 4000);
		expect(t.update("model", 100, 100)).toBeCloseTo(1000 / 4000);
		expect(t.update("b", 3000, 3000)).toBe(1);
	});

	it("never goes down, whatever order the reports come in", () => {
		const t = new ProgressTracker(["a", "b", "c"]);
		const seen = [];
		const reports = [
			["a", 10, 100],
			["b", 5, 10],
			["c", 0, 10000],
			["a", 100, 100],
			["b", 3, 10], // a stale report
			["c", 5000, 10000],
			["b", 10, 10],
			["c", 10000, 10000],
		];
		for (const [key, loaded, total] of reports) seen.push(t.update(key, loaded, total));
		for (let i = 1; i < seen.length; i++) expect(seen[i]).toBeGreaterThanOrEqual(seen[i - 1]);
		expect(seen.at(-1)).toBe(1);
		expect(seen.slice(0, -1).every((v) => v < 1)).toBe(true);
	});

	it("reaches 1 only when every expected task is done, and finish() completes one", () => {
		const t = new ProgressTracker(["a", "b"]);
		expect(t.update("a", 10, 10)).toBe(0.5);
		expect(t.finish("b")).toBe(1);
		const unexpected = new ProgressTracker();
		expect(unexpected.update("x", 5, 0)).toBe(0); // no size known: nothing to say yet
		expect(unexpected.update("x", 5, 10)).toBe(0.5);
	});
});
