import { PerspectiveCamera, Spherical, Vector3 } from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { describe, expect, it } from "vitest";
import {
	azimuthTurn,
	boundingSphere,
	checkLimits,
	clampOrbit,
	EASINGS,
	easeInOutCubic,
	framingDistance,
	interpolateCamera,
	LIMIT_NAMES,
	limitsFromBox,
	MAX_DISTANCE_FACTOR,
	MIN_DISTANCE_FACTOR,
	offsetOf,
	orbitOf,
	resolveLimits,
	UNLIMITED,
	wrapAngle,
} from "../../src/viewer/cameraMath.js";

// The orbit camera's math (issue 16; src/viewer/cameraMath.js), checked against three's own
// Spherical and OrbitControls where they define the convention, and against the geometry the
// limits promise: outside the product, above the floor.

/** A deterministic stream of numbers in [0, 1) (a linear congruential generator). */
function random(seed = 1) {
	let s = seed;
	return () => {
		s = (Math.imul(s, 1664525) + 1013904223) >>> 0;
		return s / 2 ** 32;
	};
}

const SHOE = { min: [-0.14, 0, -0.05], max: [0.14, 0.1, 0.05] }; // about the demo shoe's box

describe("limits from the box", () => {
	it("bounds the box by the sphere through its corners", () => {
		const { center, radius } = boundingSphere([-1, 0, -2], [1, 2, 2]);
		expect(center).toEqual([0, 1, 0]);
		expect(radius).toBeCloseTo(Math.sqrt(4 + 4 + 16) / 2, 12);
	});

	it("frames a sphere: at the framing distance it subtends the narrower field exactly", () => {
		for (const [fovDeg, aspect] of [
			[30, 4 / 3],
			[30, 390 / 844], // a phone in portrait: the width is the narrower field
			[60, 1],
		]) {
			const d = framingDistance(0.2, fovDeg, aspect);
			const tanV = Math.tan((fovDeg * Math.PI) / 360);
			const narrower = Math.atan(Math.min(tanV, tanV * aspect));
			expect(Math.asin(0.2 / d)).toBeCloseTo(narrower, 12);
		}
	});

	it("keeps the camera outside the product and its corners beyond the near plane at the nearest", () => {
		const limits = limitsFromBox(SHOE.min, SHOE.max, { fovDeg: 30, aspect: 4 / 3 });
		const { center, radius } = boundingSphere(SHOE.min, SHOE.max);
		expect(limits.minDistance).toBeCloseTo(radius * MIN_DISTANCE_FACTOR, 12);
		const next = random(7);
		for (let i = 0; i < 500; i++) {
			const orbit = { radius: limits.minDistance, theta: next() * 2 * Math.PI, phi: next() * Math.PI };
			const offset = offsetOf(orbit);
			const eye = center.map((c, k) => c + offset[k]);
			const near = limits.minDistance / 100; // Viewer.js: the near plane at a hundredth of the distance
			for (const x of [SHOE.min[0], SHOE.max[0]])
				for (const y of [SHOE.min[1], SHOE.max[1]])
					for (const z of [SHOE.min[2], SHOE.max[2]]) {
						expect(Math.hypot(x - eye[0], y - eye[1], z - eye[2])).toBeGreaterThan(near);
					}
			expect(Math.hypot(...offset)).toBeGreaterThan(radius);
		}
	});

	it("stops zooming out at a few framing distances, not at 15 m", () => {
		const limits = limitsFromBox(SHOE.min, SHOE.max, { fovDeg: 30, aspect: 4 / 3 });
		const { radius } = boundingSphere(SHOE.min, SHOE.max);
		expect(limits.maxDistance).toBeCloseTo(MAX_DISTANCE_FACTOR * framingDistance(radius, 30, 4 / 3), 12);
		expect(limits.maxDistance).toBeGreaterThan(0.5);
		expect(limits.maxDistance).toBeLessThan(3);
	});

	it("keeps the camera above the floor at every allowed distance, on it at the farthest", () => {
		const limits = limitsFromBox(SHOE.min, SHOE.max, { fovDeg: 30, aspect: 4 / 3 });
		const { center } = boundingSphere(SHOE.min, SHOE.max);
		expect(limits.maxPolarAngle).toBeGreaterThan(Math.PI / 2); // the sole's edge, from just below the horizon
		expect(limits.minPolarAngle).toBe(0);
		for (let i = 0; i <= 20; i++) {
			const d = limits.minDistance + ((limits.maxDistance - limits.minDistance) * i) / 20;
			const height = center[1] + offsetOf({ radius: d, theta: 0.3, phi: limits.maxPolarAngle })[1];
			expect(height).toBeGreaterThanOrEqual(SHOE.min[1] - 1e-12);
		}
		const atFarthest =
			center[1] + offsetOf({ radius: limits.maxDistance, theta: 0, phi: limits.maxPolarAngle })[1];
		expect(atFarthest).toBeCloseTo(SHOE.min[1], 12);
		expect(limits.minAzimuthAngle).toBe(Number.NEGATIVE_INFINITY);
		expect(limits.maxAzimuthAngle).toBe(Number.POSITIVE_INFINITY);
	});
});

