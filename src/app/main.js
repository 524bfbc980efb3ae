import { CANVAS_MAX_SIZE, CANVAS_MIN_SIZE } from "../material/constants.js";
import { fetchJSON, urlName } from "../material/fetchFile.js";
import { MAX_SCENE_BYTES } from "../material/limits.js";
import { followCanvas } from "../viewer/followCanvas.js";
import { MAX_SAMPLES } from "../viewer/Viewer.js";
import { viewerOnCanvas } from "../viewer/viewerOnCanvas.js";
import { controlPanel } from "./controlPanel.js";

// Entry of index.html: the built-in demo scene, or the scene given by the `scene` URL parameter
// (a URL of the same origin). URL parameters width and height (CSS pixels) fix the canvas size, as
// the screenshot tests do; otherwise it fills the window and follows its resizes. The drawing
// buffer is the CSS size times the device pixel ratio (docs/rendering.md). samples=N sets the
// samples per pixel of the accumulation (over the scene's), as tests do to stay quick; panel=0
// hides the control panel. Text from URLs, scene files and errors is only ever set as textContent,
// never as HTML.
const params = new URLSearchParams(location.search);
const canvas = document.getElementById("viewer");
const status = document.getElementById("status");
const errorPanel = document.getElementById("error");
const progressBar = document.getElementById("progress");

function integerParam(name, min, max) {
	const value = Number.parseInt(params.get(name) ?? "", 10);
	return Number.isFinite(value) && value >= min && value <= max ? value : undefined;
}

function setState(state, text) {
	document.body.dataset.state = state;
	status.textContent = text;
	progressBar.hidden = state !== "loading";
}

export function showError(message) {
	errorPanel.hidden = false;
	errorPanel.textContent = message;
}

function sceneUrl() {
	const fallback = new URL(`${import.meta.env.BASE_URL}scenes/demo.json`, location.href);
	const given = params.get("scene");
	if (!given) return fallback;
	const url = new URL(given, location.href);
	if (url.origin !== location.origin) {
		showError(`scene ${given}: only scenes of this site can be loaded by URL parameter; showing the demo`);
		return fallback;
	}
	return url;
}

const fixed = {
	width: integerParam("width", CANVAS_MIN_SIZE, CANVAS_MAX_SIZE),
	height: integerParam("height", CANVAS_MIN_SIZE, CANVAS_MAX_SIZE),
};
canvas.style.width = fixed.width ? `${fixed.width}px` : "100vw";
canvas.style.height = fixed.height ? `${fixed.height}px` : "100vh";
const samples = integerParam("samples", 1, MAX_SAMPLES);

let viewer;
try {
	viewer = viewerOnCanvas(canvas);
} catch (error) {
	// Without WebGL2 (error.code "no-webgl") the page says so, and loads nothing (issue 16).
	setState("error", "The 3D viewer cannot start in this browser.");
	showError(error.message);
}
if (viewer) start(viewer);

function start(viewer) {
	window.spmmViewer = viewer;
	// The canvas's CSS box and the device pixel ratio, followed; a scene's canvas size gives way to them.
	followCanvas(viewer, canvas);
	// The bar shows the whole load's one monotonic figure; the status (a live region a screen reader
	// announces) changes only at milestones: loading, ready, an error (issue 16).
	viewer.addEventListener("progress", ({ detail }) => {
		if (document.body.dataset.state !== "loading") setState("loading", "Loading…");
		progressBar.value = detail.totalProgress;
	});
	// Every failed scene load (this page's, or the panel's) ends in the error state: a failed load
	// cancels its downloads still in flight, so no progress event follows its error event.
	viewer.addEventListener("error", ({ detail }) => {
		setState("error", "The scene could not be loaded.");
		showError(detail.message);
	});
	viewer.addEventListener("loaded", () => {
		viewer.addEventListener("render", () => setState("ready", viewer.name ?? "ready"), { once: true });
	});
	viewer.addEventListener("contextlost", () => setState("loading", "Graphics context lost; restoring…"));
	viewer.addEventListener("contextrestored", () => setState("ready", "Graphics context restored"));

	setState("loading", "Loading…");
	const url = sceneUrl();
	fetchJSON(url, { maxBytes: MAX_SCENE_BYTES })
		.then((scene) => viewer.loadScene(scene, { baseUrl: url.href, where: urlName(url) }))
		.then(() => {
			if (samples) viewer.setSamples(samples); // before the first frame: loadScene's is the next one
			if (params.get("panel") !== "0") controlPanel(viewer, { onError: showError });
			viewer.requestRender();
		})
		.catch((error) => {
			setState("error", "The scene could not be loaded.");
			showError(error.message);
			console.error(error);
		});
}
