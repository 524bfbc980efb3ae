import { PRESET_NAMES } from "../../material/knobs.js";
import { MAX_SAMPLES } from "../../viewer/Viewer.js";
import { el, integerInput, row, section, select } from "./panelElements.js";

/**
 * The quality preset of every material (QUALITY_PRESETS) and the samples per pixel the viewer
 * accumulates (docs/rendering.md). `onChange()` runs after a preset change, so that the material
 * section shows the knobs the preset gives.
 */
export function qualitySection(viewer, { guard, onChange }) {
	const preset = select(
		PRESET_NAMES,
		viewer.quality,
		guard((name) => {
			viewer.setQuality(name);
			onChange();
		}),
	);
	const samples = integerInput(
		1,
		MAX_SAMPLES,
		viewer.samples,
		guard((n) => viewer.setSamples(n)),
	);
	const node = section(
		"Quality",
		row("preset", preset),
		row("samples per pixel", samples),
		el("p", { className: "panel-note", text: "A material's own knobs (Material) stay on top of it." }),
	);
	return {
		node,
		update: () => {
			preset.value = viewer.quality;
			samples.value = viewer.samples;
		},
	};
}
