import { BoxGeometry, Group, Mesh, MeshBasicMaterial, PerspectiveCamera } from "three";
import { describe, expect, it } from "vitest";
import { hotspotPlacement, OCCLUSION_TOLERANCE } from "../../src/viewer/hotspotPlacement.js";

// hotspotPlacement (issue 17): where a hotspot goes on the canvas and whether it is seen: in view,
// facing the camera, not behind a model. Real three meshes and camera; no WebGL.

/** A 2 cm box at the origin, as a model. */
function box() {
	const root = new Group();
	root.add(new Mesh(new BoxGeometry(0.02, 0.02, 0.02), new MeshBasicMaterial()));
	return new Map([["shoe", { root }]]);
}

/** A camera 0.5 m in front (+z), looking at the origin, over a 200 × 100 canvas. */
function camera() {
	const c = new PerspectiveCamera(30, 2, 0.01, 10);
	c.position.set(0, 0, 0.5);
	c.lookAt(0, 0, 0);
	return c;
}

const place = (position, normal, models = box(), c = camera()) =>
	hotspotPlacement({ camera: c, models, position, normal, width: 200, height: 100 });

describe("hotspotPlacement", () => {
	it("shows a hotspot on the front face, at the centre of the canvas", () => {
		const p = place([0, 0, 0.01], [0, 0, 1]);
		expect(p).toMatchObject({ visible: true, inView: true, facing: true, occluded: false });
		expect(p.x).toBeCloseTo(100, 6);
		expect(p.y).toBeCloseTo(50, 6);
	});

	it("hides one on the back face: occluded by the front, and facing away", () => {
		expect(place([0, 0, -0.01], null)).toMatchObject({ visible: false, occluded: true, facing: true });
		expect(place([0, 0, -0.01], [0, 0, -1])).toMatchObject({ visible: false, facing: false });
	});

	it("tells a point on the surface from one a little behind it", () => {
		// On the front face within round-off: seen. 1 mm behind it (0.2 % of 0.49 m): hidden.
		expect(place([0, 0, 0.01 - 1e-9], null).visible).toBe(true);
		expect(OCCLUSION_TOLERANCE * 0.49).toBeLessThan(0.001);
		expect(place([0, 0, 0.009], null)).toMatchObject({ visible: false, occluded: true });
	});

	it("hides one outside the view or behind the camera", () => {
		expect(place([1, 0, 0], null)).toMatchObject({ visible: false, inView: false });
		expect(place([0, 0, 1], null)).toMatchObject({ visible: false, inView: false });
	});

	it("places one off centre where the camera projects it", () => {
		const p = place([0.05, 0.02, 0.01], [0, 0, 1], new Map());
		expect(p.visible).toBe(true);
		expect(p.x).toBeGreaterThan(100);
		expect(p.y).toBeLessThan(50);
	});
});
