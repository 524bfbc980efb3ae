import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// The camera a shopper expects (issue 16; src/viewer/CameraRig.js, src/viewer/cameraMath.js,
// src/element/cameraAttributes.js), in <spmm-viewer> on a plain page (tests/e2e/element/camera.html,
// the sphere scene at 200 × 150): the "Drag to rotate" prompt 3 s after load, gone at the first
// drag; zoom limits from the box (the wheel stops outside it, and not far away); the damped glide
// after a release, which then stops still and converges exactly; auto-rotation after its delay,
// stopped by the user; animated moves that land exactly; min-/max-camera-orbit and camera-controls.
const SAMPLES = 4;
const CENTRE = { x: 100, y: 75 };

describe("the camera of <spmm-viewer>", () => {
	let browser;
	let page;
	beforeAll(async () => {
		browser = await launchBrowser();
		page = await openPage(browser, "/tests/e2e/element/camera.html", { width: 400, height: 300 });
		await page.waitForFunction(() => window.events.some((e) => e.type === "load"), { timeout: 120_000 });
		await page.evaluate((n) => document.getElementById("rig").viewer.setSamples(n), SAMPLES);
	});
	afterAll(() => browser?.close());

	/** The camera's orbit (radians, metres) and target. */
	const camera = () =>
		page.evaluate(() => {
			const element = document.getElementById("rig");
			return { ...element.getCameraOrbit(), target: element.viewer.controls.target.toArray() };
		});
	const wait = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
	/** A quick horizontal drag of `dx` pixels from the centre, released at once. */
	async function flick(dx, steps = 4) {
		await page.mouse.move(CENTRE.x - dx / 2, CENTRE.y);
		await page.mouse.down();
		for (let i = 1; i <= steps; i++) await page.mouse.move(CENTRE.x - dx / 2 + (dx * i) / steps, CENTRE.y);
		await page.mouse.up();
	}
	/** Resolves when the camera stands still and the accumulation has all its samples. */
	const converged = () =>
		page.waitForFunction(
			() => {
				const viewer = document.getElementById("rig").viewer;
				const s = viewer.getStats();
				return !viewer.cameraRig.moving && s.mode === "converged" && s.samples === s.targetSamples;
			},
			{ timeout: 60_000, polling: 50 },
		);

	it("shows a labelled Drag to rotate prompt 3 s after load, gone at the first interaction", async () => {
		const prompt = () =>
			page.evaluate(() => {
				const node = document.getElementById("rig").shadowRoot.querySelector(".interaction-prompt");
				return { shown: !node.hidden && getComputedStyle(node).display !== "none", text: node.textContent };
			});
		const sinceLoad = await page.evaluate(
			() => performance.now() - window.events.find((e) => e.type === "load").time,
		);
		if (sinceLoad < 2500) expect((await prompt()).shown).toBe(false);
		await page.waitForFunction(
			() => !document.getElementById("rig").shadowRoot.querySelector(".interaction-prompt").hidden,
			{ timeout: 10_000, polling: 50 },
		);
		const shownAt = await page.evaluate(
			() => performance.now() - window.events.find((e) => e.type === "load").time,
		);
		expect(shownAt).toBeGreaterThanOrEqual(3000);
		expect(await prompt()).toEqual({ shown: true, text: "Drag to rotate" });
		await flick(20);
		expect((await prompt()).shown).toBe(false);
		await converged();
		expect(page.problems).toEqual([]);
	});

	it("stops zooming in outside the product, and zooming out at a few framing distances", async () => {
		await page.mouse.move(CENTRE.x, CENTRE.y);
		for (let i = 0; i < 40; i++) await page.mouse.wheel({ deltaY: -400 }); // far in
		await converged();
		const near = await page.evaluate(() => {
			const viewer = document.getElementById("rig").viewer;
			// The sphere model's box, from its geometry (the page has no three import of its own).
			const boxes = [];
			viewer.models.get("sphere").root.traverse((o) => {
				if (!o.isMesh) return;
				o.geometry.computeBoundingBox();
				const box = o.geometry.boundingBox.clone().applyMatrix4(o.matrixWorld);
				boxes.push([box.min.toArray(), box.max.toArray()]);
			});
			return {
				distance: viewer.camera.position.distanceTo(viewer.controls.target),
				limits: viewer.getCameraLimits(),
				position: viewer.camera.position.toArray(),
				boxes,
			};
		});
		expect(near.distance).toBeCloseTo(near.limits.minDistance, 9);
		const [[min, max]] = near.boxes;
		const inside = near.position.every((v, k) => v >= min[k] && v <= max[k]);
		expect(inside).toBe(false);
		const radius = Math.hypot(...max.map((v, k) => v - min[k])) / 2;
		expect(near.limits.minDistance).toBeGreaterThan(radius); // outside the bounding sphere
		for (let i = 0; i < 60; i++) await page.mouse.wheel({ deltaY: 400 }); // far out
		await converged();
		const far = await camera();
		const limits = await page.evaluate(() => document.getElementById("rig").viewer.getCameraLimits());
		expect(far.radius).toBeCloseTo(limits.maxDistance, 9);
		expect(limits.maxDistance).toBeLessThan(20 * radius); // not 15 m
		expect(limits.maxPolarAngle).toBeGreaterThan(Math.PI / 2);
		expect(limits.maxPolarAngle).toBeLessThan(Math.PI / 2 + 0.2);
		await page.evaluate(() =>
			document.getElementById("rig").viewer.setCamera({ position: [0.09, 0.06, 0.12], target: [0, 0, 0] }),
		);
		await converged();
		expect(page.problems).toEqual([]);
	});

	it("glides on after a drag's release, then stops and converges exactly", async () => {
		await converged();
		await page.evaluate(() => {
			window.renders = [];
			document
				.getElementById("rig")
				.viewer.addEventListener("render", ({ detail }) => window.renders.push(detail));
		});
		const before = await camera();
		await flick(60);
		const released = await camera();
		await wait(120);
		const gliding = await camera();
		expect(released.theta).not.toBe(before.theta);
		expect(gliding.theta).not.toBe(released.theta); // still turning, untouched
		await converged();
		const still = await camera();
		await wait(400);
		expect(await camera()).toEqual(still); // stopped for good
		const result = await page.evaluate((n) => {
			const viewer = document.getElementById("rig").viewer;
			const framed = viewer.readMean();
			viewer.renderSamples(n);
			const direct = viewer.readMean();
			let differ = 0;
			for (let i = 0; i < framed.data.length; i++) if (framed.data[i] !== direct.data[i]) differ++;
			return { counts: [framed.count, direct.count], differ, modes: window.renders.map((r) => r.mode) };
		}, SAMPLES);
		expect(result.counts).toEqual([SAMPLES, SAMPLES]);
		expect(result.differ).toBe(0); // the mean of a still camera, float for float
		expect(result.modes).toContain("interactive"); // the glide's frames were the governor's
		expect(result.modes.at(-1)).toBe("converged");
		expect(page.problems).toEqual([]);
	});

	it("auto-rotates only after its delay, stops while the user holds it, and resumes after the delay", async () => {
		await converged();
		const start = await camera();
		await page.evaluate(() => {
			const element = document.getElementById("rig");
			element.setAttribute("auto-rotate-delay", "1000");
			element.setAttribute("rotation-per-second", "60deg");
			element.setAttribute("auto-rotate", "");
		});
		await wait(600);
		expect((await camera()).theta).toBe(start.theta); // within the delay
		await page.waitForFunction(
			(theta) => document.getElementById("rig").getCameraOrbit().theta !== theta,
			{ timeout: 5000, polling: 20 },
			start.theta,
		);
		const firstTurn = await page.evaluate(() => performance.now());
		await wait(1000);
		const turned = await camera();
		const rate = await page.evaluate((t0) => performance.now() - t0, firstTurn);
		const degrees =
			(((turned.theta - start.theta + 3 * Math.PI) % (2 * Math.PI)) - Math.PI) * (180 / Math.PI);
		expect(degrees).toBeGreaterThan(20); // 60°/s for about a second (frames on SwiftShader are slow)
		expect(degrees).toBeLessThan((60 * (rate + 300)) / 1000);
		expect(await page.evaluate(() => window.events.at(-1).detail.source)).toBe("automatic");
		// Held: no rotation while the button is down.
		await page.mouse.move(CENTRE.x, CENTRE.y);
		await page.mouse.down();
		await wait(100);
		const held = await camera();
		await wait(500);
		expect((await camera()).theta).toBe(held.theta);
		await page.mouse.up();
		await wait(500);
		expect((await camera()).theta).toBe(held.theta); // within the delay after the release
		await page.waitForFunction(
			(theta) => document.getElementById("rig").getCameraOrbit().theta !== theta,
			{ timeout: 5000, polling: 20 },
			held.theta,
		);
		await page.evaluate(() => document.getElementById("rig").removeAttribute("auto-rotate"));
		await converged();
		const off = await camera();
		await wait(600);
		expect(await camera()).toEqual(off);
		expect(page.problems).toEqual([]);
	});

	it("eases setCamera over durationMs, orbit-wise, resolving when it lands exactly", async () => {
		const result = await page.evaluate(async () => {
			const viewer = document.getElementById("rig").viewer;
			const goal = { position: [-0.1, 0.05, -0.1], target: [0, 0.005, 0], fovDeg: 35 };
			await viewer.setCamera(goal); // at once: where the move must land
			const at = viewer.camera.position.toArray();
			await viewer.setCamera({ position: [0.09, 0.06, 0.12], target: [0, 0, 0], fovDeg: 30 });
			const distances = [];
			const watch = () => {
				distances.push(viewer.camera.position.distanceTo(viewer.controls.target));
				if (pending) requestAnimationFrame(watch);
			};
			let pending = true;
			const start = performance.now();
			const moved = viewer.setCamera({ ...goal, durationMs: 600 });
			requestAnimationFrame(watch);
			const landed = await moved;
			pending = false;
			const ms = performance.now() - start;
			// A move cancelled by the user resolves false.
			const cancelled = viewer.setCamera({ position: [0.09, 0.06, 0.12], durationMs: 2000 });
			viewer.controls.dispatchEvent({ type: "start" });
			viewer.controls.dispatchEvent({ type: "end" });
			return {
				landed,
				ms,
				exact: viewer.camera.position.toArray(),
				at,
				fov: viewer.camera.fov,
				distances,
				limits: viewer.getCameraLimits(),
				cancelled: await cancelled,
			};
		});
		expect(result.landed).toBe(true);
		expect(result.ms).toBeGreaterThanOrEqual(600);
		expect(result.ms).toBeLessThan(600 + 1000); // a few SwiftShader frames at most
		expect(result.exact).toEqual(result.at);
		expect(result.fov).toBe(35);
		expect(result.distances.length).toBeGreaterThan(2);
		// From the front to behind the sphere: the straight line passes through it, the orbit not.
		for (const d of result.distances) expect(d).toBeGreaterThanOrEqual(result.limits.minDistance - 1e-9);
		expect(result.cancelled).toBe(false);
		await converged();
		expect(page.problems).toEqual([]);
	});

	it("takes min- and max-camera-orbit as limits, auto from the box", async () => {
		const limits = await page.evaluate(() => {
			const element = document.getElementById("rig");
			const viewer = element.viewer;
			const auto = viewer.getCameraLimits();
			element.setAttribute("min-camera-orbit", "-45deg 30deg 0.15m");
			element.setAttribute("max-camera-orbit", "45deg 80deg auto");
			const set = viewer.getCameraLimits();
			const orbit = element.getCameraOrbit();
			element.setAttribute("max-camera-orbit", "oops");
			const after = viewer.getCameraLimits();
			element.removeAttribute("max-camera-orbit");
			element.removeAttribute("min-camera-orbit");
			return { auto, set, orbit, after, back: viewer.getCameraLimits() };
		});
		expect(limits.set).toMatchObject({
			minAzimuthAngle: -Math.PI / 4,
			maxAzimuthAngle: Math.PI / 4,
			minPolarAngle: Math.PI / 6,
			maxPolarAngle: (80 * Math.PI) / 180,
			minDistance: 0.15,
			maxDistance: limits.auto.maxDistance,
		});
		expect(limits.orbit.radius).toBeGreaterThanOrEqual(0.15 - 1e-9); // the camera moved inside at once
		expect(Math.abs(limits.orbit.theta)).toBeLessThanOrEqual(Math.PI / 4 + 1e-9);
		expect(limits.after).toEqual(limits.set); // a bad value changes nothing, and says so
		expect(limits.back).toEqual(limits.auto);
		const errors = await page.evaluate(() =>
			window.events.filter((e) => e.type === "error").map((e) => e.detail),
		);
		expect(errors).toHaveLength(1);
		expect(errors[0].message).toContain('max-camera-orbit: "oops" is not three values');
		await converged();
	});

	it("moves the camera by a drag only with camera-controls", async () => {
		await converged();
		await page.evaluate(() => document.getElementById("rig").removeAttribute("camera-controls"));
		const before = await camera();
		await flick(60);
		await page.mouse.move(CENTRE.x, CENTRE.y);
		await page.mouse.wheel({ deltaY: -400 });
		await page.focus("#rig");
		await page.keyboard.press("+");
		await wait(300);
		expect(await camera()).toEqual(before);
		await page.evaluate(() => document.getElementById("rig").setAttribute("camera-controls", ""));
		await flick(60);
		await converged();
		expect((await camera()).theta).not.toBe(before.theta);
		expect(page.problems).toEqual([]);
	});
});
