import { Raycaster, Vector2, Vector3 } from "three";

// The three views of the filtering benchmark (issue 13): the demo's own camera, a close-up at
// `closePxPerTexel` screen pixels per texel or more, and a far view at `farPxPerTexel` or less,
// both on the ray through the centre of the demo view, toward the surface point it hits.

/**
 * World size of one level-0 texel of the mesh at a ray hit: |∂P/∂u| of the hit triangle (uv
 * from the geometry, times the material's repeats per uv unit) over the texel count.
 */
function texelWorldSize(hit) {
	const geometry = hit.object.geometry;
	const { position, uv } = geometry.attributes;
	const { a, b, c } = hit.face;
	const p = [a, b, c].map((i) =>
		new Vector3().fromBufferAttribute(position, i).applyMatrix4(hit.object.matrixWorld),
	);
	const t = [a, b, c].map((i) => new Vector2().fromBufferAttribute(uv, i));
	const e1 = p[1].clone().sub(p[0]);
	const e2 = p[2].clone().sub(p[0]);
	const du1 = t[1].clone().sub(t[0]);
	const du2 = t[2].clone().sub(t[0]);
	const det = du1.x * du2.y - du2.x * du1.y;
	// ∂P/∂u = (e1 Δv2 − e2 Δv1) / det
	const dPdu = e1.clone().multiplyScalar(du2.y).sub(e2.clone().multiplyScalar(du1.y)).divideScalar(det);
	const material = hit.object.material;
	const repeats = material.uniforms.spmmUvScale.value.x;
	const texels = material.asset.manifest.texels.width;
	return { size: dPdu.length() / (repeats * texels), material: material.asset.manifest.name };
}

/** Screen pixels per texel at distance `d` for a texel of world size `s`, canvas height `h`. */
export function pixelsPerTexel(s, d, fovDeg, h) {
	return (s * h) / (2 * d * Math.tan((fovDeg * Math.PI) / 360));
}

/**
 * The views of a loaded viewer: {name, camera: {position, target, fovDeg}, pxPerTexel,
 * material}. The close-up and the far view look at the point the demo view's centre ray hits.
 */
export function filteringViews(viewer, { closePxPerTexel = 8, farPxPerTexel = 1 / 8 } = {}) {
	const demo = viewer.getScene().camera;
	const eye = new Vector3(...demo.position);
	const dir = new Vector3(...demo.target).sub(eye).normalize();
	viewer.scene.updateMatrixWorld(true);
	const hit = new Raycaster(eye, dir).intersectObjects(viewer.scene.children, true)[0];
	if (!hit) throw new Error("filteringViews: the demo view's centre ray hits no model");
	const { size, material } = texelWorldSize(hit);
	const h = viewer.height;
	const fov = demo.fovDeg;
	const at = (ppt) => (size * h) / (2 * ppt * Math.tan((fov * Math.PI) / 360));
	const view = (name, distance) => ({
		name,
		camera: {
			position: hit.point.clone().addScaledVector(dir, -distance).toArray(),
			target: hit.point.toArray(),
			fovDeg: fov,
		},
		pxPerTexel: pixelsPerTexel(size, distance, fov, h),
		distance,
		material,
	});
	return [
		view("close-up", at(closePxPerTexel)),
		{ ...view("demo", hit.distance), camera: demo },
		view("far", at(farPxPerTexel)),
	];
}

/** The camera `camera` orbited by `deg` degrees about the vertical axis through its target. */
export function orbit(camera, deg) {
	const target = new Vector3(...camera.target);
	const offset = new Vector3(...camera.position).sub(target);
	offset.applyAxisAngle(new Vector3(0, 1, 0), (deg * Math.PI) / 180);
	return { ...camera, position: target.add(offset).toArray() };
}
