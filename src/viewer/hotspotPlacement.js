import { Raycaster, Vector3 } from "three";
import { nearestHit } from "./pickModel.js";

// Where a hotspot (issue 17: a CAD host's annotation, a world point with a normal and a label)
// shows on the canvas, and whether it is seen: in front of the camera and inside the view, facing
// it (model-viewer's data-normal rule), and not behind a model. Three's Raycaster on the models'
// roots, as pickModel; no WebGL, so it runs under Node in the unit tests.

/**
 * A surface nearer the camera than the hotspot by more than this share of the hotspot's distance
 * hides it. A hotspot placed where `select` reported a point lies on the surface within float
 * round-off (1e-7 of the distance); a fold of cloth 1 mm in front of it at 0.4 m hides it.
 */
export const OCCLUSION_TOLERANCE = 1e-3;

/**
 * The hotspot at world `position` ([x, y, z], m) with optional unit `normal`, seen by `camera` on a
 * canvas `width` × `height` CSS pixels: {x, y} (CSS pixels from the top left, where it goes) and
 * `visible`, with the reason it is not: `inView` (in front of the camera, inside the canvas),
 * `facing` (the normal turned towards the camera; true without a normal) and `occluded` (a model's
 * surface between the camera and the point).
 *
 * @param {{camera: import("three").PerspectiveCamera, models: Map<string, {root: import("three").Object3D}>,
 *   position: number[], normal?: number[] | null, width: number, height: number}} options
 */
export function hotspotPlacement({ camera, models, position, normal = null, width, height }) {
	camera.updateMatrixWorld();
	const point = new Vector3().fromArray(position);
	const eye = new Vector3().setFromMatrixPosition(camera.matrixWorld);
	const toEye = eye.clone().sub(point);
	const distance = toEye.length();
	const ndc = point.clone().project(camera);
	const x = ((ndc.x + 1) / 2) * width;
	const y = ((1 - ndc.y) / 2) * height;
	const ahead = new Vector3(0, 0, -1).transformDirection(camera.matrixWorld).dot(point.clone().sub(eye)) > 0;
	const inView = ahead && ndc.x >= -1 && ndc.x <= 1 && ndc.y >= -1 && ndc.y <= 1;
	const facing = !normal || new Vector3().fromArray(normal).dot(toEye) > 0;
	let occluded = false;
	if (inView && facing && distance > 0) {
		const raycaster = new Raycaster(eye, toEye.clone().negate().normalize(), 0, distance);
		const best = nearestHit(raycaster, models);
		occluded = best !== null && best.hit.distance < distance * (1 - OCCLUSION_TOLERANCE);
	}
	return { x, y, inView, facing, occluded, visible: inView && facing && !occluded };
}
