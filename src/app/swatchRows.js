import { el } from "./panel/panelElements.js";
import { slotChoices } from "./slotChoices.js";

// The shopper's material swatches (issue 16): a row of round, 44 px buttons for each slot whose
// scene assignment has alternatives (docs/scene.md), each showing its material's preview.png
// (the only file of a material a swatch fetches). A choice not loaded yet is loaded then
// (viewer.loadMaterial: its manifest and textures are fetched only now), with its progress on the
// swatch, and assigned to the slot; the last choice for a slot wins. A failed choice is reported
// through `onError` and the slot keeps the material it showed: the viewer goes on running.

/**
 * The rows, in `node`, for the viewer's current scene; `render()` builds them again (after a
 * scene loads), `onChange()` runs after a choice is assigned, `onError(message)` shows a message.
 */
export function swatchRows(viewer, { onError, onChange = () => {} }) {
	const node = el("div", { className: "swatches" });
	node.hidden = true;
	let buttons = []; // {key, id, button}
	const chosen = new Map(); // row key → the id chosen last (loading or assigned)
	const urlOf = (id) => viewer.materials.get(id)?.url ?? viewer.sceneMaterials?.get(id)?.url ?? null;

	/** aria-pressed on the material each slot shows. */
	const update = () => {
		for (const { key, id, button } of buttons)
			button.setAttribute("aria-pressed", String(viewer.assignments.get(key)?.material === id));
	};

	const choose = async (row, id, button) => {
		const scene = viewer.sceneMaterials; // a scene loaded since makes this choice void
		chosen.set(row.key, id);
		try {
			if (!viewer.materials.has(id)) {
				const entry = viewer.sceneMaterials.get(id);
				let shown = 0;
				// Outside a scene load the viewer's progress is this material's (one load at a time here).
				const onProgress = ({ detail }) => {
					if (viewer.sceneLoad) return;
					shown = Math.max(shown, detail.totalProgress);
					button.style.setProperty("--progress", String(shown));
				};
				button.classList.add("loading");
				button.setAttribute("aria-busy", "true");
				viewer.addEventListener("progress", onProgress);
				try {
					await viewer.loadMaterial(id, entry.url, entry);
				} finally {
					viewer.removeEventListener("progress", onProgress);
					button.classList.remove("loading");
					button.removeAttribute("aria-busy");
					button.style.removeProperty("--progress");
				}
			}
			if (chosen.get(row.key) !== id || viewer.sceneMaterials !== scene) return;
			const current = viewer.assignments.get(row.key);
			viewer.assignMaterial(row.model, row.slot, id, { scale: current?.scale });
			update();
			onChange();
		} catch (error) {
			if (viewer.sceneMaterials === scene) onError(`${row.slot}: material ${id}: ${error.message}`);
		}
	};

	const render = () => {
		buttons = [];
		chosen.clear();
		const rows = slotChoices(viewer.assignments, viewer.alternatives, urlOf);
		node.replaceChildren(
			...rows.map((row) => {
				const label = el("span", { className: "swatch-label", text: row.slot });
				const group = el("div", { className: "swatch-row" }, label);
				group.setAttribute("role", "group");
				group.setAttribute("aria-label", `${row.slot} material`);
				for (const { id, preview } of row.choices) {
					const image = el("img", { src: preview, alt: "", width: 32, height: 32, decoding: "async" });
					image.addEventListener("error", () => image.remove(), { once: true }); // the colour stays
					const button = el("button", { type: "button", className: "swatch", title: id }, image);
					button.setAttribute("aria-label", id);
					button.dataset.slot = row.key;
					button.dataset.material = id;
					button.addEventListener("click", () => choose(row, id, button));
					buttons.push({ key: row.key, id, button });
					group.append(button);
				}
				return group;
			}),
		);
		node.hidden = rows.length === 0;
		update();
	};
	return { node, render, update };
}
