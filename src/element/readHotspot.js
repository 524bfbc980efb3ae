// The checks of a hotspot (issue 17: addHotspot of embed.html's protocol and the element's
// addHotspot): an id as the scene's ids, a world position, an optional normal and a label of plain
// text. No DOM, so it runs under Node in the unit tests.

/** The most hotspots one view holds (each costs a ray against the models when the camera moves). */
export const MAX_HOTSPOTS = 64;
/** The longest label, in characters: a line or two of text, not a document. */
export const MAX_LABEL_LENGTH = 200;
const ID = /^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$/; // as the scene schema's ids
const KEYS = new Set(["id", "position", "normal", "label"]);

function vector(value, field, where) {
	if (
		!Array.isArray(value) ||
		value.length !== 3 ||
		!value.every((v) => typeof v === "number" && Number.isFinite(v))
	)
		throw new Error(`${where}: field ${field}: not three finite numbers [x, y, z]`);
	return [...value];
}

/**
 * {id, position, normal, label} checked and copied: `normal` (optional, null when left out) is
 * normalised and must not be zero; `label` is a string of at most MAX_LABEL_LENGTH characters
 * (shown as text, never as HTML). Throws an Error that names `where` and the field.
 */
export function readHotspot(spec, where = "addHotspot") {
	if (spec === null || typeof spec !== "object" || Array.isArray(spec))
		throw new Error(`${where}: not an object`);
	const extra = Object.keys(spec).find((k) => !KEYS.has(k));
	if (extra !== undefined) throw new Error(`${where}: unknown field ${extra.slice(0, 64)}`);
	if (typeof spec.id !== "string" || !ID.test(spec.id))
		throw new Error(`${where}: field id: not an id (letters, digits, . _ -; 1 to 64 characters)`);
	const position = vector(spec.position, "position", where);
	let normal = null;
	if (spec.normal !== undefined && spec.normal !== null) {
		normal = vector(spec.normal, "normal", where);
		const length = Math.hypot(...normal);
		if (!(length > 1e-12)) throw new Error(`${where}: field normal: a zero vector has no direction`);
		normal = normal.map((v) => v / length);
	}
	const label = spec.label ?? "";
	if (typeof label !== "string") throw new Error(`${where}: field label: not a string`);
	if (label.length > MAX_LABEL_LENGTH)
		throw new Error(`${where}: field label: ${label.length} characters; at most ${MAX_LABEL_LENGTH}`);
	return { id: spec.id, position, normal, label };
}
