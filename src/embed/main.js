import { defineSpmmViewer } from "../element/SpmmViewerElement.js";
import { createViewerApi } from "../viewer/viewerApi.js";
import { allowedOrigins, parentOrigin } from "./allowedOrigins.js";
import { createDispatcher } from "./createDispatcher.js";
import {
	EVENTS,
	eventMessage,
	PROTOCOL_VERSION,
	readyMessage,
	VERSION_2_EVENTS,
} from "./protocolMessages.js";
import { throttle } from "./throttle.js";

/** The shortest time between two camerachange messages (ms): ten a second, however fast the frames. */
export const CAMERA_CHANGE_MS = 100;

// Entry of embed.html, the viewer for iframes (docs/embedding.md): a <spmm-viewer> without src filling
// the frame (one viewer, not three: issue 16), whose Viewer is driven by postMessage commands from the
// allowed parent origins and, on this page, by window.spmm (the same functions). Shows nothing until
// told, or the scene of the `scene` URL parameter (same origin only).
//
// Scrolling: the wheel zooms only while the frame has focus (after a click or tab into it); before
// that OrbitControls leaves wheel events alone, so they scroll the host page, and touch pans the page
// too (embed.css). Dragging orbits either way. Text from messages is never put into the page.
const params = new URLSearchParams(location.search);
const element = document.getElementById("viewer");
const hint = document.getElementById("hint");

const meta = document.querySelector('meta[name="spmm-allowed-origins"]');
const { origins, rejected } = allowedOrigins({
	own: location.origin,
	param: params.get("origins"),
	meta: meta ? meta.content : null,
});
if (rejected.length) console.warn(`embed.html: origins not allowed: ${rejected.join(", ")}`);

const framed = window.parent !== window;
/**
 * The parent: its origin (null until known: src/embed/allowedOrigins.js parentOrigin) and the
 * version it speaks (that of its last command; the viewer's until it sends one). Issue 17.
 */
const parent = {
	origin: framed
		? parentOrigin({ ancestorOrigins: location.ancestorOrigins, referrer: document.referrer, origins })
		: null,
	version: PROTOCOL_VERSION,
};
/** Posts to the parent at its origin only, so that no other origin's copy makes a console warning. */
function toParent(message) {
	if (framed && parent.origin) window.parent.postMessage(message, parent.origin);
}

// The element fills the frame (embed.css); its viewer follows its box and the device pixel ratio,
// and the frame's size wins over a scene's canvas size. Defining it upgrades the element at once:
// its viewer is there after, or its error event has come (no WebGL2).
let failure = null;
const onFailure = (event) => {
	failure = event.detail;
};
element.addEventListener("error", onFailure);
defineSpmmViewer();
element.removeEventListener("error", onFailure);
if (element.viewer) {
	start(element.viewer, element.canvas);
} else {
	// Without WebGL2 the parent gets one error event, {code: "no-webgl", message}, and no ready:
	// there is no viewer to command (docs/embedding.md; issue 16). The element shows the message.
	const { code = "failed", message = "embed.html: the viewer did not start" } = failure ?? {};
	toParent(eventMessage("error", { code, message }));
}

function start(viewer, canvas) {
	canvas.setAttribute("aria-label", "Rendered material; click, then drag to orbit and scroll to zoom");
	// OrbitControls sets touch-action: none on the canvas itself; embed.css decides it instead, by focus.
	canvas.style.touchAction = "";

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

	const api = createViewerApi(viewer, { hotspots: element.hotspotLayer });
	window.spmm = api;
	window.spmmViewer = viewer;

	const dispatcher = createDispatcher({
		api,
		origins,
		screenshotPixels: ({ width = viewer.width, height = viewer.height }) => width * height,
		onCommand: ({ origin, source, version }) => {
			if (source !== window.parent) return; // another window of an allowed origin: replies only
			parent.origin = origin;
			parent.version = version;
		},
	});
	window.addEventListener("message", (event) => {
		dispatcher.handle(event).then(({ status, reason }) => {
			if (status === "ignored" && origins.includes(event.origin))
				console.debug(`embed.html: ignored ${reason}`);
		});
	});
	// The events, in the parent's version; version 2's only to a parent that speaks it.
	const post = (name, detail) => {
		if (parent.version < 2 && VERSION_2_EVENTS.includes(name)) return;
		toParent(eventMessage(name, detail ?? {}, parent.version));
	};
	const cameraChange = throttle((detail) => post("camerachange", detail), CAMERA_CHANGE_MS);
	const sources = { select: [element, "select"], hotspotclick: [element, "hotspot-click"] };
	for (const name of EVENTS) {
		const [source, type] = sources[name] ?? [viewer, name]; // a click or tap is the element's event
		if (name === "camerachange") {
			source.addEventListener(type, (event) => cameraChange(event.detail));
		} else if (name === "camerastop") {
			source.addEventListener(type, (event) => {
				cameraChange.flush(); // the last change, then the stop
				post(name, event.detail);
			});
		} else {
			source.addEventListener(type, (event) => post(name, event.detail));
		}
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
