import { PerspectiveCamera, Spherical, Vector3 } from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { describe, expect, it } from "vitest";
import { CameraRig, DAMPING_FACTOR, DEFAULT_AUTO_ROTATE } from "../../src/viewer/CameraRig.js";

// The camera rig (issue 16; src/viewer/CameraRig.js) on a real OrbitControls (no element: its
// update() alone), under a clock the test steps: the damped glide after a release stops exactly,
// at any frame rate; animated moves land where a move at once does; auto-rotation waits its delay
// and gives way to the user. The browser side (pointer drags, the accumulation) is
// tests/e2e/cameraRig.test.js.

/** A clock whose animation frames and timers run when the test says. */
function manualClock() {
	const clock = {
		time: 0,
		frames: new Map(),
		timers: new Map(),
		id: 0,
		now: () => clock.time,
		requestFrame(callback) {
			clock.frames.set(++clock.id, callback);
			return clock.id;
		},
		cancelFrame: (id) => clock.frames.delete(id),
		setTimeout(callback, ms) {
			clock.timers.set(++clock.id, { callback, at: clock.time + ms });
			return clock.id;
		},
		clearTimeout: (id) => clock.timers.delete(id),
		/** Advances `ms`, fires the timers due, then runs the frames requested before now. */
		frame(ms = 1000 / 60) {
			clock.time += ms;
			for (const [id, t] of [...clock.timers]) {
				if (t.at > clock.time) continue;
				clock.timers.delete(id);
				t.callback();
			}
			const due = [...clock.frames];
			clock.frames.clear();
			for (const [, callback] of due) callback();
			return due.length;
		},
		/** Frames until none is requested (at most `max`); how many ran. */
		settle(ms = 1000 / 60, max = 10_000) {
			let n = 0;
			while (clock.frames.size && n < max) {
				clock.frame(ms);
				n++;
			}
			return n;
		},
	};
	return clock;
}

function rig({ limits = {}, clock = manualClock() } = {}) {
	const camera = new PerspectiveCamera(30, 4 / 3, 0.01, 100);
	camera.position.set(0.3, 0.15, 0.36);
	const controls = new OrbitControls(camera);
	controls.target.set(0, 0.04, 0);
	Object.assign(controls, limits);
	controls.update();
	const renders = [];
	const motion = [];
	const r = new CameraRig(controls, {
		requestRender: () => renders.push(clock.time),
		onMotion: (moving) => motion.push(moving),
		clock,
	});
	return { rig: r, camera, controls, clock, renders, motion };
}

const orbit = ({ camera, controls }) =>
	new Spherical().setFromVector3(camera.position.clone().sub(controls.target));

describe("the damped glide", () => {
	it("turns damped controls on and asks for no frame while nothing moves", () => {
		const { controls, clock, renders } = rig();
		expect(controls.enableDamping).toBe(true);
		expect(controls.dampingFactor).toBe(DAMPING_FACTOR);
		expect(clock.frames.size + clock.timers.size).toBe(0);
		expect(renders).toEqual([]);
	});

	it("glides on after a release, then stops exactly still, having turned the whole way", () => {
		const t = rig();
		const before = orbit(t);
		t.controls.dispatchEvent({ type: "start" });
		t.controls.rotateLeft(0.5); // what a drag adds; OrbitControls applies a tenth of it at once
		t.controls.dispatchEvent({ type: "end" });
		expect(orbit(t).theta - before.theta).toBeCloseTo(-0.05, 6);
		const frames = t.clock.settle();
		expect(frames).toBeGreaterThan(30); // a glide of about 1.5 s at 60 frames a second
		expect(frames).toBeLessThan(200);
		expect(orbit(t).theta - before.theta).toBeCloseTo(-0.5, 3);
		expect(t.motion).toEqual([true, false]);
		expect(t.renders.length).toBeGreaterThan(20);
		// Still: no remainder left for another update to apply (only float round-off), no frame or timer waits.
		const position = t.camera.position.clone();
		t.controls.update();
		expect(t.camera.position.distanceTo(position)).toBeLessThan(1e-15);
		expect(t.clock.frames.size + t.clock.timers.size).toBe(0);
	});

	it("glides as long at 15 frames a second as at 60, and as far", () => {
		const run = (ms) => {
			const t = rig();
			t.controls.dispatchEvent({ type: "start" });
			t.controls.rotateLeft(0.5);
			t.controls.dispatchEvent({ type: "end" });
			const frames = t.clock.settle(ms);
			return { ms: frames * ms, theta: orbit(t).theta };
		};
		const fast = run(1000 / 60);
		const slow = run(1000 / 15);
		expect(slow.ms / fast.ms).toBeGreaterThan(0.8);
		expect(slow.ms / fast.ms).toBeLessThan(1.25);
		expect(slow.theta).toBeCloseTo(fast.theta, 3);
	});

	it("stops a glide where a move at once puts the camera", () => {
		const t = rig();
		t.controls.dispatchEvent({ type: "start" });
		t.controls.rotateLeft(0.5);
		t.controls.dispatchEvent({ type: "end" });
		t.clock.frame();
		t.rig.moveTo({ position: [0.2, 0.1, 0.3] });
		t.clock.settle();
		const at = rig();
		at.rig.moveTo({ position: [0.2, 0.1, 0.3] });
		expect(t.camera.position.toArray()).toEqual(at.camera.position.toArray());
		expect(t.camera.position.distanceTo(new Vector3(0.2, 0.1, 0.3))).toBeLessThan(1e-15);
	});
});

