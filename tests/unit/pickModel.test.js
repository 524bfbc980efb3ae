import {
	BoxGeometry,
	Group,
	Mesh,
	MeshBasicMaterial,
	PerspectiveCamera,
	ShaderMaterial,
	Vector2,
} from "three";
import { describe, expect, it } from "vitest";
import { NO_PICK, pickModel } from "../../src/viewer/pickModel.js";

// pickModel (issue 16's select event): the nearest mesh of the models under a CSS pixel, with its
// model, slot, assigned material, uv, place in the material's sample and world point. Real three
// meshes and a real camera; no WebGL is needed.

/** A model root holding one 2 cm box per slot, at x = each offset (m), slot names in userData. */
function model(slots) {
	const root = new Group();
	for (const [slot, { x, z = 0, material = new MeshBasicMaterial() }] of Object.entries(slots)) {
		const mesh = new Mesh(new BoxGeometry(0.02, 0.02, 0.02), material);
		mesh.position.set(x, 0, z);
		mesh.userData.slot = slot;
		root.add(mesh);
	}
	return { root };
}

/** A camera 0.5 m in front (+z), looking at the origin, over a 200 × 100 canvas. */
function camera() {
	const c = new PerspectiveCamera(30, 2, 0.01, 10);
	c.position.set(0, 0, 0.5);
	c.lookAt(0, 0, 0);
	return c;
}

/** The CSS pixel of world point (x, y, z) on the 200 × 100 canvas. */
function pixel(c, x, y, z) {
	c.updateMatrixWorld();
	const ndc = c.position.clone().set(x, y, z).project(c);
	return { x: ((ndc.x + 1) / 2) * 200, y: ((1 - ndc.y) / 2) * 100 };
}

const spmmLike = (scale) =>
	new ShaderMaterial({ uniforms: { spmmUvScale: { value: new Vector2(...scale) } } });

describe("pickModel", () => {
	it("names the model, slot and material of the box under the pixel, with uv, sample place and point", () => {
		const c = camera();
		const models = new Map([
			["shoe", model({ upper: { x: -0.05 }, sole: { x: 0.05, material: spmmLike([2.5, 3]) } })],
		]);
		const materialOf = (m, slot) => ({ "shoe/sole": "leather" })[`${m}/${slot}`] ?? null;
		// The sole's front face (z = 0.01), a quarter of the way across from its left edge (u = 0.25).
		const at = pixel(c, 0.045, 0.0, 0.01);
		const hit = pickModel({ camera: c, models, ...at, width: 200, height: 100, materialOf });
		expect(hit).toMatchObject({ model: "shoe", slot: "sole", material: "leather" });
		expect(hit.point[0]).toBeCloseTo(0.045, 6);
		expect(hit.point[1]).toBeCloseTo(0, 6);
		expect(hit.point[2]).toBeCloseTo(0.01, 6);
		// The front face's normal, +z, in world space (issue 17's select).
		expect(hit.normal.map((v) => Number(v.toFixed(6)))).toEqual([0, 0, 1]);
		// BoxGeometry's +z face: u from 0 (left) to 1, v from 0 (bottom) to 1.
		expect(hit.uv[0]).toBeCloseTo(0.25, 6);
		expect(hit.uv[1]).toBeCloseTo(0.5, 6);
		expect(hit.materialUv[0]).toBeCloseTo(0.625, 6); // fract(0.25 × 2.5)
		expect(hit.materialUv[1]).toBeCloseTo(0.5, 6); // fract(0.5 × 3)

		const upper = pickModel({
			camera: c,
			models,
			...pixel(c, -0.05, 0, 0.01),
			width: 200,
			height: 100,
			materialOf,
		});
		expect(upper).toMatchObject({ model: "shoe", slot: "upper", material: null, materialUv: null });
	});

	it("takes the nearest surface across models, and leaves hidden meshes out", () => {
		const c = camera();
		const near = model({ front: { x: 0, z: 0.1 } });
		const models = new Map([
			["far", model({ back: { x: 0, z: 0 } })],
			["near", near],
		]);
		const centre = { x: 100, y: 50, width: 200, height: 100 };
		expect(pickModel({ camera: c, models, ...centre })).toMatchObject({ model: "near", slot: "front" });
		near.root.visible = false;
		expect(pickModel({ camera: c, models, ...centre })).toMatchObject({ model: "far", slot: "back" });
	});

	it("answers NO_PICK, every field null, where no model is or the canvas has no size", () => {
		const c = camera();
		const models = new Map([["shoe", model({ upper: { x: 0 } })]]);
		expect(pickModel({ camera: c, models, x: 2, y: 2, width: 200, height: 100 })).toBe(NO_PICK);
		expect(pickModel({ camera: c, models, x: 100, y: 50, width: 0, height: 100 })).toBe(NO_PICK);
		expect(pickModel({ camera: c, models: new Map(), x: 100, y: 50, width: 200, height: 100 })).toBe(NO_PICK);
		expect(Object.values(NO_PICK)).toEqual([null, null, null, null, null, null, null]);
	});

	it("gives the normal in world space, turned with the model (issue 17)", () => {
		const c = camera();
		const m = model({ upper: { x: 0 } });
		m.root.rotation.y = Math.PI / 2; // the box's +x face now looks along +z... its -x face does
		const hit = pickModel({
			camera: c,
			models: new Map([["shoe", m]]),
			x: 100,
			y: 50,
			width: 200,
			height: 100,
		});
		expect(hit.model).toBe("shoe");
		expect(hit.normal[2]).toBeCloseTo(1, 6);
		expect(Math.hypot(...hit.normal)).toBeCloseTo(1, 9);
	});
});
