// The frame governor (issue 13, "A frame budget while the user interacts"): while the user
// drags or zooms, the viewer renders one sample a frame at a render scale s (a fraction of the
// drawing buffer's width and height) chosen so that frames meet the budget, and, when even the
// smallest scale is over it, with the cheaper preset "fast". Pure logic: the viewer measures, this
// decides (tests/unit/frameGovernor.test.js).
//
// The cost model is that a frame's time is proportional to its pixels, s². Hysteresis keeps it
// from oscillating: a lowered scale aims at DOWN_TARGET of the budget, and a step up needs its
// predicted time within UP_MARGIN < DOWN_TARGET of it, so the scale just lowered from is never
// taken back by the next frame unless frames really got cheaper.

/** Render scale bounds and step (fractions of the drawing buffer's width and height). */
export const MIN_RENDER_SCALE = 0.25;
export const MAX_RENDER_SCALE = 1;
export const RENDER_SCALE_STEP = 1 / 8;
/** A lowered scale aims at this share of the budget. */
export const DOWN_TARGET = 0.9;
/** A step up is taken only when its predicted frame time is within this share of the budget. */
export const UP_MARGIN = 0.7;
/** The budget when the scene gives none (frameBudgetMs), in milliseconds: about 30 frames a second. */
export const DEFAULT_FRAME_BUDGET_MS = 33;

const SCALES = Array.from(
	{ length: Math.round((MAX_RENDER_SCALE - MIN_RENDER_SCALE) / RENDER_SCALE_STEP) + 1 },
	(_, i) => MIN_RENDER_SCALE + i * RENDER_SCALE_STEP,
); // 0.25, 0.375, …, 1: exact in binary

/** The governor at the start of an interaction: full scale, the scene's own quality. */
export function initialGovernor(scale = MAX_RENDER_SCALE) {
	return { scale: snapScale(scale), fast: false };
}

/** `s` on the grid of scales (the nearest one, within the bounds). */
export function snapScale(s) {
	if (!Number.isFinite(s)) return MAX_RENDER_SCALE;
	return SCALES.reduce((best, x) => (Math.abs(x - s) < Math.abs(best - s) ? x : best));
}

/**
 * The governor's next state after a frame of `frameMs` rendered at `state.scale`:
 * {scale, fast}. Over the budget, the largest scale predicted to take at most DOWN_TARGET of it
 * (at least MIN_RENDER_SCALE); already at MIN_RENDER_SCALE and over it, `fast` (the cheaper
 * preset), which stays until the interaction ends (initialGovernor). Well under it, one step up.
 * A frame time that is not a positive number changes nothing.
 */
export function governFrame(state, { frameMs, budgetMs = DEFAULT_FRAME_BUDGET_MS }) {
	if (!(frameMs > 0) || !Number.isFinite(frameMs) || !(budgetMs > 0)) return { ...state };
	const predicted = (s) => frameMs * (s / state.scale) ** 2;
	if (frameMs > budgetMs) {
		if (state.scale <= MIN_RENDER_SCALE) return { scale: MIN_RENDER_SCALE, fast: true };
		const fits = SCALES.filter((s) => s <= state.scale && predicted(s) <= DOWN_TARGET * budgetMs);
		return { scale: fits.length ? fits[fits.length - 1] : MIN_RENDER_SCALE, fast: state.fast };
	}
	const up = SCALES.find((s) => s > state.scale);
	if (up !== undefined && predicted(up) <= UP_MARGIN * budgetMs) return { scale: up, fast: state.fast };
	return { ...state };
}
