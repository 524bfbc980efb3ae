import { fileSection } from "./panel/fileSection.js";
import { lightingSection } from "./panel/lightingSection.js";
import { lightSection } from "./panel/lightSection.js";
import { materialSection } from "./panel/materialSection.js";
import { el } from "./panel/panelElements.js";
import { qualitySection } from "./panel/qualitySection.js";
import { slotSection } from "./panel/slotSection.js";
import { statsSection } from "./panel/statsSection.js";

/**
 * The app's control panel (src/app/panel/): the quality preset, each material's knobs (within
 * what it packs) and edits, slot assignment, the environment, exposure and contact shadow, a
 * light editor (with shadow maps), model and scene files, a stats
 * readout. Builds it into `container` (default: a new aside in the body) and keeps it in step
 * with the viewer; `onError(message)` shows a message (the app's error panel). Returns
 * {refresh}, which redraws every section from the viewer's state.
 */
export function controlPanel(viewer, { container, onError = console.error } = {}) {
	const root =
		container ?? document.body.appendChild(el("aside", { id: "panel", ariaLabel: "Viewer controls" }));
	const guard =
		(fn) =>
		async (...args) => {
			try {
				await fn(...args);
			} catch (error) {
				onError(error.message);
			}
		};

	const stats = statsSection(viewer);
	const materials = materialSection(viewer, { guard });
	const quality = qualitySection(viewer, { guard, onChange: () => materials.render() });
	const slots = slotSection(viewer, { guard });
	const lights = lightSection(viewer);
	const lighting = lightingSection(viewer, { guard });
	const refresh = () => {
		lighting.render();
		quality.update();
		materials.render();
		slots.render();
		lights.render();
		stats.update();
	};
	const files = fileSection(viewer, { guard, onModel: () => slots.render(), onScene: refresh });

	root.replaceChildren(
		quality.node,
		materials.node,
		slots.node,
		lighting.node,
		lights.node,
		files,
		stats.node,
	);
	refresh();
	return { refresh };
}
