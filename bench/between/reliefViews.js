// The views and the light of the relief benchmark (issue 14, bench/between/benchReliefFrame.mjs):
// a camera looking at the centre of the flat sample (bench/between/planeGlb.js, normal +y) from
// `thetaDeg` off its normal, at a distance that puts `pxPerTexel` screen pixels on a level-0
// texel at the target, so that both views show the mesostructure at the same scale; and one low
// light from the side, where the yarns' self-shadows are long.

/** Degrees to radians. */
const rad = (deg) => (deg * Math.PI) / 180;

/** The unit vector `thetaDeg` from +y, at azimuth `phiDeg` from +x toward +z. */
export function fromNormal(thetaDeg, phiDeg) {
	const t = rad(thetaDeg);
	const p = rad(phiDeg);
	return [Math.sin(t) * Math.cos(p), Math.cos(t), Math.sin(t) * Math.sin(p)];
}

/**
 * The views: [{name, thetaDeg, camera: {position, target, fovDeg}, pxPerTexel}]. `texelMetres` is
 * the world size of one level-0 texel (the material's width in mm / its texels / 1000), `height`
 * the canvas height in pixels. The azimuth (70° from +x, 20° off the v axis) looks along neither
 * yarn direction of the basket weave.
 */
export function reliefViews({ texelMetres, height, pxPerTexel = 5, fovDeg = 30, phiDeg = 70 }) {
	const distance = (texelMetres * height) / (2 * pxPerTexel * Math.tan(rad(fovDeg) / 2));
	const view = (name, thetaDeg) => ({
		name,
		thetaDeg,
		camera: { position: fromNormal(thetaDeg, phiDeg).map((c) => c * distance), target: [0, 0, 0], fovDeg },
		pxPerTexel,
		distance,
	});
	return [view("grazing", 80), view("oblique", 45)];
}

/**
 * The light's direction: 75° from the normal (the measured directions' last ring), from the side
 * (azimuth 160°: 90° around from the views).
 */
export const LIGHT = { thetaDeg: 75, phiDeg: 160 };

/** The scene's one light (Viewer.setLights). */
export const RELIEF_LIGHTS = [
	{ direction: fromNormal(LIGHT.thetaDeg, LIGHT.phiDeg), color: [1, 0.97, 0.92], intensity: 3 },
];
