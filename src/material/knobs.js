import { LOBE_FAMILIES } from "./lobeFamilies.js";
import {
	FILTERS,
	MAX_PARALLAX_STEPS,
	QUALITY_PRESETS,
	RESIDUAL_MODES,
	reliefMethod,
	spmmDefines,
} from "./spmmDefines.js";

// The two kinds of setting a material has (docs/scene.md). Knobs choose what the shader compiles
// (a change recompiles it): how many lobes, which residual, how many LPCA components, which lobe
// families, which texture filter (nearest, stochastic, or bilinear: a reference at 4× the cost)
// and whether it uses the prefiltered pyramid (issue 13), and for a material with relief (issue
// 14) the parallax march's steps and the horizon shadowing. Edits are uniforms (the next frame
// shows them): a tint, a roughness scale, a residual strength. A quality preset names one set of
// knobs (QUALITY_PRESETS); knobs given on top of it replace its values one by one, and every
// knob is clamped to what the material packs.

/** The knobs, in the order the panel shows them. */
export const KNOB_NAMES = Object.freeze([
	"maxLobes",
	"residual",
	"lpcaComponents",
	"families",
	"filter",
	"pyramid",
	"parallaxSteps",
	"shadowing",
]);

/** The live edits of a material. */
export const EDIT_NAMES = Object.freeze(["tint", "roughnessScale", "residualStrength"]);

/** The preset names, in the order the panel lists them. */
export const PRESET_NAMES = Object.freeze(Object.keys(QUALITY_PRESETS));

/**
 * What a material packs, and so the most each knob can give: its lobe count, the residual modes
 * up to its own, its LPCA components, its lobe families (in id order), the filters, its
 * pyramid levels (1 where it has none: the knob pyramid then changes nothing), the most parallax
 * steps (0 without relief) and whether it can shadow (its horizon map), from its manifest.
 */
export function knobLimits(manifest) {
	const model = manifest.model;
	const modes = Object.keys(RESIDUAL_MODES);
	return {
		maxLobes: model.maxLobes,
		residual: modes.slice(0, modes.indexOf(model.residual) + 1),
		lpcaComponents: model.lpcaComponents,
		families: LOBE_FAMILIES.filter((f) => model.families.includes(f)),
		filter: Object.keys(FILTERS),
		levels: manifest.levels?.length ?? 1,
		parallaxSteps: manifest.relief ? MAX_PARALLAX_STEPS : 0,
		shadowing: manifest.relief?.shadowing === true && reliefMethod(manifest) !== "reprojection",
	};
}

/**
 * The knobs a material compiles with under `preset` and the knob layers given (later ones win),
 * clamped to what it packs: {maxLobes, residual, lpcaComponents, families, filter, pyramid,
 * parallaxSteps, shadowing}.
 */
export function effectiveKnobs(manifest, preset, ...layers) {
	return spmmDefines(manifest, presetKnobs(preset, ...layers)).knobs;
}

/** The preset's knobs with the layers' on top; throws on an unknown preset. */
export function presetKnobs(preset, ...layers) {
	if (!Object.hasOwn(QUALITY_PRESETS, preset)) {
		throw new Error(`unknown quality preset ${preset}; known: ${PRESET_NAMES.join(", ")}`);
	}
	return Object.assign({ ...QUALITY_PRESETS[preset] }, ...layers);
}

/** The edits among a material's fields (a scene's materials[] entry, editMaterial's args). */
export function pickEdits(fields) {
	return Object.fromEntries(EDIT_NAMES.filter((n) => fields[n] !== undefined).map((n) => [n, fields[n]]));
}
