import { UNLIMITED } from "../../src/viewer/cameraMath.js";
import { Viewer } from "../../src/viewer/Viewer.js";
import { BILINEAR_KNOBS, REFERENCE_KNOBS, SETTINGS } from "./filteringSettings.js";
import { filteringViews, orbit } from "./filteringViews.js";
import { coverageMask, displayImage, flicker, median, psnr } from "./imageMetrics.js";

// Browser side of `npm run bench:filtering` (bench/filtering/benchFiltering.mjs drives it): the
// demo scene in a Viewer, rendered into its float accumulation target (Viewer.readMean) and
// compared, as displayed, with references kept in this page. The accumulation renders over a
// transparent background (src/viewer/Accumulator.js), so the mean's alpha is the model's
// coverage, which gives the mask the metrics use; the screenshots show the scene's background.
const canvas = document.getElementById("viewer");
let viewer;
let views;
const references = new Map(); // `${view}/${kind}` → {display, mask}

function setView(name) {
	const view = views.find((v) => v.name === name);
	if (!view) throw new Error(`no view ${name}`);
	return view;
}

function renderMean(camera, knobs, samples) {
	viewer.setCamera(camera);
	viewer.setKnobs(knobs);
	viewer.renderSamples(samples);
	return viewer.readMean();
}

window.benchLoad = async ({ width, height }) => {
	viewer = new Viewer(canvas, { width, height, pixelRatio: 1 });
	viewer.setCameraLimits(UNLIMITED); // the close-ups and far views go past a shopper's limits
	await viewer.loadScene(await (await fetch("/scenes/demo.json")).json(), {
		baseUrl: new URL("/scenes/demo.json", location.href).href,
	});
	views = filteringViews(viewer);
	return { views, renderer: rendererName() };
};

function rendererName() {
	const gl = viewer.renderer.getContext();
	const info = gl.getExtension("WEBGL_debug_renderer_info");
	return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
}

/** Renders and keeps a reference of `view`: kind "nearest" or "bilinear", `samples` spp. */
window.benchReference = (name, kind, samples) => {
	const view = setView(name);
	const mean = renderMean(view.camera, kind === "bilinear" ? BILINEAR_KNOBS : REFERENCE_KNOBS, samples);
	const mask = coverageMask(mean);
	references.set(`${name}/${kind}`, { display: displayImage(mean), mask });
	return { covered: mask.reduce((s, v) => s + v, 0) };
};

/** PSNR (dB) of a setting's image of `view` against its `kind` reference. */
window.benchPsnr = (name, setting, kind = "nearest", samples = SETTINGS[setting].samples) => {
	const view = setView(name);
	const ref = references.get(`${name}/${kind}`);
	const mean = renderMean(view.camera, SETTINGS[setting].knobs, samples);
	return psnr(displayImage(mean), ref.display, ref.mask);
};

/**
 * Flicker of a setting (or the reference, setting null with `samples`) while the camera orbits
 * `step` degrees a frame for `frames` frames: the mean absolute frame-to-frame difference.
 */
window.benchFlicker = (name, setting, frames, step, samples) => {
	const view = setView(name);
	const knobs = setting ? SETTINGS[setting].knobs : REFERENCE_KNOBS;
	const n = samples ?? SETTINGS[setting].samples;
	const images = [];
	for (let f = 0; f < frames; f++)
		images.push(displayImage(renderMean(orbit(view.camera, f * step), knobs, n)));
	return flicker(images, references.get(`${name}/nearest`).mask);
};

/**
 * Median wall time (ms) of one frame: "direct" renders the scene straight to the canvas, as the
 * viewer did before issue 13; "sample" renders one sample through the accumulation and display
 * passes. A one-pixel readPixels waits for the frame to finish.
 */
window.benchTime = (name, setting, frames, mode) => {
	const view = setView(name);
	viewer.setCamera(view.camera);
	viewer.setKnobs(SETTINGS[setting].knobs);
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
		if (f >= 0) times.push(performance.now() - start); // two warm-up frames
	}
	return median(times);
};

/**
 * The governor while dragging: the viewer interacting, the camera orbiting `step` degrees an
 * animation frame. Returns the median frame time, the scales and qualities it chose, and the
 * PSNR and flicker of the frames as shown (the canvas, 8-bit) against the nearest reference.
 */
window.benchGovernor = async (name, frames, step, budgetMs) => {
	const view = setView(name);
	viewer.setKnobs(SETTINGS.pyramid.knobs);
	viewer.setFrameBudget(budgetMs);
	viewer.setInteracting(true);
	const copy = document.createElement("canvas");
	copy.width = viewer.width;
	copy.height = viewer.height;
	const context = copy.getContext("2d", { willReadFrequently: true });
	const shown = [];
	const stats = [];
	for (let f = 0; f < frames; f++) {
		await new Promise((resolve) => {
			viewer.addEventListener(
				"render",
				() => {
					// the same task as the frame: the drawing buffer is still there
					context.drawImage(viewer.canvas, 0, 0);
					resolve();
				},
				{ once: true },
			);
			viewer.setCamera(orbit(view.camera, f * step));
		});
		const s = viewer.getStats();
		stats.push({ frameMs: s.frameMs, scale: s.renderScale, quality: s.interactionQuality });
		const bytes = context.getImageData(0, 0, copy.width, copy.height).data;
		const display = new Float32Array(copy.width * copy.height * 3);
		for (let i = 0; i < copy.width * copy.height; i++)
			for (let c = 0; c < 3; c++) display[3 * i + c] = bytes[4 * i + c] / 255;
		shown.push(display);
	}
	viewer.setInteracting(false);
	const ref = references.get(`${name}/nearest`);
	const settled = stats.slice(Math.floor(frames / 2)); // after the governor has adapted
	return {
		frameMs: median(settled.map((s) => s.frameMs)),
		scales: stats.map((s) => s.scale),
		qualities: [...new Set(stats.map((s) => s.quality))],
		psnr: median(shown.slice(Math.floor(frames / 2)).map((d) => psnr(d, ref.display, ref.mask))),
		flicker: flicker(shown.slice(Math.floor(frames / 2)), ref.mask),
	};
};

/** PNG bytes (base64) of `view` under a setting, with the scene's background. */
window.benchScreenshot = async (name, setting) => {
	const view = setView(name);
	viewer.setCamera(view.camera);
	viewer.setKnobs(SETTINGS[setting].knobs);
	const bytes = await viewer.screenshot({ samples: SETTINGS[setting].samples });
	let binary = "";
	for (const b of bytes) binary += String.fromCharCode(b);
	return btoa(binary);
};

window.benchReady = true;
