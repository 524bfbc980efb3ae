import { describe, expect, it } from "vitest";
import { halton, jitter } from "../../src/viewer/jitter.js";

// The sub-pixel offsets of the accumulation (src/viewer/jitter.js): sample 0 at the centre, then
// Halton(2, 3) minus one half, which covers the pixel evenly from the first samples on.
describe("jitter", () => {
	it("puts sample 0 at the pixel centre and the next ones at Halton(2, 3) − 0.5", () => {
		expect(jitter(0)).toEqual([0, 0]);
		expect(jitter(1)).toEqual([0, 1 / 3 - 0.5]);
		expect(jitter(2)).toEqual([0.25 - 0.5, 2 / 3 - 0.5]);
		expect(jitter(3)).toEqual([0.75 - 0.5, 1 / 9 - 0.5]);
		expect(jitter(4)[0]).toBeCloseTo(0.125 - 0.5, 15);
		expect(halton(5, 3)).toBeCloseTo(7 / 9, 15); // 5 is 12 in base 3; mirrored, 0.21 in base 3 = 2/3 + 1/9
	});

	it("stays within [−0.5, 0.5)² and repeats no offset over 4096 samples", () => {
		const seen = new Set();
		for (let i = 0; i < 4096; i++) {
			const [x, y] = jitter(i);
			for (const v of [x, y]) {
				expect(v).toBeGreaterThanOrEqual(-0.5);
				expect(v).toBeLessThan(0.5);
			}
			seen.add(`${x},${y}`);
		}
		expect(seen.size).toBe(4096);
	});

	it("is low discrepancy: stratified along x, and within 0.01 of uniform over boxes", () => {
		// Samples 1 … 64 put exactly one offset in each of 64 columns (a radical inverse in base 2
		// is a (0, 1)-sequence); random offsets would leave about a third of them empty.
		const cells = new Map();
		for (let i = 1; i <= 64; i++) {
			const [x] = jitter(i);
			const cell = Math.floor((x + 0.5) * 64);
			cells.set(cell, (cells.get(cell) ?? 0) + 1);
		}
		expect(cells.size).toBe(64);
		// Star discrepancy of the 2-D point set over boxes anchored at the corner, against random
		// points: Halton's is O(log² n / n); 1024 samples stay within 0.01, far under random's ~0.03.
		const n = 1024;
		const points = Array.from({ length: n }, (_, i) => jitter(i).map((v) => v + 0.5));
		let worst = 0;
		for (let a = 1; a <= 16; a++) {
			for (let b = 1; b <= 16; b++) {
				const [u, v] = [a / 16, b / 16];
				const inside = points.filter(([x, y]) => x < u && y < v).length;
				worst = Math.max(worst, Math.abs(inside / n - u * v));
			}
		}
		expect(worst).toBeLessThan(0.01);
	});

	it("refuses a sample that is not a whole number ≥ 0", () => {
		expect(() => jitter(-1)).toThrow("jitter: sample -1");
		expect(() => jitter(1.5)).toThrow("jitter: sample 1.5");
	});
});
