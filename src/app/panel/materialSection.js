import { editFields } from "./editFields.js";
import { filterFields } from "./filterFields.js";
import { knobFields } from "./knobFields.js";
import { el, row, section, select } from "./panelElements.js";
import { reliefFields } from "./reliefFields.js";

/** One loaded material at a time, picked from a list: its knobs and its edits. */
export function materialSection(viewer, { guard }) {
	const box = el("div");
	let current;
	const render = () => {
		const ids = [...viewer.materials.keys()];
		if (!ids.includes(current)) current = ids[0];
		box.replaceChildren();
		if (current === undefined) return;
		const fields = el("div");
		const build = () => {
			fields.replaceChildren(
				knobFields(viewer, current, { guard, onChange: build }),
				...filterFields(viewer, current, { guard, onChange: build }),
				...reliefFields(viewer, current, { guard, onChange: build }),
				editFields(viewer, current),
			);
		};
		box.append(
			row(
				"material",
				select(ids, current, (id) => {
					current = id;
					build();
				}),
			),
			fields,
		);
		build();
	};
	return { node: section("Material", box), render };
}
