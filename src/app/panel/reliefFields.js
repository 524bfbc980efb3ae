import { knobLimits } from "../../material/knobs.js";
import { checkbox, group, integerInput, row } from "./panelElements.js";

/**
 * The relief knobs of material `id` (issue 14; docs/scene.md, "Relief"): the parallax march's
 * steps (0 compiles it out) and the horizon shadowing, for a material with relief (manifest
 * field relief; none: an empty list). Shadowing is greyed out where the material has no horizon
 * map or the march is off. A change sets the material's own knob, then `onChange()` runs.
 */
export function reliefFields(viewer, id, { guard, onChange }) {
	const limits = knobLimits(viewer.materials.get(id).asset.manifest);
	if (limits.parallaxSteps === 0) return [];
	const knobs = viewer.effectiveKnobs(id);
	const set = guard((change) => {
		viewer.setMaterialKnobs(id, change);
		onChange();
	});
	const box = checkbox(knobs.shadowing, (shadowing) => set({ shadowing }));
	box.disabled = !limits.shadowing || knobs.parallaxSteps === 0;
	return [
		group(
			"relief (recompile)",
			row(
				`parallax steps (0 to ${limits.parallaxSteps})`,
				integerInput(0, limits.parallaxSteps, knobs.parallaxSteps, (n) => set({ parallaxSteps: n })),
			),
			row("shadowing", box),
		),
	];
}
