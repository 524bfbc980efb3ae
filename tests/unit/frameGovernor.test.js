import { describe, expect, it } from "vitest";
import {
	DOWN_TARGET,
	governFrame,
	initialGovernor,
	MAX_RENDER_SCALE,
	MIN_RENDER_SCALE,
	RENDER_SCALE_STEP,
	snapScale,
	UP_MARGIN,
} from "../../src/viewer/frameGovernor.js";

// The frame governor (src/viewer/frameGovernor.js) against a simulated renderer whose frame time
// is a fixed part plus a part proportional to the pixels (s²), with and without the fast preset.
function simulate({ fullMs, fixedMs = 0, fastShare = 1, budgetMs, frames = 40, start = initialGovernor() }) {
	let state = start;
	const history = [];
	for (let i = 0; i < frames; i++) {
		const frameMs = (fixedMs + fullMs * state.scale ** 2) * (state.fast ? fastShare : 1);
		history.push({ ...state, frameMs });
		state = governFrame(state, { frameMs, budgetMs });
	}
	return { state, history };
}

describe("frameGovernor", () => {
	it("starts at full scale and the scene's quality", () => {
		expect(initialGovernor()).toEqual({ scale: 1, fast: false });
		expect(initialGovernor(0.3)).toEqual({ scale: 0.25, fast: false });
	});

	it("keeps scales on the grid of eighths from 0.25 to 1", () => {
		expect(snapScale(0.3)).toBe(0.25);
		expect(snapScale(0.42)).toBe(0.375);
		expect(snapScale(0.01)).toBe(MIN_RENDER_SCALE);
		expect(snapScale(7)).toBe(MAX_RENDER_SCALE);
		expect(snapScale(Number.NaN)).toBe(MAX_RENDER_SCALE);
		const { history } = simulate({ fullMs: 80, budgetMs: 33, frames: 10 });
		for (const { scale } of history) {
			expect(scale).toBeGreaterThanOrEqual(MIN_RENDER_SCALE);
			expect(scale).toBeLessThanOrEqual(MAX_RENDER_SCALE);
			expect(Number.isInteger(scale / RENDER_SCALE_STEP)).toBe(true);
		}
	});

	it("meets the budget after one frame when the scale can, at the largest scale that does", () => {
		const { state, history } = simulate({ fullMs: 100, budgetMs: 33 });
		expect(history[1].frameMs).toBeLessThanOrEqual(33);
		// 100 · s² ≤ 0.9 · 33 → s ≤ 0.545: the grid's 0.5, not a smaller one.
		expect(state).toEqual({ scale: 0.5, fast: false });
		expect(history.slice(1).every((h) => h.frameMs <= 33)).toBe(true);
	});

	it("stays at full scale when frames are within the budget", () => {
		const { history } = simulate({ fullMs: 20, budgetMs: 33 });
		expect(history.every((h) => h.scale === 1 && !h.fast)).toBe(true);
	});

	it("never goes below 0.25; over the budget there, it switches to the fast preset", () => {
		const { history, state } = simulate({ fullMs: 2000, budgetMs: 33, fastShare: 0.2 });
		expect(history[1]).toMatchObject({ scale: MIN_RENDER_SCALE, fast: false }); // measured first
		expect(history[2]).toMatchObject({ scale: MIN_RENDER_SCALE, fast: true });
		expect(state.fast).toBe(true); // until the interaction ends
		expect(Math.min(...history.map((h) => h.scale))).toBe(MIN_RENDER_SCALE);
	});

	it("does not switch to the fast preset while a smaller scale may still meet the budget", () => {
		const { history } = simulate({ fullMs: 400, budgetMs: 33 });
		expect(history.every((h) => !h.fast)).toBe(true); // 400 · 0.25² = 25 ms
	});

	it("steps up again when frames get cheaper (the fast preset), one step at a time", () => {
		const start = { scale: MIN_RENDER_SCALE, fast: true };
		const { history } = simulate({ fullMs: 40, budgetMs: 33, start, frames: 12 });
		const scales = history.map((h) => h.scale);
		for (let i = 1; i < scales.length; i++) {
			expect(scales[i] - scales[i - 1]).toBeLessThanOrEqual(RENDER_SCALE_STEP);
		}
		expect(scales.at(-1)).toBeGreaterThan(MIN_RENDER_SCALE);
		expect(40 * scales.at(-1) ** 2).toBeLessThanOrEqual(33);
	});

	it("does not oscillate: with a fixed cost, or ±8 % noise, the scale settles", () => {
		for (const fixedMs of [0, 5, 15]) {
			for (const fullMs of [34, 45, 60, 90, 150, 300]) {
				const { history } = simulate({ fullMs, fixedMs, budgetMs: 33, frames: 30 });
				const tail = history.slice(10).map((h) => h.scale);
				expect(new Set(tail).size, `fixed ${fixedMs}, full ${fullMs}`).toBe(1);
			}
		}
		let state = initialGovernor();
		const scales = [];
		let seed = 1;
		const noise = () => {
			seed = (seed * 16807) % 2147483647;
			return 1 + 0.16 * (seed / 2147483647 - 0.5);
		};
		for (let i = 0; i < 200; i++) {
			state = governFrame(state, { frameMs: 100 * state.scale ** 2 * noise(), budgetMs: 33 });
			scales.push(state.scale);
		}
		const changes = scales.slice(20).filter((s, i, a) => i > 0 && s !== a[i - 1]).length;
		expect(changes).toBe(0);
		expect(DOWN_TARGET).toBeGreaterThan(UP_MARGIN); // what keeps it from oscillating
	});

	it("ignores a frame time that is not a positive number", () => {
		const state = { scale: 0.5, fast: false };
		for (const frameMs of [0, -1, Number.NaN, Number.POSITIVE_INFINITY, undefined]) {
			expect(governFrame(state, { frameMs, budgetMs: 33 })).toEqual(state);
		}
	});
});
