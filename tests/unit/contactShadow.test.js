import { BoxGeometry, Group, Mesh, MeshBasicMaterial } from "three";
import { describe, expect, it } from "vitest";
import { ContactShadow } from "../../src/viewer/ContactShadow.js";

// ContactShadow's parameters and its no-model path under Node (no WebGL: update() with no
// models renders nothing, so no renderer is needed). The rendering itself:
// tests/e2e/contactShadow.test.js.
describe("ContactShadow without a GPU", () => {
	it("starts hidden with intensity 0.5 and softness 1, the plane's opacity their product", () => {
		const shadow = new ContactShadow();
		expect(shadow.intensity).toBe(0.5);
		expect(shadow.softness).toBe(1);
		expect(shadow.visible).toBe(false);
		expect(shadow.object.isMesh).toBe(true);
		expect(shadow.object.material.transparent).toBe(true);
		expect(shadow.object.material.depthWrite).toBe(false);
		expect(shadow.object.material.color.getHex()).toBe(0);
		expect(shadow.object.material.opacity).toBe(0.5);
		expect(shadow.mapSize).toEqual({ width: 512, height: 512 });
		shadow.dispose();
	});

	it("draws hard shadows lighter (model-viewer: lerp(0.3, 1, softness²))", () => {
		const shadow = new ContactShadow({ resolution: 64 });
		shadow.intensity = 1;
		for (const [softness, opacity] of [
			[1, 1],
			[0, 0.3],
			[0.5, 0.3 + 0.7 * 0.25],
		]) {
			shadow.softness = softness;
			expect(shadow.object.material.opacity).toBeCloseTo(opacity, 12);
		}
		expect(shadow.needsUpdate).toBe(true);
		shadow.dispose();
	});

	it("hides the plane when there are no models, a group without meshes, or intensity 0", () => {
		const shadow = new ContactShadow();
		shadow.update(null, null, []);
		expect(shadow.visible).toBe(false);
		expect(shadow.needsUpdate).toBe(false);
		shadow.update(null, null, [new Group()]);
		expect(shadow.visible).toBe(false);
		// A mesh with no extent in x and z (one point) shades nothing either.
		const point = new Mesh(new BoxGeometry(0, 1, 0), new MeshBasicMaterial());
		shadow.update(null, null, [point]);
		expect(shadow.visible).toBe(false);
		shadow.intensity = 0;
		expect(shadow.visible).toBe(false);
		shadow.dispose();
	});

	it("names what is wrong with a bad argument", () => {
		expect(() => new ContactShadow({ resolution: 4 })).toThrow(
			"ContactShadow: resolution 4 is not a whole number from 8 to 4096",
		);
		expect(() => new ContactShadow({ resolution: 100.5 })).toThrow("resolution 100.5");
		const shadow = new ContactShadow({ resolution: 8 });
		for (const bad of [-0.1, 1.5, Number.NaN, "0.5", null]) {
			expect(() => {
				shadow.intensity = bad;
			}).toThrow(`ContactShadow: intensity ${bad} is not a number from 0 to 1`);
			expect(() => {
				shadow.softness = bad;
			}).toThrow(`ContactShadow: softness ${bad} is not a number from 0 to 1`);
		}
		expect(shadow.intensity).toBe(0.5);
		expect(() => shadow.update(null, null, 3)).toThrow(
			"ContactShadow.update: roots 3 is not an array of Object3D",
		);
		expect(() => shadow.update(null, null, [new Group(), {}])).toThrow(
			"ContactShadow.update: roots[1] is not an Object3D",
		);
		shadow.dispose();
	});
});
