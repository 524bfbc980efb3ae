// The orbit camera's pure math (issue 16: "distance and angle limits from the box ... animated
// moves"): limits from the models' bounding sphere, easing, and orbit-wise interpolation, with no
// three.js and no DOM, so that Node tests it (tests/unit/cameraMath.test.js).
//
// Conventions: y is up; lengths in metres, angles in radians; an orbit {radius, theta, phi} is the
// camera's offset from its target in three's Spherical convention, the one OrbitControls uses:
// theta (azimuth) about +y, 0 toward +z and π/2 toward +x; phi (polar) down from +y.

/**
 * The nearest the camera comes to its target, in radii of the box's bounding sphere: outside the
 * sphere, so it never enters the product, with room for the near plane (a hundredth of the
 * distance, Viewer.js NEAR_PLANE_M): a point of the sphere is then at least 0.02 r ≥ d / 100 away.
 */
export const MIN_DISTANCE_FACTOR = 1.02;
/** The farthest, in framing distances (the sphere just fits the view): the product a third of it. */
export const MAX_DISTANCE_FACTOR = 3;
/** Polar angles within this of the poles are three's Spherical.makeSafe limit (OrbitControls clamps so). */
const POLE_EPS = 1e-6;

/** The names of the limits, OrbitControls' own properties. */
export const LIMIT_NAMES = Object.freeze([
	"minDistance",
	"maxDistance",
	"minPolarAngle",
	"maxPolarAngle",
	"minAzimuthAngle",
	"maxAzimuthAngle",
]);

/** No limits at all: OrbitControls' defaults. */
export const UNLIMITED = Object.freeze({
	minDistance: 0,
	maxDistance: Number.POSITIVE_INFINITY,
	minPolarAngle: 0,
	maxPolarAngle: Math.PI,
	minAzimuthAngle: Number.NEGATIVE_INFINITY,
	maxAzimuthAngle: Number.POSITIVE_INFINITY,
});

/** The bounding sphere of a box [min, max] (two [x, y, z]): its centre and half its diagonal. */
export function boundingSphere(min, max) {
	const center = min.map((v, i) => (v + max[i]) / 2);
	const radius = Math.hypot(...max.map((v, i) => v - min[i])) / 2;
	return { center, radius };
}

/**
 * The distance from a sphere's centre at which a sphere of `radius` just fits a view of vertical
 * field `fovDeg` and width / height `aspect` (the narrower of its two fields: a phone in portrait
 * fits the width).
 */
export function framingDistance(radius, fovDeg, aspect) {
	const tanV = Math.tan((fovDeg * Math.PI) / 360);
	const half = Math.atan(Math.min(tanV, tanV * aspect));
	return radius / Math.sin(half);
}

/**
 * The limits of an orbit about the centre of the box [min, max] (arrays, metres):
 * - distance from MIN_DISTANCE_FACTOR radii of its bounding sphere (the camera stays outside the
 *   product) to MAX_DISTANCE_FACTOR framing distances (zooming out stops with the product a third
 *   of the view, not at 15 m: issue 16);
 * - polar angle from 0 (straight down onto it) to the horizon plus asin(h / maxDistance), h the
 *   centre's height above the box's bottom (the floor, where the contact shadow lies): the largest
 *   fixed limit that keeps the camera above the floor at every allowed distance (at distance d
 *   the camera is h + d cos φ above the floor, ≥ 0 while cos φ ≥ −h / d, and h / d ≥ h / maxDistance).
 *   A shopper sees the sole's edge from just below the horizon, never the product from under the
 *   floor;
 * - no azimuth limit.
 */
export function limitsFromBox(min, max, { fovDeg, aspect }) {
	const { center, radius } = boundingSphere(min, max);
	const minDistance = radius * MIN_DISTANCE_FACTOR;
	const maxDistance = Math.max(minDistance, MAX_DISTANCE_FACTOR * framingDistance(radius, fovDeg, aspect));
	const height = Math.max(0, center[1] - min[1]);
	const below = maxDistance > 0 ? Math.asin(Math.min(1, height / maxDistance)) : 0;
	return {
		minDistance,
		maxDistance,
		minPolarAngle: 0,
		maxPolarAngle: Math.PI / 2 + below,
		minAzimuthAngle: Number.NEGATIVE_INFINITY,
		maxAzimuthAngle: Number.POSITIVE_INFINITY,
	};
}

