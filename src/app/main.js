import { defineSpmmViewer } from "../element/SpmmViewerElement.js";
import { appParams } from "./appParams.js";
import { controlPanel } from "./controlPanel.js";
import { el } from "./panel/panelElements.js";
import { swatchRows } from "./swatchRows.js";
import { viewControls } from "./viewControls.js";

// Entry of index.html (docs/app.md): a shopper's page on <spmm-viewer> (issue 16: one viewer,
// not three). The element makes the Viewer and follows its box and the device pixel ratio; this
// page gives it its scene (the `scene` URL parameter, same origin only, else the demo) and puts
// the shopper's controls over it: swatches for the slots with alternatives, "Reset view",
// "Fullscreen", and "Settings" for the developer panel (closed; `panel=1` open, `panel=0` none).
// URL parameters width and height fix the viewer's CSS size, as the screenshot tests do;
// samples=N sets the samples per pixel over the scene's. The page's state is body[data-state]
// ("loading" | "ready" | "error"); #status, a live region, changes only at those milestones.
// Text from URLs, scene files and errors is only ever set as textContent, never as HTML.
const params = appParams(location.search, location.href, `${import.meta.env.BASE_URL}scenes/demo.json`);
const element = document.getElementById("viewer");
const status = document.getElementById("status");
const errorPanel = document.getElementById("error");
const progressBar = document.getElementById("progress");

function setState(state, text) {
	document.body.dataset.state = state;
	status.textContent = text;
	progressBar.hidden = state !== "loading";
}

function showError(message) {
	errorPanel.hidden = false;
	errorPanel.textContent = message;
}

element.style.width = params.width ? `${params.width}px` : "100vw";
element.style.height = params.height ? `${params.height}px` : "100vh";
if (params.refused) showError(params.refused);

// Every error of the element: without WebGL2 (code "no-webgl") it never had a viewer; a scene that
// does not load (its file, a model, a material, a field; the panel's loads too) ends in the error
// state, its message shown. A failed load cancels its downloads: no progress follows its error.
element.addEventListener("error", ({ detail }) => {
	const noWebgl = detail.code === "no-webgl";
	setState(
		"error",
		noWebgl ? "The 3D viewer cannot start in this browser." : "The scene could not be loaded.",
	);
	showError(detail.message);
});
setState("loading", "Loading…");
defineSpmmViewer(); // upgrades the element: its Viewer, or the error above
if (element.viewer) start(element.viewer);

function start(viewer) {
	window.spmmViewer = viewer;
	// The bar shows a scene load's one monotonic figure; a swatch's load shows on the swatch.
	viewer.addEventListener("progress", ({ detail }) => {
		if (!viewer.sceneLoad) return;
		if (document.body.dataset.state !== "loading") setState("loading", "Loading…");
		progressBar.value = detail.totalProgress;
	});
	viewer.addEventListener("loaded", () => {
		viewer.addEventListener("render", () => setState("ready", viewer.name ?? "ready"), { once: true });
	});
	viewer.addEventListener("contextlost", () => setState("loading", "Graphics context lost; restoring…"));
	viewer.addEventListener("contextrestored", () => setState("ready", "Graphics context restored"));

	// The scene's own view, for "Reset view": the camera as the scene set it (or framed it), taken
	// when the first frame with its materials is due ("preview" when streaming, else "loaded").
	let home = null;
	let previewed = false; // this load's view is taken (at its "preview")
	const takeHome = () => {
		home = {
			position: viewer.camera.position.toArray(),
			target: viewer.controls.target.toArray(),
			fovDeg: viewer.camera.fov,
		};
	};
	const swatches = swatchRows(viewer, { onError: showError, onChange: () => panel?.refresh() });
	let panel = null;
	let built = false;
	const build = () => {
		if (built) return;
		built = true;
		if (params.samples) viewer.setSamples(params.samples); // before the first frame: it is the next one
		let aside = null;
		if (params.panel !== "none") {
			aside = el("aside", { id: "panel", ariaLabel: "Viewer controls" });
			panel = controlPanel(viewer, { container: aside, onError: showError });
		}
		const controls = viewControls(viewer, { home: () => home, panel: aside, open: params.panel === "open" });
		document.body.append(controls.node, swatches.node, ...(aside ? [aside] : []));
	};
	const shown = () => {
		build();
		swatches.render();
	};
	viewer.addEventListener("preview", () => {
		previewed = true;
		// A page that fills a window of any shape shows the whole product (issue 16: the demo's
		// camera cut the shoe off on a phone); a fixed size (screenshots) keeps the scene's camera.
		if (!params.width && !params.height) viewer.fitModelsInView();
		takeHome();
		shown();
	});
	viewer.addEventListener("loaded", () => {
		if (!previewed) takeHome();
		previewed = false;
		shown();
		panel?.refresh(); // every material now has its whole tier, which the knobs are bounded by
	});
	viewer.addEventListener("error", () => {
		previewed = false; // a load that failed after its preview: the next one takes its own view
	});
	element.setAttribute("src", params.scene.href);
}