describe("animated moves", () => {
	const GOAL = { position: [-0.3, 0.2, 0.2], target: [0.01, 0.05, 0], fovDeg: 40 };

	it("resolves at once without a duration, and renders", async () => {
		const t = rig();
		await expect(t.rig.moveTo(GOAL)).resolves.toBe(true);
		expect(t.renders).toEqual([0]);
		expect(t.camera.fov).toBe(40);
		expect(t.clock.frames.size).toBe(0);
	});

	it("eases over the duration, orbit-wise, and lands exactly where the move at once does", async () => {
		const t = rig();
		const at = rig();
		at.rig.moveTo(GOAL);
		let resolved = null;
		const done = t.rig.moveTo(GOAL, 500).then((value) => {
			resolved = { value, time: t.clock.time };
		});
		const distances = [];
		const fovs = [];
		while (t.clock.frames.size) {
			t.clock.frame();
			await Promise.resolve();
			distances.push(t.camera.position.distanceTo(t.controls.target));
			fovs.push(t.camera.fov);
		}
		await done;
		expect(resolved.value).toBe(true);
		expect(resolved.time).toBeGreaterThanOrEqual(500);
		expect(resolved.time).toBeLessThan(500 + 40);
		expect(t.camera.position.toArray()).toEqual(at.camera.position.toArray());
		expect(t.controls.target.toArray()).toEqual(at.controls.target.toArray());
		expect(t.camera.fov).toBe(40);
		// Orbit-wise: the distance to the (moving) target stays between the ends' (the straight line
		// from (0.3, 0.15, 0.36) to (−0.3, 0.2, 0.2) passes nearer).
		const ends = [Math.hypot(0.3, 0.11, 0.36), at.camera.position.distanceTo(at.controls.target)];
		for (const d of distances) expect(d).toBeGreaterThanOrEqual(Math.min(...ends) - 1e-9);
		// Eased: slow at the start, level at the end.
		expect(fovs[0] - 30).toBeLessThan(0.01);
		for (let i = 1; i < fovs.length; i++) expect(fovs[i]).toBeGreaterThanOrEqual(fovs[i - 1]);
		expect(t.motion).toEqual([true, false]);
	});

	it("ends inside the limits, as the controls keep it", async () => {
		const t = rig({ limits: { maxDistance: 0.5, maxPolarAngle: Math.PI / 2 } });
		const done = t.rig.moveTo({ position: [0, -1, 3] }, 200);
		t.clock.settle();
		await expect(done).resolves.toBe(true);
		const s = orbit(t);
		expect(s.radius).toBeCloseTo(0.5, 9);
		expect(s.phi).toBeCloseTo(Math.PI / 2, 9);
	});

	it("is cancelled by a user interaction or another move, resolving false", async () => {
		const t = rig();
		const first = t.rig.moveTo(GOAL, 500);
		t.clock.frame();
		const second = t.rig.moveTo({ position: [0.3, 0.3, 0.3] }, 500);
		await expect(first).resolves.toBe(false);
		t.clock.frame();
		t.controls.dispatchEvent({ type: "start" });
		await expect(second).resolves.toBe(false);
		t.controls.dispatchEvent({ type: "end" });
		t.clock.settle();
		expect(t.camera.position.distanceTo(new Vector3(0.3, 0.3, 0.3))).toBeGreaterThan(0.01);
	});

	it("refuses a duration that is not a number from 0 to 60 s", () => {
		const t = rig();
		expect(() => t.rig.moveTo(GOAL, -1)).toThrow("setCamera: durationMs -1 is not a number from 0 to 60000");
		expect(() => t.rig.moveTo(GOAL, "500")).toThrow("setCamera: durationMs 500");
	});
});