/**
 * Checks a partial set of limits (setCameraLimits's argument): known names only, each null (from
 * the box, or unlimited) or a number: distances ≥ 0 (the maximum may be Infinity), polar angles
 * in [0, π], azimuth angles any number or ±Infinity. Throws an Error naming `where` and the field.
 */
export function checkLimits(limits, where = "setCameraLimits") {
	if (typeof limits !== "object" || limits === null || Array.isArray(limits)) {
		throw new Error(`${where}: the limits must be an object of ${LIMIT_NAMES.join(", ")}`);
	}
	for (const [name, value] of Object.entries(limits)) {
		if (!LIMIT_NAMES.includes(name)) {
			throw new Error(`${where}: unknown field ${name}; known: ${LIMIT_NAMES.join(", ")}`);
		}
		if (value === null || value === undefined) continue;
		const bad = (what) => new Error(`${where}: field ${name} is ${value}; it must be null or ${what}`);
		if (typeof value !== "number" || Number.isNaN(value)) throw bad("a number");
		if (name.endsWith("Distance") && !(value >= 0)) throw bad("a distance ≥ 0 (metres)");
		if (name === "minDistance" && value === Number.POSITIVE_INFINITY) throw bad("a finite distance");
		if (name.endsWith("PolarAngle") && !(value >= 0 && value <= Math.PI)) throw bad("an angle from 0 to π");
	}
	return limits;
}

/**
 * The limits in force: each of `own` (setCameraLimits's, null or absent: not set) over `auto`
 * (from the box). Where one of a pair is set and the other, from the box, is on its wrong side,
 * the one from the box gives way; a pair set both ways round throws, naming `where`.
 */
export function resolveLimits(auto, own = {}, where = "setCameraLimits") {
	const limits = {};
	for (const name of LIMIT_NAMES) limits[name] = own[name] ?? auto[name];
	for (const kind of ["Distance", "PolarAngle", "AzimuthAngle"]) {
		const lo = `min${kind}`;
		const hi = `max${kind}`;
		if (limits[lo] <= limits[hi]) continue;
		const ownLo = own[lo] !== null && own[lo] !== undefined;
		const ownHi = own[hi] !== null && own[hi] !== undefined;
		if (ownLo && ownHi) throw new Error(`${where}: ${lo} ${limits[lo]} is above ${hi} ${limits[hi]}`);
		if (ownLo) limits[hi] = limits[lo];
		else limits[lo] = limits[hi];
	}
	return limits;
}

/** An angle in (−π, π]. */
export function wrapAngle(angle) {
	const a = angle - 2 * Math.PI * Math.floor((angle + Math.PI) / (2 * Math.PI));
	return a === -Math.PI ? Math.PI : a;
}

/** The orbit {radius, theta, phi} of an offset [x, y, z] from the target (three's Spherical.setFromVector3). */
export function orbitOf(offset) {
	const [x, y, z] = offset;
	const radius = Math.hypot(x, y, z);
	if (radius === 0) return { radius: 0, theta: 0, phi: 0 };
	return { radius, theta: Math.atan2(x, z), phi: Math.acos(Math.min(1, Math.max(-1, y / radius))) };
}

/** The offset [x, y, z] from the target of an orbit (three's Vector3.setFromSpherical). */
export function offsetOf({ radius, theta, phi }) {
	const s = Math.sin(phi) * radius;
	return [s * Math.sin(theta), Math.cos(phi) * radius, s * Math.cos(theta)];
}

/**
 * An orbit within `limits`, clamped as OrbitControls.update() clamps it (the azimuth range taken
 * mod 2π; a range across ±π keeps the side nearer the angle), so an animated move ends where
 * the controls keep it.
 */
