import { Viewer } from "../../src/viewer/Viewer.js";
import { median } from "../filtering/imageMetrics.js";
import { planeGlb } from "./planeGlb.js";
import { LIGHT, RELIEF_LIGHTS, reliefViews } from "./reliefViews.js";

// Browser side of `npm run bench:relief-frame` (bench/between/benchReliefFrame.mjs drives it):
// two flat samples (bench/between/planeGlb.js) at the same place, one with the relief material
// (issue 14), one with a material without relief for reference; one is shown at a time, so that
// both cover the same pixels. The relief material's knobs parallaxSteps and shadowing change
// between frames (docs/scene.md, "Relief").
const canvas = document.getElementById("viewer");
let viewer;
let views;
const MATERIALS = ["relief", "flat"];

function setView(name) {
	const view = views.find((v) => v.name === name);
	if (!view) throw new Error(`no view ${name}; there are ${views.map((v) => v.name).join(", ")}`);
	viewer.setCamera(view.camera);
	return view;
}

/** Shows the plane of material `which` ("relief" or "flat") alone. */
function show(which) {
	if (!MATERIALS.includes(which)) throw new Error(`no material ${which}; there are ${MATERIALS.join(", ")}`);
	for (const id of MATERIALS) viewer.models.get(id).root.visible = id === which;
	viewer.requestRender();
}

/**
 * Loads both samples and materials into a viewer of width × height (the timed frames' size);
 * the views put `pxPerTexel` screen pixels on a texel at a canvas `screenHeight` pixels high
 * (the screenshots'): the same framing at every size.
 */
window.benchLoad = async ({ width, height, screenHeight, reliefUrl, flatUrl, pxPerTexel }) => {
	viewer = new Viewer(canvas, { width, height, pixelRatio: 1 });
	const manifests = {};
	for (const [id, url] of [
		["relief", reliefUrl],
		["flat", flatUrl],
	]) {
		await viewer.loadModel({ id, bytes: planeGlb({ slot: "fabric" }) });
		manifests[id] = await viewer.loadMaterial(id, new URL(url, location.href).href);
		viewer.assignMaterial(id, "fabric", id);
	}
	viewer.setLights(RELIEF_LIGHTS);
	const m = manifests.relief;
	const texelMetres = m.physicalSize.widthMm / m.texels.width / 1000;
	views = reliefViews({ texelMetres, height: screenHeight, pxPerTexel });
	show("relief");
	const gl = viewer.renderer.getContext();
	const info = gl.getExtension("WEBGL_debug_renderer_info");
	return {
		views,
		lights: RELIEF_LIGHTS,
		lightThetaDeg: LIGHT.thetaDeg,
		renderer: info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
		materials: Object.fromEntries(
			Object.entries(manifests).map(([id, man]) => [
				id,
				{
					name: man.name,
					texels: man.texels,
					physicalSize: man.physicalSize,
					model: man.model,
					relief: man.relief,
				},
			]),
		),
		defaultKnobs: viewer.effectiveKnobs("relief"),
	};
};

/**
 * Puts material `which` on show with the relief knobs {parallaxSteps, shadowing} (ignored by the
 * flat material, which has no relief); returns what the shown material compiles with.
 */
window.benchSetting = (which, knobs) => {
	show(which);
	if (which === "relief") viewer.setMaterialKnobs("relief", knobs);
	return viewer.effectiveKnobs(which);
};

/**
 * Median wall time (ms) of `frames` frames of `view` after two warm-up frames (they compile a
 * changed shader): "direct" renders the scene straight to the canvas (the material's pass alone);
 * "sample" is the viewer's frame, one sample through the accumulation and display passes. A
 * one-pixel readPixels waits for the frame to finish (bench/filtering/filteringPage.js' timing).
 */
window.benchTime = (name, frames, mode) => {
	setView(name);
	const gl = viewer.renderer.getContext();
	const pixel = new Uint8Array(4);
	const times = [];
	for (let f = -2; f < frames; f++) {
		const start = performance.now();
		if (mode === "direct") {
			viewer.renderer.setRenderTarget(null);
			viewer.renderer.render(viewer.scene, viewer.camera);
		} else {
			viewer.renderSamples(1);
		}
		gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
		if (f >= 0) times.push(performance.now() - start);
	}
	return median(times);
};

/** PNG bytes (base64) of `view` with the current setting, width × height, the mean of `samples` samples. */
window.benchScreenshot = async (name, { width, height, samples }) => {
	setView(name);
	const bytes = await viewer.screenshot({ width, height, samples });
	let binary = "";
	for (const b of bytes) binary += String.fromCharCode(b);
	return btoa(binary);
};

window.benchReady = true;
