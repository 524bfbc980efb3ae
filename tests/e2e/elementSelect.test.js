import { afterAll, beforeAll, describe, expect, inject, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// <spmm-viewer>'s select event (issue 16; src/viewer/pickModel.js, src/element/watchTaps.js): a
// click on a part of the demo shoe names its model, slot and material, with uv and the world point;
// a click on the background names nothing (every field null); a drag and a long press fire no
// select. Then embed.html posts the same to its parent as an event message.
//
// Where to click: the centre of a slot's bounding box, projected by the viewer's camera from a
// view that has that part in front (the toe-cap from ahead, the heel counter from behind), so the
// first surface along the ray is that part's.
const VIEWS = {
	"toe-cap": { position: [0.005, 0.05, 0.6], target: [0.005, 0.05, 0], fovDeg: 30 },
	"heel-counter": { position: [0, 0.065, -0.6], target: [0, 0.065, 0], fovDeg: 30 },
};

/** In the page: the slot's world bounding box, uv range and the page pixel of its box's centre. */
function slotTarget(slot) {
	const element = document.getElementById("shoe");
	const { camera, models } = element.viewer;
	const meshes = models.get("shoe").slots.get(slot);
	meshes[0].geometry.computeBoundingBox();
	const world = meshes[0].geometry.boundingBox.clone().makeEmpty(); // a Box3, without importing three
	const uvMin = [Infinity, Infinity];
	const uvMax = [-Infinity, -Infinity];
	for (const mesh of meshes) {
		mesh.updateWorldMatrix(true, false);
		mesh.geometry.computeBoundingBox();
		world.union(mesh.geometry.boundingBox.clone().applyMatrix4(mesh.matrixWorld));
		const uv = mesh.geometry.attributes.uv;
		for (let i = 0; i < uv.count; i++) {
			uvMin[0] = Math.min(uvMin[0], uv.getX(i));
			uvMin[1] = Math.min(uvMin[1], uv.getY(i));
			uvMax[0] = Math.max(uvMax[0], uv.getX(i));
			uvMax[1] = Math.max(uvMax[1], uv.getY(i));
		}
	}
	camera.updateMatrixWorld();
	const centre = world.getCenter(camera.position.clone());
	const ndc = centre.clone().project(camera);
	const rect = element.getBoundingClientRect();
	return {
		min: world.min.toArray(),
		max: world.max.toArray(),
		centre: centre.toArray(),
		camera: camera.position.toArray(), // where the camera is (its limits may have moved it)
		uvMin,
		uvMax,
		x: rect.left + ((ndc.x + 1) / 2) * rect.width,
		y: rect.top + ((1 - ndc.y) / 2) * rect.height,
		material: element.viewer.getScene().assignments.find((a) => a.model === "shoe" && a.slot === slot)
			.material,
	};
}

describe("<spmm-viewer>'s select event", () => {
	let browser;
	let page;
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openPage(browser, "/tests/e2e/element/select.html", { width: 800, height: 600 });
		await page.waitForFunction(() => window.events.some((e) => e.type === "load"), { timeout: 120_000 });
		await page.evaluate(() => document.getElementById("shoe").viewer.setSamples(1));
	});
	afterAll(() => browser?.close());

	/** The select events that follow `act`. */
	async function selectsAfter(act) {
		const before = await page.evaluate(() => window.events.length);
		await act();
		await new Promise((resolve) => setTimeout(resolve, 300));
		return page.evaluate(
			(n) =>
				window.events
					.slice(n)
					.filter((e) => e.type === "select")
					.map((e) => e.detail),
			before,
		);
	}

	for (const slot of Object.keys(VIEWS)) {
		it(`names the model, slot ${slot}, its material and uv under a click`, async () => {
			await page.evaluate((view) => document.getElementById("shoe").viewer.setCamera(view), VIEWS[slot]);
			const target = await page.evaluate(slotTarget, slot);
			const selects = await selectsAfter(() => page.mouse.click(target.x, target.y));
			expect(selects).toHaveLength(1);
			const [detail] = selects;
			expect(detail).toMatchObject({ model: "shoe", slot, material: target.material });
			expect(target.material).toEqual(expect.any(String));
			// The uv is the mesh's own (centimetres of surface here), within the slot's range; where
			// in the material's sample it falls is in [0, 1)².
			for (const i of [0, 1]) {
				expect(detail.uv[i]).toBeGreaterThanOrEqual(target.uvMin[i]);
				expect(detail.uv[i]).toBeLessThanOrEqual(target.uvMax[i]);
				expect(detail.materialUv[i]).toBeGreaterThanOrEqual(0);
				expect(detail.materialUv[i]).toBeLessThan(1);
			}
			// The point is on the part, nearer the camera than the box's centre, and under the click.
			for (const i of [0, 1, 2]) {
				expect(detail.point[i]).toBeGreaterThanOrEqual(target.min[i] - 1e-4);
				expect(detail.point[i]).toBeLessThanOrEqual(target.max[i] + 1e-4);
			}
			const { camera } = target;
			const distance = (p) => Math.hypot(p[0] - camera[0], p[1] - camera[1], p[2] - camera[2]);
			expect(distance(detail.point)).toBeLessThan(distance(target.centre));
			const back = await page.evaluate((point) => {
				const element = document.getElementById("shoe");
				const ndc = element.viewer.camera.position.clone().fromArray(point).project(element.viewer.camera);
				const rect = element.getBoundingClientRect();
				return {
					x: rect.left + ((ndc.x + 1) / 2) * rect.width,
					y: rect.top + ((1 - ndc.y) / 2) * rect.height,
				};
			}, detail.point);
			// puppeteer clicks at whole pixels: the click lands within half a pixel of the target.
			expect(Math.abs(back.x - Math.round(target.x))).toBeLessThan(1);
			expect(Math.abs(back.y - Math.round(target.y))).toBeLessThan(1);
		});
	}

	it("names nothing under a click on the background: every field null", async () => {
		const rect = await page.evaluate(() => document.getElementById("shoe").getBoundingClientRect().toJSON());
		const selects = await selectsAfter(() => page.mouse.click(rect.left + 3, rect.top + 3));
		expect(selects).toEqual([
			{ model: null, slot: null, material: null, uv: null, materialUv: null, point: null, normal: null },
		]);
	});

	it("fires no select for a drag (which orbits) or a long press", async () => {
		const target = await page.evaluate(slotTarget, "heel-counter");
		const orbit = () => page.evaluate(() => document.getElementById("shoe").getCameraOrbit().theta);
		const before = await orbit();
		const dragged = await selectsAfter(async () => {
			await page.mouse.move(target.x, target.y);
			await page.mouse.down();
			await page.mouse.move(target.x + 40, target.y, { steps: 8 });
			await page.mouse.up();
		});
		expect(dragged).toEqual([]);
		// It orbited (with damping the camera glides there over frames).
		await expect
			.poll(async () => Math.abs((await orbit()) - before), { timeout: 10_000 })
			.toBeGreaterThan(0.05);
		const held = await selectsAfter(async () => {
			await page.mouse.move(target.x, target.y);
			await page.mouse.down();
			await new Promise((resolve) => setTimeout(resolve, 700));
			await page.mouse.up();
		});
		expect(held).toEqual([]);
		expect(page.problems).toEqual([]);
	});
});