describe("limits given and resolved", () => {
	const auto = { ...UNLIMITED, minDistance: 0.2, maxDistance: 1.5, maxPolarAngle: 1.6 };

	it("takes each given limit over the box's, null or absent for the box's", () => {
		expect(resolveLimits(auto, { maxDistance: 1, minPolarAngle: null })).toEqual({ ...auto, maxDistance: 1 });
		expect(resolveLimits(auto, {})).toEqual(auto);
		expect(Object.keys(resolveLimits(auto))).toEqual([...LIMIT_NAMES]);
	});

	it("lets the box's limit give way to a given one on its wrong side, and refuses a given pair crossed", () => {
		expect(resolveLimits(auto, { minDistance: 2 })).toMatchObject({ minDistance: 2, maxDistance: 2 });
		expect(resolveLimits(auto, { maxDistance: 0.1 })).toMatchObject({ minDistance: 0.1, maxDistance: 0.1 });
		expect(() => resolveLimits(auto, { minPolarAngle: 1, maxPolarAngle: 0.5 }, "here")).toThrow(
			"here: minPolarAngle 1 is above maxPolarAngle 0.5",
		);
	});

	it.each([
		[null, "the limits must be an object"],
		[[1], "the limits must be an object"],
		[{ zoom: 1 }, "unknown field zoom"],
		[{ minDistance: -1 }, "field minDistance is -1"],
		[{ minDistance: Number.POSITIVE_INFINITY }, "field minDistance is Infinity"],
		[{ maxDistance: "2" }, "field maxDistance is 2; it must be null or a number"],
		[{ maxPolarAngle: 4 }, "field maxPolarAngle is 4; it must be null or an angle from 0 to π"],
		[{ minAzimuthAngle: Number.NaN }, "field minAzimuthAngle is NaN"],
	])("refuses %j, naming the field", (limits, message) => {
		expect(() => checkLimits(limits, "setCameraLimits")).toThrow(`setCameraLimits: ${message}`);
	});

	it("accepts nulls, infinite maxima and azimuths", () => {
		const limits = {
			minDistance: null,
			maxDistance: Number.POSITIVE_INFINITY,
			minAzimuthAngle: Number.NEGATIVE_INFINITY,
			maxAzimuthAngle: 4,
			maxPolarAngle: Math.PI,
		};
		expect(checkLimits(limits)).toBe(limits);
	});
});

