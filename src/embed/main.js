import { followCanvas } from "../viewer/followCanvas.js";
import { createViewerApi } from "../viewer/viewerApi.js";
import { viewerOnCanvas } from "../viewer/viewerOnCanvas.js";
import { allowedOrigins } from "./allowedOrigins.js";
import { createDispatcher } from "./createDispatcher.js";
import { EVENTS, eventMessage, readyMessage } from "./protocolMessages.js";

// Entry of embed.html, the viewer for iframes (docs/embedding.md): a Viewer filling the frame, driven
// by postMessage commands from the allowed parent origins and, on this page, by window.spmm (the same
// functions). Shows nothing until told, or the scene of the `scene` URL parameter (same origin only).
//
// Scrolling: the wheel zooms only while the frame has focus (after a click or tab into it); before
// that OrbitControls leaves wheel events alone, so they scroll the host page, and touch pans the page
// too (embed.css). Dragging orbits either way. Text from messages is never put into the page.
const params = new URLSearchParams(location.search);
const canvas = document.getElementById("viewer");
const hint = document.getElementById("hint");

const meta = document.querySelector('meta[name="spmm-allowed-origins"]');
const { origins, rejected } = allowedOrigins({
	own: location.origin,
	param: params.get("origins"),
	meta: meta ? meta.content : null,
});
if (rejected.length) console.warn(`embed.html: origins not allowed: ${rejected.join(", ")}`);

const framed = window.parent !== window;
/** Posts to the parent once per allowed origin: the browser delivers only the copy whose origin matches. */
function toParent(message) {
	if (!framed) return;
	for (const origin of origins) window.parent.postMessage(message, origin);
}

// The canvas fills the frame (embed.css); the viewer follows its box and the device pixel ratio,
// and the frame's size wins over a scene's canvas size.
let viewer;
try {
	viewer = viewerOnCanvas(canvas);
} catch (error) {
	// Without WebGL2 the parent gets one error event, {code: "no-webgl", message}, and no ready:
	// there is no viewer to command (docs/embedding.md; issue 16).
	hint.textContent = error.message;
	hint.hidden = false;
	toParent(eventMessage("error", { code: error.code ?? "failed", message: error.message }));
}
if (viewer) start(viewer);

function start(viewer) {
	followCanvas(viewer, canvas);

	// --- wheel and touch only after focus -------------------------------------------------------------

	let hintTimer;
	function setFocused(focused) {
		viewer.controls.enableZoom = focused;
		document.body.toggleAttribute("data-focused", focused);
		if (focused) hint.hidden = true;
	}
	setFocused(document.hasFocus());
	window.addEventListener("focus", () => setFocused(true));
	window.addEventListener("blur", () => setFocused(false));
	canvas.addEventListener("pointerdown", () => {
		canvas.focus({ preventScroll: true });
		setFocused(true);
	});
	canvas.addEventListener(
		"wheel",
		() => {
			if (viewer.controls.enableZoom) return;
			hint.textContent = "Click the view to zoom with the wheel";
			hint.hidden = false;
			clearTimeout(hintTimer);
			hintTimer = setTimeout(() => {
				hint.hidden = true;
			}, 1500);
		},
		{ passive: true },
	);

	// --- the protocol -------------------------------------------------------------------------------

	const api = createViewerApi(viewer);
	window.spmm = api;
	window.spmmViewer = viewer;

	const dispatcher = createDispatcher({
		api,
		origins,
		screenshotPixels: ({ width = viewer.width, height = viewer.height }) => width * height,
	});
	window.addEventListener("message", (event) => {
		dispatcher.handle(event).then(({ status, reason }) => {
			if (status === "ignored" && origins.includes(event.origin))
				console.debug(`embed.html: ignored ${reason}`);
		});
	});
	for (const name of EVENTS) {
		viewer.addEventListener(name, (event) => toParent(eventMessage(name, event.detail ?? {})));
	}
	toParent(readyMessage(dispatcher.commands));

	const given = params.get("scene");
	if (given) {
		const url = new URL(given, location.href);
		if (url.origin !== location.origin) {
			viewer.reportError(new Error("scene: only scenes of this site can be loaded by URL parameter"));
		} else {
			api.loadScene({ url: url.href }).catch((error) => console.error(error));
		}
	}
}
