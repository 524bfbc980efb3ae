// The settings of the relief benchmark (issue 14, bench/between/benchReliefFrame.mjs): the relief
// material's knobs parallaxSteps and shadowing (docs/scene.md, "Relief"). 0 steps compiles the
// march out: the shader of before issue 14 (shadowing comes back false there), the baseline of
// every frame-time ratio; 8 is the fit's default recommendation.

const relief = (steps, shadowing) => ({
	key: `steps${steps}${shadowing ? "-shadowing" : ""}`,
	label:
		steps === 0 ? "0 steps (no march: before issue 14)" : `${steps} steps${shadowing ? " + shadowing" : ""}`,
	material: "relief",
	knobs: { parallaxSteps: steps, shadowing },
});

/** Timed, in this order each round (shadowing toggles recompile: twice a round). */
export const TIMED_SETTINGS = [
	{ key: "flat", label: "a material without relief (demo-weave)", material: "flat", knobs: {} },
	relief(0, false),
	...[4, 8, 16, 32].map((n) => relief(n, false)),
	...[32, 16, 8, 4].map((n) => relief(n, true)),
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