describe("orbits", () => {
	it("wraps angles into (−π, π]", () => {
		expect(wrapAngle(Math.PI)).toBeCloseTo(Math.PI, 15);
		expect(wrapAngle(-Math.PI)).toBeCloseTo(Math.PI, 15);
		expect(wrapAngle(3 * Math.PI + 0.5)).toBeCloseTo(-Math.PI + 0.5, 12);
		const next = random(3);
		for (let i = 0; i < 200; i++) {
			const a = (next() - 0.5) * 40;
			const w = wrapAngle(a);
			expect(w).toBeGreaterThan(-Math.PI);
			expect(w).toBeLessThanOrEqual(Math.PI);
			expect(Math.abs(Math.cos(w) - Math.cos(a)) + Math.abs(Math.sin(w) - Math.sin(a))).toBeLessThan(1e-12);
		}
	});

	it("is three's Spherical, both ways", () => {
		const next = random(5);
		for (let i = 0; i < 200; i++) {
			const v = new Vector3(next() - 0.5, next() - 0.5, next() - 0.5);
			const s = new Spherical().setFromVector3(v);
			const orbit = orbitOf(v.toArray());
			expect(orbit.radius).toBeCloseTo(s.radius, 14);
			expect(orbit.theta).toBeCloseTo(s.theta, 12);
			expect(orbit.phi).toBeCloseTo(s.phi, 12);
			const back = offsetOf(orbit);
			const three = new Vector3().setFromSpherical(s).toArray();
			for (let k = 0; k < 3; k++) expect(back[k]).toBeCloseTo(three[k], 14);
		}
		expect(orbitOf([0, 0, 0])).toEqual({ radius: 0, theta: 0, phi: 0 });
	});

	it("clamps as OrbitControls.update() does, azimuth ranges across ±π too", () => {
		const camera = new PerspectiveCamera();
		const controls = new OrbitControls(camera); // no element: update() alone
		const next = random(11);
		for (let i = 0; i < 400; i++) {
			const limits = {
				minDistance: 0.1 + next() * 0.3,
				maxDistance: 0.5 + next(),
				minPolarAngle: next() * 1.2,
				maxPolarAngle: 1.8 + next() * 1.3,
				minAzimuthAngle: i % 3 === 0 ? Number.NEGATIVE_INFINITY : (next() - 0.5) * 4 * Math.PI,
				maxAzimuthAngle: Number.POSITIVE_INFINITY,
			};
			if (i % 3 !== 0) limits.maxAzimuthAngle = limits.minAzimuthAngle + next() * 2 * Math.PI;
			Object.assign(controls, limits);
			const offset = [(next() - 0.5) * 4, (next() - 0.5) * 4, (next() - 0.5) * 4];
			camera.position.fromArray(offset);
			controls.update();
			const expected = orbitOf(camera.position.toArray());
			const clamped = clampOrbit(orbitOf(offset), limits);
			expect(clamped.radius).toBeCloseTo(expected.radius, 12);
			expect(clamped.phi).toBeCloseTo(expected.phi, 10);
			expect(Math.abs(wrapAngle(clamped.theta - expected.theta))).toBeLessThan(1e-10);
		}
	});
});