// embed.html, which is the element (issue 16): the parent gets the select as an event message.
describe("embed.html's select event message", () => {
	let browser;
	afterAll(() => browser?.close());

	it("posts select to its parent with the model, slot and material clicked, and a miss", async () => {
		browser = await launchBrowser();
		const origin = new URL(inject("baseUrl")).origin;
		const viewer = `/embed.html?origins=${encodeURIComponent(origin)}&scene=/scenes/sphere.json`;
		const page = await openPage(browser, `/tests/e2e/embedHost.html?viewer=${encodeURIComponent(viewer)}`);
		await page.waitForFunction(() => window.host.received.some((m) => m.event === "loaded"), {
			timeout: 120_000,
		});
		const selects = () =>
			page.evaluate(() => window.host.received.filter((m) => m.event === "select").map((m) => m.detail));
		await page.mouse.click(80, 60); // the frame is 160 × 120 at the page's top-left; the sphere is in the middle
		await expect.poll(selects, { timeout: 10_000 }).toHaveLength(1);
		await page.mouse.click(3, 3);
		await expect.poll(selects, { timeout: 10_000 }).toHaveLength(2);
		const [hit, miss] = await selects();
		expect(hit).toMatchObject({ model: "sphere", slot: "surface", material: "leather" });
		expect(Math.hypot(...hit.point)).toBeCloseTo(0.03, 3); // on the sphere of radius 3 cm
		// Its normal (issue 17) is the sphere's, point / radius, within the tessellation's facets.
		const radial = hit.point.map((v) => v / Math.hypot(...hit.point));
		expect(hit.normal.reduce((dot, n, i) => dot + n * radial[i], 0)).toBeGreaterThan(0.999);
		expect(miss).toEqual({
			model: null,
			slot: null,
			material: null,
			uv: null,
			materialUv: null,
			point: null,
			normal: null,
		});
		expect(page.problems).toEqual([]);
	});
});
