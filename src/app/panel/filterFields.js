import { checkbox, group, row, select } from "./panelElements.js";

const FILTERS = ["stochastic", "nearest", "bilinear"]; // the scene schema's knobs.filter

/**
 * The texture filtering knobs of material `id` (issue 13; docs/scene.md): the filter, and whether
 * the stochastic filter uses the material's prefiltered pyramid. Shown as far as the knobs in
 * effect hold them (none: an empty list). A change sets the material's own knob, then
 * `onChange()` runs.
 */
export function filterFields(viewer, id, { guard, onChange }) {
	const knobs = viewer.effectiveKnobs(id);
	if (knobs.filter === undefined && knobs.pyramid === undefined) return [];
	const set = guard((change) => {
		viewer.setMaterialKnobs(id, change);
		onChange();
	});
	const levels = viewer.materials.get(id).asset.manifest.levels?.length ?? 1;
	const rows = [];
	if (knobs.filter !== undefined) {
		rows.push(
			row(
				"filter",
				select(FILTERS, knobs.filter, (filter) => set({ filter })),
			),
		);
	}
	if (knobs.pyramid !== undefined) {
		const box = checkbox(knobs.pyramid, (pyramid) => set({ pyramid }));
		box.disabled = levels < 2 || knobs.filter !== "stochastic"; // only it reads the levels
		rows.push(row(`pyramid (${levels} level${levels === 1 ? "" : "s"})`, box));
	}
	return [group("filtering (recompile)", ...rows)];
}