describe("easing and interpolation", () => {
	it.each(Object.keys(EASINGS))("%s goes from 0 to 1, increasing, clamped (issue 17)", (name) => {
		const ease = EASINGS[name];
		expect(ease(0)).toBe(0);
		expect(ease(1)).toBe(1);
		expect(ease(-3)).toBe(0);
		expect(ease(7)).toBe(1);
		for (let i = 1; i <= 100; i++) expect(ease(i / 100)).toBeGreaterThan(ease((i - 1) / 100));
	});

	it("ease-in starts slow and ease-out ends slow", () => {
		expect(EASINGS["ease-in"](0.25)).toBeLessThan(0.25);
		expect(EASINGS["ease-out"](0.25)).toBeGreaterThan(0.25);
		expect(EASINGS.linear(0.25)).toBe(0.25);
	});

	it("eases in and out: 0, ½, 1 at 0, ½, 1, level at the ends, symmetric and increasing", () => {
		expect(easeInOutCubic(0)).toBe(0);
		expect(easeInOutCubic(0.5)).toBe(0.5);
		expect(easeInOutCubic(1)).toBe(1);
		expect(easeInOutCubic(-1)).toBe(0);
		expect(easeInOutCubic(2)).toBe(1);
		expect(easeInOutCubic(1e-4) / 1e-4).toBeLessThan(1e-6); // no jump at the start
		expect((1 - easeInOutCubic(1 - 1e-4)) / 1e-4).toBeLessThan(1e-6); // nor at the end
		let last = 0;
		for (let i = 1; i <= 100; i++) {
			const t = i / 100;
			expect(easeInOutCubic(t)).toBeGreaterThan(last);
			expect(easeInOutCubic(t) + easeInOutCubic(1 - t)).toBeCloseTo(1, 14);
			last = easeInOutCubic(t);
		}
	});

	it("turns the short way round, or the long way where the limits leave a gap", () => {
		expect(azimuthTurn(3, -3)).toBeCloseTo(2 * Math.PI - 6, 12); // across ±π
		expect(azimuthTurn(-0.5, 0.5)).toBeCloseTo(1, 12);
		const limits = { ...UNLIMITED, minAzimuthAngle: -1, maxAzimuthAngle: 2.5 }; // gap around ±π
		expect(azimuthTurn(2.4, -0.9, limits)).toBeCloseTo(-3.3, 12);
		const across = { ...UNLIMITED, minAzimuthAngle: 2, maxAzimuthAngle: 2 + 5 }; // a gap around 0.9
		const turn = azimuthTurn(0.1, 1.8, across);
		expect(turn).toBeCloseTo(1.7 - 2 * Math.PI, 12);
		for (let i = 0; i <= 50; i++) {
			const theta = 0.1 + (turn * i) / 50;
			const clamped = clampOrbit({ radius: 1, theta, phi: 1 }, across).theta;
			expect(Math.abs(wrapAngle(clamped - theta))).toBeLessThan(1e-12); // inside the allowed range throughout
		}
	});

	it("moves orbit-wise: exact ends, distance geometric, never through the product", () => {
		const from = { target: [0, 0.05, 0], orbit: { radius: 0.4, theta: 0.2, phi: 1.2 }, fovDeg: 30 };
		const to = { target: [0.02, 0.04, 0], orbit: { radius: 0.2, theta: 0.2 + 3, phi: 1.4 }, fovDeg: 40 };
		const start = interpolateCamera(from, to, 0);
		const end = interpolateCamera(from, to, 1);
		const add = (a, b) => a.map((v, i) => v + b[i]);
		expect(start.position).toEqual(add(from.target, offsetOf(from.orbit)));
		for (let k = 0; k < 3; k++)
			expect(end.position[k]).toBeCloseTo(add(to.target, offsetOf(to.orbit))[k], 14);
		expect(end.fovDeg).toBe(40);
		const half = interpolateCamera(from, to, 0.5);
		expect(half.orbit.radius).toBeCloseTo(Math.sqrt(0.4 * 0.2), 14);
		expect(half.fovDeg).toBe(35);
		// A half turn about the target: the straight line between the ends passes within a
		// centimetre of it, through the product; the orbit keeps its distance all the way.
		const a = { target: [0, 0.05, 0], orbit: { radius: 0.3, theta: 0.2, phi: Math.PI / 2 }, fovDeg: 30 };
		const b = {
			target: [0, 0.05, 0],
			orbit: { radius: 0.3, theta: 0.2 + 3.1, phi: Math.PI / 2 },
			fovDeg: 30,
		};
		const [p, q] = [interpolateCamera(a, b, 0).position, interpolateCamera(a, b, 1).position];
		const mid = p.map((v, k) => (v + q[k]) / 2 - a.target[k]);
		expect(Math.hypot(...mid)).toBeLessThan(0.01);
		for (let i = 0; i <= 100; i++) {
			const c = interpolateCamera(a, b, i / 100);
			expect(Math.hypot(...c.position.map((v, k) => v - c.target[k]))).toBeCloseTo(0.3, 12);
		}
		for (let i = 0; i <= 100; i++) {
			const c = interpolateCamera(from, to, i / 100);
			const offset = c.position.map((v, k) => v - c.target[k]);
			expect(Math.hypot(...offset)).toBeGreaterThanOrEqual(0.2 - 1e-12);
		}
	});
});
