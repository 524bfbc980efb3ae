import { UNLIMITED } from "../../src/viewer/cameraMath.js";
import { Viewer } from "../../src/viewer/Viewer.js";
import { median } from "../filtering/imageMetrics.js";
import { planeGlb } from "./planeGlb.js";
import { VARIANTS } from "./reliefSettings.js";
import { LIGHT, RELIEF_LIGHTS, reliefViews } from "./reliefViews.js";

// Browser side of `npm run bench:relief-frame` (bench/between/benchReliefFrame.mjs drives it):
// one flat sample (bench/between/planeGlb.js) per compiled variant of the relief material (issue
// 14: the march compiled out, the march, the march with the horizon shadowing) and one with a
// material without relief, all at the same place; one is shown at a time, so that each covers
// the same pixels. Each variant is a material of its own id (the same URL: the viewer fetches it
// once), so that going from one to another never recompiles: a frame of each can follow a frame
// of another. The step count is a uniform (docs/scene.md, "Relief").
const canvas = document.getElementById("viewer");
let viewer;
let views;

function setView(name) {
	const view = views.find((v) => v.name === name);
	if (!view) throw new Error(`no view ${name}; there are ${views.map((v) => v.name).join(", ")}`);
	viewer.setCameraLimits(UNLIMITED); // grazing views go below a shopper's lowest angle
	viewer.setCamera(view.camera);
	return view;
}

/**
 * Loads the samples and materials into a viewer of width × height (the timed frames' size); the
 * views put `pxPerTexel` screen pixels on a texel at a canvas `screenHeight` pixels high (the
 * screenshots'): the same framing at every size.
 */
window.benchLoad = async ({ width, height, screenHeight, reliefUrl, flatUrl, pxPerTexel }) => {
	viewer = new Viewer(canvas, { width, height, pixelRatio: 1 });
	viewer.setLights(RELIEF_LIGHTS);
	const manifests = {};
	for (const [id, variant] of Object.entries(VARIANTS)) {
		await viewer.loadModel({ id, bytes: planeGlb({ slot: "fabric" }) });
		const url = new URL(variant.material === "flat" ? flatUrl : reliefUrl, location.href).href;
		manifests[variant.material] = await viewer.loadMaterial(id, url, { knobs: variant.knobs });
		viewer.assignMaterial(id, "fabric", id);
	}
	const m = manifests.relief;
	const texelMetres = m.physicalSize.widthMm / m.texels.width / 1000;
	views = reliefViews({ texelMetres, height: screenHeight, pxPerTexel });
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
		variantKnobs: Object.fromEntries(Object.keys(VARIANTS).map((id) => [id, viewer.effectiveKnobs(id)])),
	};
};

/**
 * Shows variant `id` alone, with `steps` march steps where it marches; returns what it compiles
 * with (a step count above 0 on a marching variant is a uniform: no recompile).
 */
function show(id, steps) {
	if (!VARIANTS[id]) throw new Error(`no variant ${id}; there are ${Object.keys(VARIANTS).join(", ")}`);
	for (const other of Object.keys(VARIANTS)) viewer.models.get(other).root.visible = other === id;
	if (VARIANTS[id].knobs.parallaxSteps > 0) viewer.setMaterialKnobs(id, { parallaxSteps: steps });
	return viewer.effectiveKnobs(id);
}

window.benchSetting = (id, steps) => show(id, steps);

/**
 * Wall time (ms) of one frame of `view` with setting {variant, steps}: "direct" renders the scene
 * straight to the canvas (the material's pass alone); "sample" is the viewer's frame, one sample
 * through the accumulation and display passes. A one-pixel readPixels waits for the frame to
 * finish (bench/filtering/filteringPage.js' timing).
 */
function frameMs(name, mode) {
	setView(name);
	const gl = viewer.renderer.getContext();
	const pixel = new Uint8Array(4);
	const start = performance.now();
	if (mode === "direct") {
		viewer.renderer.setRenderTarget(null);
		viewer.renderer.render(viewer.scene, viewer.camera);
	} else {
		viewer.renderSamples(1);
	}
	gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
	return performance.now() - start;
}

/**
 * One pass of the timing: a frame of every setting ([{key, variant, steps}]) in every view and
 * mode, the settings in the order given; {key: {"view/mode": ms}}. `warmUp` frames of each
 * first, untimed (the first compiles its variant's program).
 */
window.benchPass = (settings, viewNames, modes, warmUp = 0) => {
	const out = {};
	for (const s of settings) {
		show(s.variant, s.steps);
		out[s.key] = {};
		for (const name of viewNames)
			for (const mode of modes) {
				for (let i = 0; i < warmUp; i++) frameMs(name, mode);
				out[s.key][`${name}/${mode}`] = frameMs(name, mode);
			}
	}
	return out;
};

/** The median of a setting's frame times over `frames` frames (for a check by hand). */
window.benchTime = (setting, name, frames, mode) => {
	show(setting.variant, setting.steps);
	frameMs(name, mode);
	const times = [];
	for (let f = 0; f < frames; f++) times.push(frameMs(name, mode));
	return median(times);
};

/** PNG bytes (base64) of `view` with setting {variant, steps}, width × height, `samples` samples. */
window.benchScreenshot = async (setting, name, { width, height, samples }) => {
	show(setting.variant, setting.steps);
	setView(name);
	const bytes = await viewer.screenshot({ width, height, samples });
	let binary = "";
	for (const b of bytes) binary += String.fromCharCode(b);
	return btoa(binary);
};

window.benchReady = true;
