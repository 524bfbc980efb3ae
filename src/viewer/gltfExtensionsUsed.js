// The glTF extensions a model declares, read before GLTFLoader parses it, so that the viewer fetches
// a decoder only for a model that needs one (issue 17: the first load's JavaScript does not carry
// them). Pure: no three.js, no DOM.

const GLB_MAGIC = 0x46546c67; // "glTF", little endian (glTF 2.0 §4.4.2)
const JSON_CHUNK = 0x4e4f534a; // "JSON"
const GLB_HEADER_BYTES = 12;
const CHUNK_HEADER_BYTES = 8;

/** The JSON object of a GLB or glTF JSON in `data` (ArrayBuffer, string or object), or null. */
function gltfJson(data) {
	if (typeof data === "string") return JSON.parse(data);
	if (!(data instanceof ArrayBuffer)) return data && typeof data === "object" ? data : null;
	const view = new DataView(data);
	if (data.byteLength >= GLB_HEADER_BYTES && view.getUint32(0, true) === GLB_MAGIC) {
		if (data.byteLength < GLB_HEADER_BYTES + CHUNK_HEADER_BYTES) return null;
		const length = view.getUint32(GLB_HEADER_BYTES, true);
		const type = view.getUint32(GLB_HEADER_BYTES + 4, true);
		const start = GLB_HEADER_BYTES + CHUNK_HEADER_BYTES;
		if (type !== JSON_CHUNK || start + length > data.byteLength) return null;
		return JSON.parse(new TextDecoder().decode(new Uint8Array(data, start, length)));
	}
	return JSON.parse(new TextDecoder().decode(data));
}

/**
 * The names in the model's `extensionsUsed` (glTF 2.0 §3.12), from a GLB's JSON chunk, glTF JSON
 * text (as an ArrayBuffer or a string) or its parsed object. [] for anything unreadable: GLTFLoader
 * then reports what is wrong with the file in its own words.
 * @param {ArrayBuffer|string|object} data
 * @returns {string[]}
 */
export function gltfExtensionsUsed(data) {
	let json;
	try {
		json = gltfJson(data);
	} catch {
		return [];
	}
	const used = json?.extensionsUsed;
	return Array.isArray(used) ? used.filter((name) => typeof name === "string") : [];
}
