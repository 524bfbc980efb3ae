import { Color } from "three";
import { directionUniforms } from "./directionTexture.js";
import { materialLevels } from "./materialLevels.js";
import { DEFAULT_RELIEF_REFINEMENTS, DEFAULT_RELIEF_STEPS } from "./validateRelief.js";

/**
 * The uniforms of shaders/spmm_uniforms.glsl for a loaded SPMMAsset, with the first `levels`
 * pyramid levels (SPMM_LEVELS, src/material/spmmDefines.js: the arrays hold exactly what the
 * shader declares). spmmSample is `sampleUniform` when given (one {value} object shared by every
 * material, whose value the viewer sets before each frame), else a uniform of its own. The
 * relief's (issue 14, reliefUniforms) are there for every material, null and 0 without relief.
 *
 * @param {import("./SPMMLoader.js").SPMMAsset} asset
 * @param {{levels?: number, sampleUniform?: {value: number}}} [options]
 */
export function spmmUniforms(asset, { levels = 1, sampleUniform = { value: 0 } } = {}) {
	const t = asset.textures;
	return {
		spmmTexels: { value: t.texels },
		spmmLobes: { value: t.lobes },
		spmmLobeTable: { value: t.lobeTable },
		spmmTint: { value: new Color(1, 1, 1) },
		spmmRoughnessScale: { value: 1 },
		spmmResidualStrength: { value: 1 },
		spmmResidual: { value: t.residual ?? null },
		spmmLpca: { value: t.lpca ?? null },
		...levelUniforms(asset.manifest, levels),
		...reliefUniforms(asset),
		spmmSample: sampleUniform,
		spmmLodBias: { value: 0 },
		...directionUniforms("spmmLight", asset.light, asset.light.texture),
		...directionUniforms("spmmView", asset.view, asset.view.texture),
	};
}

/**
 * spmmLevelRect (x, y, width, height) and spmmLevelResidual (residual layer, LPCA components) of
 * a manifest's first `count` levels, as the flat Int32Arrays three passes to uniform4iv and
 * uniform2iv.
 */
export function levelUniforms(manifest, count = 1) {
	const levels = materialLevels(manifest);
	if (!Number.isInteger(count) || count < 1 || count > levels.length)
		throw new Error(`levelUniforms: ${count} levels of the ${levels.length} the material has`);
	const used = levels.slice(0, count);
	return {
		spmmLevelRect: { value: Int32Array.from(used.flatMap((l) => [l.x, l.y, l.width, l.height])) },
		spmmLevelResidual: { value: Int32Array.from(used.flatMap((l) => [l.residualLayer, l.lpcaComponents])) },
	};
}

/**
 * The relief's uniforms (issue 14; manifest field relief, shaders/spmm_uniforms.glsl): the height
 * and horizon textures, relief.heightMax, the march's steps (the manifest's; SPMMMaterial sets the
 * knob parallaxSteps' value) and refinements, the horizon visibility's softness (radians), and
 * for relief method reprojection the view directions' (x, y) (src/material/viewPoints.js).
 */
export function reliefUniforms(asset) {
	const relief = asset.manifest.relief;
	return {
		spmmHeight: { value: asset.textures.height ?? null },
		spmmHorizon: { value: asset.textures.horizon ?? null },
		spmmHeightMax: { value: relief?.heightMax ?? 0 },
		spmmParallaxSteps: { value: relief ? (relief.steps ?? DEFAULT_RELIEF_STEPS) : 0 },
		spmmParallaxRefinements: { value: relief ? (relief.refinements ?? DEFAULT_RELIEF_REFINEMENTS) : 0 },
		spmmHorizonSoftness: { value: relief?.softness ?? 0 },
		// Read only with relief method reprojection (SPMM_PARALLAX 2): three uploads no uniform
		// the program lacks.
		spmmViewPoints: { value: asset.view.pointsTexture ?? null },
	};
}
