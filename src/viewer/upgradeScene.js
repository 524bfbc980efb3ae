import { SCENE_VERSION } from "./validateScene.js";

// The older forms of knobs that version 1 scenes and commands may still hold, and the one form
// the viewer works with (docs/scene.md, "Older forms"):
//
// - `quality` as a knobs object, {maxLobes?, residual?, lpcaComponents?}: the preset "full" with
//   those knobs, so `quality: {maxLobes: 2}` is `quality: "full", knobs: {maxLobes: 2}`;
// - `families` on a material (an edit, once): that material's `knobs.families`;
// - version 1 (issue 15): no environment (null), where version 2 without the field has the studio
//   environment ({}), as model-viewer opens in its neutral one.
//
// The viewer writes only the current form (getScene).

/** {quality, knobs} of a `quality` value in either form (undefined: the preset full, no knobs). */
export function upgradeQuality(quality = "full", knobs = {}) {
	return typeof quality === "string" ? { quality, knobs } : { quality: "full", knobs: { ...quality } };
}

/** A material's settings with an older `families` moved into its knobs. */
export function upgradeMaterial({ families, ...settings }) {
	if (families === undefined) return settings;
	return { ...settings, knobs: { ...settings.knobs, families } };
}

/** A validated scene (src/viewer/validateScene.js) in the current form; a copy. */
export function upgradeScene(scene) {
	const { quality, knobs, ...rest } = scene;
	const upgraded = upgradeQuality(quality, knobs);
	return {
		...rest,
		version: SCENE_VERSION,
		environment: scene.environment === undefined ? (scene.version === 1 ? null : {}) : scene.environment,
		materials: scene.materials.map(upgradeMaterial),
		quality: upgraded.quality,
		...(Object.keys(upgraded.knobs).length ? { knobs: upgraded.knobs } : {}),
	};
}
