import manifestSchema from "../../schemas/manifest.schema.json" with { type: "json" };
import { MAX_LOBES_PER_TEXEL } from "./constants.js";
import { familyDefines } from "./lobeFamilies.js";
import { DEFAULT_RELIEF_STEPS } from "./validateRelief.js";

/** The residual modes in increasing cost, and the value of SPMM_RESIDUAL_MODE for each. */
export const RESIDUAL_MODES = Object.freeze({ none: 0, mean: 1, lpca: 2 });

/**
 * The texture filters and the value of SPMM_FILTER for each (issue 13): "stochastic" picks one
 * texel a sample from the pixel's footprint (shaders/texel_select.glsl; Pharr et al. 2024),
 * "nearest" reads the level-0 texel under the uv, "bilinear" shades the four level-0 texels
 * around the uv and blends them (4 texel evaluations a sample, about 4× the cost; a reference).
 */
export const FILTERS = Object.freeze({ nearest: 0, stochastic: 1, bilinear: 2 });

/**
 * The relief methods of manifest field relief.method (issue 14; docs/format.md, "Relief") and the
 * value of SPMM_PARALLAX for each: "rectified" shades the SPMM fitted to the rectified BTF at the
 * marched surface point, "reprojection" the SPMM fitted to the BTF as measured at the surface point
 * reprojected along each of the pixel's three measured view vertices (shaders/reprojection.glsl).
 */
export const RELIEF_METHODS = Object.freeze({ rectified: 1, reprojection: 2 });

/** A manifest's relief method: relief.method, "rectified" where absent (null without relief). */
export function reliefMethod(manifest) {
	return manifest.relief ? (manifest.relief.method ?? "rectified") : null;
}

/** The most march steps the knob parallaxSteps takes (shaders/parallax.glsl's loop bound). */
export const MAX_PARALLAX_STEPS = 64;

/** The most LPCA components a manifest may hold (schemas/manifest.schema.json). */
const MAX_LPCA_COMPONENTS = manifestSchema.properties.model.properties.lpcaComponents.maximum;

/**
 * Render-time quality presets: each names a full set of the knobs maxLobes, residual and
 * lpcaComponents (families: all packed), clamped by spmmDefines to what a material packs, so
 * "full" uses everything packed. The pack tiers of `spmm pack --quality` ship what these use.
 * The filter knobs (filter, pyramid) are not part of any preset: they keep their own values
 * (by default stochastic over the pyramid) whatever the preset.
 */
export const QUALITY_PRESETS = {
	full: { maxLobes: MAX_LOBES_PER_TEXEL, residual: "lpca", lpcaComponents: MAX_LPCA_COMPONENTS },
	balanced: { maxLobes: MAX_LOBES_PER_TEXEL, residual: "lpca", lpcaComponents: 2 },
	// Issue 18: the old fast (≤ 2 lobes, mean residual) was off the measured Pareto front of
	// (time, image error), 8.5 dB lost for 0.68× the time; one LPCA term is on it (npm run bench).
	fast: { maxLobes: MAX_LOBES_PER_TEXEL, residual: "lpca", lpcaComponents: 1 },
	lobes: { maxLobes: MAX_LOBES_PER_TEXEL, residual: "none", lpcaComponents: 0 },
};

/**
 * What a material compiles with: the knobs clamped to what the manifest packs, and the GLSL
 * defines of shaders/evaluate_spmm.glsl (a scene compiles only what it uses: the families
 * present, the largest lobe count, the LPCA components in use, the residual mode) and of
 * shaders/texel_select.glsl: SPMM_FILTER (FILTERS) and SPMM_LEVELS, the pyramid levels compiled
 * in (the manifest's levels with the stochastic filter and pyramid on, else 1). The knob
 * `pyramid` comes back false where the material has one level.
 *
 * Relief (issue 14; manifest field relief): SPMM_PARALLAX compiles the parallax march of
 * shaders/parallax.glsl (parallaxSteps steps, a uniform; default the manifest's relief.steps)
 * with the relief method (RELIEF_METHODS: 1 rectified, 2 reprojection), SPMM_SHADOWING 1 the
 * horizon visibility of shaders/horizon_visibility.glsl (shadowing; default relief.shadowing).
 * parallaxSteps 0 is the shader of before issue 14, with neither (shadowing comes back false: the
 * visibility is of the surface point the march finds, and the model's numpy twin applies it with
 * the march only). A material without relief clamps them to 0 and false, one without the horizon
 * map (every reprojection material) shadowing to false.
 *
 * @param {object} manifest - a validated manifest (version 2)
 * @param {{maxLobes?: number, residual?: "none"|"mean"|"lpca", lpcaComponents?: number,
 *   families?: string[], filter?: "stochastic"|"nearest"|"bilinear", pyramid?: boolean,
 *   parallaxSteps?: number, shadowing?: boolean, unoptimised?: boolean|number}} [knobs] - families: the subset of the
 *   manifest's to keep (all); unoptimised: for `npm run bench` only, the shader without the
 *   optimisations, true or the bit flags of SPMM_UNOPTIMISED (shaders/evaluate_spmm.glsl)
 */
