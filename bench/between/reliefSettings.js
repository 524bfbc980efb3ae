// The settings of the relief benchmark (issue 14, bench/between/benchReliefFrame.mjs): the relief
// material's knobs parallaxSteps and shadowing (docs/scene.md, "Relief"). 0 steps compiles the
// march out: the shader of before issue 14 (shadowing comes back false there), the baseline of
// every frame-time ratio; 8 is the fit's default recommendation.

/**
 * The compiled variants, one material id (and one sample) each in the page: the knobs they load
 * with. A marching variant's step count changes as a uniform.
 */
export const VARIANTS = {
	flat: { material: "flat", knobs: {} },
	steps0: { material: "relief", knobs: { parallaxSteps: 0, shadowing: false } },
	march: { material: "relief", knobs: { parallaxSteps: 8, shadowing: false } },
	"march-shadowing": { material: "relief", knobs: { parallaxSteps: 8, shadowing: true } },
};

const relief = (steps, shadowing) => ({
	key: `steps${steps}${shadowing ? "-shadowing" : ""}`,
	label:
		steps === 0 ? "0 steps (no march: before issue 14)" : `${steps} steps${shadowing ? " + shadowing" : ""}`,
	variant: steps === 0 ? "steps0" : shadowing ? "march-shadowing" : "march",
	steps,
});

/** Timed: a frame of each in turn, pass after pass. */
export const TIMED_SETTINGS = [
	{ key: "flat", label: "the material without relief", variant: "flat", steps: 0 },
	relief(0, false),
	...[4, 8, 16, 32].map((n) => relief(n, false)),
	...[4, 8, 16, 32].map((n) => relief(n, true)),
];

/** Screenshots of each view. */
export const SCREEN_SETTINGS = [
	relief(0, false),
	relief(8, false),
	relief(8, true),
	relief(32, false),
	relief(32, true),
];

/** The PNG of a view under a setting: grazing-<θ>-<setting>.png. */
export function screenFile(view, setting) {
	return `grazing-${view.thetaDeg}-${setting.key}.png`;
}