export function clampOrbit({ radius, theta, phi }, limits) {
	let t = theta;
	let min = limits.minAzimuthAngle;
	let max = limits.maxAzimuthAngle;
	if (Number.isFinite(min) && Number.isFinite(max)) {
		if (min < -Math.PI) min += 2 * Math.PI;
		else if (min > Math.PI) min -= 2 * Math.PI;
		if (max < -Math.PI) max += 2 * Math.PI;
		else if (max > Math.PI) max -= 2 * Math.PI;
		if (min <= max) t = Math.max(min, Math.min(max, t));
		else t = t > (min + max) / 2 ? Math.max(min, t) : Math.min(max, t);
	}
	const p = Math.max(limits.minPolarAngle, Math.min(limits.maxPolarAngle, phi));
	return {
		radius: Math.max(limits.minDistance, Math.min(limits.maxDistance, radius)),
		theta: t,
		phi: Math.max(POLE_EPS, Math.min(Math.PI - POLE_EPS, p)),
	};
}

/**
 * The turn in azimuth from `from` to `to` (radians, −2π … 2π): the shorter way round, unless
 * the azimuth `limits` leave a gap that way; then the other way, through the allowed range.
 */
export function azimuthTurn(from, to, limits = UNLIMITED) {
	const short = wrapAngle(to - from);
	const { minAzimuthAngle: min, maxAzimuthAngle: max } = limits;
	const span = max - min;
	if (!(Number.isFinite(min) && Number.isFinite(max)) || span >= 2 * Math.PI) return short;
	// The middle of the forbidden arc, which runs from max up to min + 2π.
	const gap = max + (2 * Math.PI - span) / 2;
	const ahead = wrapAngle(gap - from); // where the gap lies, going the positive way from `from`
	const crosses = short > 0 ? ahead > 0 && ahead < short : ahead < 0 && ahead > short;
	if (!crosses) return short;
	return short > 0 ? short - 2 * Math.PI : short + 2 * Math.PI;
}

/** Ease in and out, cubic: 0 at 0, 1 at 1, level at both ends (t clamped to [0, 1]). */
export function easeInOutCubic(t) {
	const s = Math.min(1, Math.max(0, t));
	return s < 0.5 ? 4 * s * s * s : 1 - (-2 * s + 2) ** 3 / 2;
}

const clamp01 = (t) => Math.min(1, Math.max(0, t));

/**
 * The easings of an animated camera move (setCamera's `easing`, issue 17), each 0 at 0 and 1 at 1
 * (t clamped to [0, 1]): CSS's names, cubic curves (as the Sketchfab Viewer API's and
 * model-viewer's moves ease), "ease-in-out" by default.
 */
export const EASINGS = Object.freeze({
	linear: clamp01,
	"ease-in": (t) => clamp01(t) ** 3,
	"ease-out": (t) => 1 - (1 - clamp01(t)) ** 3,
	"ease-in-out": easeInOutCubic,
});
export const DEFAULT_EASING = "ease-in-out";

/**
 * The camera a fraction `s` of the way from `from` to `to` ({target: [x, y, z], orbit, fovDeg}),
 * orbit-wise, not along the straight line through the product: the target and the field of view
 * linearly, the azimuth by azimuthTurn, the polar angle linearly, the distance geometrically (a
 * zoom of ×2 takes the same time at any scale). Returns {target, orbit, fovDeg, position}.
 */
export function interpolateCamera(from, to, s, limits = UNLIMITED) {
	const lerp = (a, b) => a + (b - a) * s;
	const target = from.target.map((v, i) => lerp(v, to.target[i]));
	const r0 = from.orbit.radius;
	const r1 = to.orbit.radius;
	const orbit = {
		radius: r0 > 0 && r1 > 0 ? r0 * (r1 / r0) ** s : lerp(r0, r1),
		theta: from.orbit.theta + azimuthTurn(from.orbit.theta, to.orbit.theta, limits) * s,
		phi: lerp(from.orbit.phi, to.orbit.phi),
	};
	const offset = offsetOf(orbit);
	return {
		target,
		orbit,
		fovDeg: lerp(from.fovDeg, to.fovDeg),
		position: target.map((v, i) => v + offset[i]),
	};
}
