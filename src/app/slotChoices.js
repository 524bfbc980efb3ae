// What the shopper may choose for each slot (issue 16; the scene's assignments[].alternatives,
// docs/scene.md). Pure: no DOM, no WebGL.

/** The preview image beside a packed material's manifest (docs/format.md: `preview.png`). */
export function previewUrl(manifestUrl) {
	return new URL("preview.png", manifestUrl).href;
}

/**
 * One swatch row for each assigned slot that has alternatives, in the order of `assignments`
 * (the viewer's Map of `model/slot` → {model, slot, material}): {key, model, slot, material (the
 * one shown), choices: [{id, preview}]}. The shown material leads when its alternatives do not
 * list it, so the row always offers the way back. `alternatives`: Map `model/slot` → material ids;
 * `urlOf(id)`: a material's manifest URL (null for one unknown: it is left out of the row).
 */
export function slotChoices(assignments, alternatives, urlOf) {
	const rows = [];
	for (const [key, assignment] of assignments) {
		const listed = alternatives?.get(key);
		if (!listed?.length) continue;
		const ids = listed.includes(assignment.material) ? listed : [assignment.material, ...listed];
		const choices = ids
			.map((id) => ({ id, url: urlOf(id) }))
			.filter((c) => c.url)
			.map(({ id, url }) => ({ id, preview: previewUrl(url) }));
		if (choices.length < 2) continue; // nothing to choose between
		rows.push({
			key,
			model: assignment.model,
			slot: assignment.slot,
			material: assignment.material,
			choices,
		});
	}
	return rows;
}
