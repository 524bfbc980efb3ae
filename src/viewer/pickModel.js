import { Matrix3, Raycaster, Vector2, Vector3 } from "three";

// What is under a point of the canvas (issue 16: <spmm-viewer>'s "select" event, a click or tap):
// the nearest surface of the models along the camera's ray, as plain data (it goes into events and
// postMessage). Three's Raycaster on the models' roots; no WebGL, so it runs under Node in the unit
// tests.

/** The answer for a point where no model is: every field null (a CAD user wants misses too). */
export const NO_PICK = Object.freeze({
	model: null,
	slot: null,
	material: null,
	uv: null,
	materialUv: null,
	point: null,
	normal: null,
});

/**
 * The nearest visible mesh of `models` under CSS pixel (x, y) of a canvas `width` × `height` CSS
 * pixels (origin top-left) seen by `camera`: {model, slot, material, uv, materialUv, point}, or
 * NO_PICK.
 *
 * - model, slot: the model's id and the glTF material name of the mesh (mesh.userData.slot);
 * - material: materialOf(model, slot), the material id assigned there, or null;
 * - uv: [u, v], the mesh's TEXCOORD_0 at the hit, as the model stores it (glTF: origin top-left;
 *   the demo models' unit is 10 mm of surface, so it runs beyond 1);
 * - materialUv: [s, t] in [0, 1)², where in one repeat of the material's sample the hit falls
 *   (fract(uv × the SPMM's spmmUvScale), what the shader looks up), or null when the mesh does not
 *   show an SPMM (a slot still loading, a glTF material);
 * - point: [x, y, z], the hit in world space, metres;
 * - normal: [x, y, z], the unit surface normal there in world space (the mesh's interpolated
 *   normal, else its face's), turned towards the camera when the ray hit a back face (a double-
 *   sided cloth seen from inside): where a hotspot at that point should face (issue 17).
 *
 * @param {{camera: import("three").Camera, models: Map<string, {root: import("three").Object3D}>,
 *   x: number, y: number, width: number, height: number,
 *   materialOf?: (model: string, slot: string) => (string|null)}} options
 */
export function pickModel({ camera, models, x, y, width, height, materialOf = () => null }) {
	if (!(width > 0 && height > 0) || !Number.isFinite(x) || !Number.isFinite(y)) return NO_PICK;
	camera.updateMatrixWorld();
	const raycaster = new Raycaster();
	raycaster.setFromCamera(new Vector2((x / width) * 2 - 1, 1 - (y / height) * 2), camera);
	const best = nearestHit(raycaster, models);
	if (!best) return NO_PICK;
	const { id, hit } = best;
	const slot = hit.object.userData.slot ?? null;
	const uv = hit.uv ? [hit.uv.x, hit.uv.y] : null;
	const scale = hit.object.material?.uniforms?.spmmUvScale?.value;
	return {
		model: id,
		slot,
		material: slot === null ? null : (materialOf(id, slot) ?? null),
		uv,
		materialUv: uv && scale ? [fract(uv[0] * scale.x), fract(uv[1] * scale.y)] : null,
		point: hit.point.toArray(),
		normal: worldNormal(hit, raycaster.ray.direction),
	};
}

/**
 * The nearest shown mesh of `models` along `raycaster`'s ray: {id, hit} (three's intersection),
 * or null. Also what hotspots test their occlusion with (src/viewer/hotspotPlacement.js).
 */
export function nearestHit(raycaster, models) {
	let best = null;
	for (const [id, model] of models) {
		model.root.updateMatrixWorld();
		const hit = raycaster.intersectObject(model.root, true).find((h) => h.object.isMesh && shown(h.object));
		if (hit && (!best || hit.distance < best.hit.distance)) best = { id, hit };
	}
	return best;
}

/** The hit's unit normal in world space, facing against `direction` (the ray's). */
function worldNormal(hit, direction) {
	const local = hit.normal ?? hit.face?.normal;
	if (!local) return null;
	const n = new Vector3().copy(local).applyMatrix3(new Matrix3().getNormalMatrix(hit.object.matrixWorld));
	if (n.lengthSq() === 0) return null;
	n.normalize();
	if (n.dot(direction) > 0) n.negate();
	return n.toArray();
}

/** Whether `object` and every parent are visible (Raycaster tests hidden objects too). */
function shown(object) {
	for (let o = object; o; o = o.parent) if (!o.visible) return false;
	return true;
}

const fract = (v) => v - Math.floor(v);