export function spmmDefines(manifest, knobs = {}) {
	const model = manifest.model;
	const maxLobes = Math.max(1, Math.min(knobs.maxLobes ?? model.maxLobes, model.maxLobes));
	let residual = knobs.residual ?? model.residual;
	if (!(residual in RESIDUAL_MODES))
		throw new Error(`residual mode ${residual}: expected none, mean or lpca`);
	if (RESIDUAL_MODES[residual] > RESIDUAL_MODES[model.residual]) residual = model.residual;
	const lpca =
		residual === "lpca"
			? Math.max(0, Math.min(knobs.lpcaComponents ?? model.lpcaComponents, model.lpcaComponents))
			: 0;
	const families = (knobs.families ?? model.families).filter((f) => model.families.includes(f));
	const filter = knobs.filter ?? "stochastic";
	if (!Object.hasOwn(FILTERS, filter))
		throw new Error(`filter ${filter}: expected stochastic, nearest or bilinear`);
	if (knobs.pyramid !== undefined && typeof knobs.pyramid !== "boolean")
		throw new Error(`pyramid ${knobs.pyramid}: expected true or false`);
	const levels = manifest.levels?.length ?? 1; // none: one level (src/material/materialLevels.js)
	const pyramid = (knobs.pyramid ?? true) && levels > 1;
	const { parallaxSteps, shadowing } = reliefKnobs(manifest, knobs);
	const defines = {
		SPMM_MAX_LOBES: maxLobes,
		SPMM_RESIDUAL_MODE: RESIDUAL_MODES[residual],
		SPMM_LPCA: lpca,
		SPMM_FILTER: FILTERS[filter],
		SPMM_LEVELS: filter === "stochastic" && pyramid ? levels : 1,
		SPMM_PARALLAX: parallaxSteps > 0 ? RELIEF_METHODS[reliefMethod(manifest)] : 0,
		SPMM_SHADOWING: shadowing ? 1 : 0,
		...familyDefines(families),
	};
	if (knobs.unoptimised) {
		const flags = knobs.unoptimised === true ? 7 : knobs.unoptimised;
		if (!Number.isInteger(flags) || flags < 1 || flags > 15)
			throw new Error(`unoptimised ${knobs.unoptimised}: expected true or bit flags 1…15`);
		defines.SPMM_UNOPTIMISED = flags;
	}
	return {
		knobs: { maxLobes, residual, lpcaComponents: lpca, families, filter, pyramid, parallaxSteps, shadowing },
		defines,
	};
}

/** The relief knobs (issue 14) checked, defaulted and clamped to what the material packs. */
function reliefKnobs(manifest, knobs) {
	const steps = knobs.parallaxSteps;
	if (steps !== undefined && !(Number.isInteger(steps) && steps >= 0 && steps <= MAX_PARALLAX_STEPS))
		throw new Error(`parallaxSteps ${steps}: expected a whole number from 0 to ${MAX_PARALLAX_STEPS}`);
	if (knobs.shadowing !== undefined && typeof knobs.shadowing !== "boolean")
		throw new Error(`shadowing ${knobs.shadowing}: expected true or false`);
	const relief = manifest.relief;
	if (!relief) return { parallaxSteps: 0, shadowing: false };
	const parallaxSteps = steps ?? relief.steps ?? DEFAULT_RELIEF_STEPS;
	// Reprojection never shadows (the fit kept the measured shadows; validateRelief refuses a
	// horizon map with it): clamped here too, so the define cannot be on without the texture.
	const shadowing =
		(knobs.shadowing ?? true) &&
		relief.shadowing &&
		reliefMethod(manifest) !== "reprojection" &&
		parallaxSteps > 0;
	return { parallaxSteps, shadowing };
}