describe("auto-rotation", () => {
	it("has model-viewer's defaults: off, 3000 ms, π/32 rad a second", () => {
		expect(DEFAULT_AUTO_ROTATE).toEqual({ enabled: false, delayMs: 3000, degreesPerSecond: 5.625 });
	});

	it("starts after its delay, at its rate, stops while the user interacts and resumes after the delay", () => {
		const t = rig();
		const start = orbit(t).theta;
		t.rig.setAutoRotate({ enabled: true, delayMs: 1000, degreesPerSecond: 30 });
		for (let i = 0; i < 50; i++) t.clock.frame(); // 0.83 s
		expect(orbit(t).theta).toBe(start);
		expect(t.renders).toEqual([]);
		for (let i = 0; i < 70; i++) t.clock.frame(); // to 2 s: a second of rotation or so
		const turned = ((orbit(t).theta - start) * 180) / Math.PI;
		expect(turned).toBeGreaterThan(25);
		expect(turned).toBeLessThan(35);
		expect(t.rig.source).toBe("automatic");
		t.controls.dispatchEvent({ type: "start" });
		t.clock.frame();
		const held = orbit(t).theta;
		for (let i = 0; i < 60; i++) t.clock.frame();
		expect(orbit(t).theta).toBe(held);
		expect(t.rig.source).toBe("user-interaction");
		t.controls.dispatchEvent({ type: "end" });
		for (let i = 0; i < 50; i++) t.clock.frame(); // under the delay after the end
		expect(orbit(t).theta).toBe(held);
		for (let i = 0; i < 30; i++) t.clock.frame();
		expect(orbit(t).theta).toBeGreaterThan(held);
		t.rig.setAutoRotate({ enabled: false });
		t.clock.settle();
		expect(t.clock.frames.size + t.clock.timers.size).toBe(0);
	});

	it("stops at an azimuth limit and asks for no more frames", () => {
		const t = rig({ limits: { minAzimuthAngle: 0, maxAzimuthAngle: 1 } });
		t.rig.setAutoRotate({ enabled: true, delayMs: 0, degreesPerSecond: 90 });
		const frames = t.clock.settle();
		expect(frames).toBeLessThan(60);
		expect(orbit(t).theta).toBeCloseTo(1, 9);
		expect(t.motion.at(-1)).toBe(false);
	});

	it("refuses settings that are not numbers or booleans, naming them", () => {
		const t = rig();
		expect(() => t.rig.setAutoRotate({ enabled: "yes" })).toThrow("setAutoRotate: enabled yes");
		expect(() => t.rig.setAutoRotate({ delayMs: -5 })).toThrow("setAutoRotate: delayMs -5");
		expect(() => t.rig.setAutoRotate({ degreesPerSecond: Number.NaN })).toThrow(
			"setAutoRotate: degreesPerSecond NaN",
		);
	});

	it("lets go of its frames, timers and listeners on dispose", async () => {
		const t = rig();
		t.rig.setAutoRotate({ enabled: true, delayMs: 100 });
		const move = t.rig.moveTo({ position: [0.1, 0.2, 0.3] }, 1000);
		expect(t.motion).toEqual([true]); // the move's motion starts with it (issue 17)
		t.rig.dispose();
		await expect(move).resolves.toBe(false);
		expect(t.clock.frames.size + t.clock.timers.size).toBe(0);
		t.controls.dispatchEvent({ type: "start" });
		expect(t.motion).toEqual([true]);
	});
});
