/**
 * A GLB of one square in the xz plane (normal +y), `metres` wide and centred on the origin, whose
 * glTF material is named `slot`: the flat sample the relief benchmark (issue 14,
 * bench/between/benchReliefFrame.mjs) shows its material on. Its uvs follow the demo models'
 * convention, 1 uv unit = 10 mm of surface (public/models/README.md), so the material tiles at its
 * physical size; u grows with x, v with −z. Packed by hand with typed arrays, so that it runs in
 * the browser (tests/e2e/sphereGlb.js, which it follows, needs Node's Buffer).
 * @param {{metres?: number, slot?: string}} [options]
 * @returns {ArrayBuffer}
 */
export function planeGlb({ metres = 0.2, slot = "fabric" } = {}) {
	const h = metres / 2;
	const uv = metres / 0.01;
	// corners (−x, −z), (−x, +z), (+x, +z), (+x, −z): both triangles face +y
	const position = new Float32Array([-h, 0, -h, -h, 0, h, h, 0, h, h, 0, -h]);
	const normal = new Float32Array([0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0]);
	const texcoord = new Float32Array([0, uv, 0, 0, uv, 0, uv, uv]);
	const index = new Uint16Array([0, 1, 2, 0, 2, 3]);
	const parts = [
		{ array: position, type: "VEC3", count: 4, target: 34962, componentType: 5126 },
		{ array: normal, type: "VEC3", count: 4, target: 34962, componentType: 5126 },
		{ array: texcoord, type: "VEC2", count: 4, target: 34962, componentType: 5126 },
		{ array: index, type: "SCALAR", count: 6, target: 34963, componentType: 5123 },
	];
	let offset = 0;
	const bufferViews = [];
	const accessors = parts.map((part, i) => {
		bufferViews.push({
			buffer: 0,
			byteOffset: offset,
			byteLength: part.array.byteLength,
			target: part.target,
		});
		offset += Math.ceil(part.array.byteLength / 4) * 4;
		return { bufferView: i, componentType: part.componentType, count: part.count, type: part.type };
	});
	accessors[0].min = [-h, 0, -h];
	accessors[0].max = [h, 0, h];
	const bin = new Uint8Array(offset);
	parts.forEach((part, i) => {
		bin.set(new Uint8Array(part.array.buffer), bufferViews[i].byteOffset);
	});
	const json = {
		asset: { version: "2.0", generator: "bench/between/planeGlb.js" },
		scene: 0,
		scenes: [{ nodes: [0] }],
		nodes: [{ mesh: 0, name: "plane" }],
		meshes: [
			{ primitives: [{ attributes: { POSITION: 0, NORMAL: 1, TEXCOORD_0: 2 }, indices: 3, material: 0 }] },
		],
		materials: [{ name: slot }],
		accessors,
		bufferViews,
		buffers: [{ byteLength: bin.length }],
	};
	const raw = new TextEncoder().encode(JSON.stringify(json));
	const text = new Uint8Array(Math.ceil(raw.length / 4) * 4).fill(0x20);
	text.set(raw);
	const total = 12 + 8 + text.length + 8 + bin.length;
	const out = new ArrayBuffer(total);
	const view = new DataView(out);
	const bytes = new Uint8Array(out);
	view.setUint32(0, 0x46546c67, true); // "glTF"
	view.setUint32(4, 2, true);
	view.setUint32(8, total, true);
	view.setUint32(12, text.length, true);
	view.setUint32(16, 0x4e4f534a, true); // JSON
	bytes.set(text, 20);
	const at = 20 + text.length;
	view.setUint32(at, bin.length, true);
	view.setUint32(at + 4, 0x004e4942, true); // BIN
	bytes.set(bin, at + 8);
	return out;
}
