// The camera attributes of <spmm-viewer> (issue 16; docs/element.md, docs/camera.md), as
// model-viewer's where the meaning is the same:
//
//   camera-controls       present: the user orbits, pans and zooms (mouse, touch, keys); absent: not
//   min-camera-orbit      "θ φ r": the least azimuth, polar angle and distance; "auto" each: from the box
//   max-camera-orbit      (distance and polar angle, src/viewer/cameraMath.js limitsFromBox) or none (azimuth)
//   auto-rotate           present: the camera turns about the product while nobody interacts
//   auto-rotate-delay     ms after load or the last interaction before it turns (3000)
//   rotation-per-second   "30deg", "0.5rad" or "50%" of the default π/32 rad (5.625°) a second
//   interaction-prompt    "auto" (default): a "Drag to rotate" hint 3 s after load until the first
//                         interaction, with camera-controls; "none"
//
// Parsing is pure (tests/unit/cameraAttributes.test.js); applyCameraAttributes puts the values on
// the viewer, InteractionPrompt is the hint in the shadow root.

import { DEFAULT_AUTO_ROTATE } from "../viewer/CameraRig.js";

export const CAMERA_ATTRIBUTES = Object.freeze([
	"camera-controls",
	"min-camera-orbit",
	"max-camera-orbit",
	"auto-rotate",
	"auto-rotate-delay",
	"rotation-per-second",
	"interaction-prompt",
]);
/** How long a change of camera-orbit, camera-target or field-of-view after load eases, in ms. */
export const ORBIT_CHANGE_MS = 300;
/** How long after load without interaction the prompt shows, in ms (model-viewer's threshold). */
export const PROMPT_DELAY_MS = 3000;
export const PROMPT_TEXT = "Drag to rotate";

const NUMBER = "(-?(?:\\d+\\.?\\d*|\\.\\d+)(?:e[-+]?\\d+)?)";
const ANGLE = new RegExp(`^${NUMBER}(deg|rad)$`);
const LENGTH = new RegExp(`^${NUMBER}(m|cm|mm)$`);
const UNIT_METRES = { m: 1, cm: 0.01, mm: 0.001 };

/** "30deg" or "0.5rad" → radians; `name` names the attribute in the error. */
export function parseAngle(text, name) {
	const m = ANGLE.exec(String(text).trim());
	if (!m) throw new Error(`${name}: "${text}" is not an angle (like 30deg or 0.5rad)`);
	return m[2] === "rad" ? Number(m[1]) : (Number(m[1]) * Math.PI) / 180;
}

/** "0.4m", "40cm", "400mm" → metres (≥ 0). */
export function parseLength(text, name) {
	const m = LENGTH.exec(String(text).trim());
	if (!m || !(Number(m[1]) >= 0)) throw new Error(`${name}: "${text}" is not a distance (like 0.4m or 40cm)`);
	return Number(m[1]) * UNIT_METRES[m[2]];
}

/**
 * min-camera-orbit or max-camera-orbit: "θ φ r" (each "auto" or an angle, angle, distance) →
 * {theta, phi, radius}, null for auto; absent (null text) is all auto.
 */
export function parseOrbitLimit(text, name) {
	if (text === null || text === undefined) return { theta: null, phi: null, radius: null };
	const parts = String(text).trim().split(/\s+/);
	if (parts.length !== 3) throw new Error(`${name}: "${text}" is not three values (θ φ r, each may be auto)`);
	const [theta, phi, radius] = parts;
	return {
		theta: theta === "auto" ? null : parseAngle(theta, name),
		phi: phi === "auto" ? null : parseAngle(phi, name),
		radius: radius === "auto" ? null : parseLength(radius, name),
	};
}

/** The two orbit attributes' texts → Viewer.setCameraLimits's argument (every limit; null: auto). */
export function orbitLimits(minText, maxText) {
	const min = parseOrbitLimit(minText, "min-camera-orbit");
	const max = parseOrbitLimit(maxText, "max-camera-orbit");
	return {
		minAzimuthAngle: min.theta,
		maxAzimuthAngle: max.theta,
		minPolarAngle: min.phi,
		maxPolarAngle: max.phi,
		minDistance: min.radius,
		maxDistance: max.radius,
	};
}

/** rotation-per-second: "30deg", "0.5rad" or "50%" (of π/32 rad) a second → degrees a second; null: the default. */
export function parseRotationRate(text) {
	if (text === null || text === undefined) return DEFAULT_AUTO_ROTATE.degreesPerSecond;
	const trimmed = String(text).trim();
	const percent = new RegExp(`^${NUMBER}%$`).exec(trimmed);
	if (percent) return (Number(percent[1]) / 100) * DEFAULT_AUTO_ROTATE.degreesPerSecond;
	return (parseAngle(trimmed, "rotation-per-second") * 180) / Math.PI;
}

/** auto-rotate-delay: milliseconds ≥ 0 ("3000"); null: the default. */
export function parseDelay(text) {
	if (text === null || text === undefined) return DEFAULT_AUTO_ROTATE.delayMs;
	const ms = Number(String(text).trim());
	if (String(text).trim() === "" || !(ms >= 0 && ms <= 3_600_000)) {
		throw new Error(`auto-rotate-delay: "${text}" is not a number of milliseconds from 0 to 3600000`);
	}
	return ms;
}

/** interaction-prompt: "auto" (the default, also for null) or "none". */
export function parseInteractionPrompt(text) {
	const value = text === null || text === undefined ? "auto" : String(text).trim();
	if (value !== "auto" && value !== "none") {
		throw new Error(`interaction-prompt: "${text}" is not auto or none`);
	}
	return value;
}

/**
 * Puts the camera attributes among `names` onto `viewer`. With several names (the element's
 * first application, after a scene loads) only those set are applied, so that a script's own
 * limits or auto-rotation stay; with one (a change) it is applied set or removed, so removing an
 * attribute restores its default. camera-controls, on or off, is applied whenever named. Throws
 * an Error naming the attribute.
 */
export function applyCameraAttributes(element, viewer, names) {
	const apply = (name) => names.includes(name) && (names.length === 1 || element.hasAttribute(name));
	if (names.includes("camera-controls")) {
		const on = element.hasAttribute("camera-controls");
		viewer.controls.enabled = on;
		// Without controls a touch scrolls the page, as over an image.
		element.canvas.style.touchAction = on ? "none" : "auto";
		if (!on) element.interactionPrompt?.hide();
	}
	if (apply("min-camera-orbit") || apply("max-camera-orbit")) {
		const limits = orbitLimits(
			element.getAttribute("min-camera-orbit"),
			element.getAttribute("max-camera-orbit"),
		);
		try {
			viewer.setCameraLimits(limits);
		} catch (error) {
			throw new Error(`min-camera-orbit, max-camera-orbit: ${error.message}`);
		}
	}
	if (apply("auto-rotate") || apply("auto-rotate-delay") || apply("rotation-per-second")) {
		viewer.setAutoRotate({
			enabled: element.hasAttribute("auto-rotate"),
			delayMs: parseDelay(element.getAttribute("auto-rotate-delay")),
			degreesPerSecond: parseRotationRate(element.getAttribute("rotation-per-second")),
		});
	}
	if (apply("interaction-prompt") && element.interactionPrompt) {
		element.interactionPrompt.mode = parseInteractionPrompt(element.getAttribute("interaction-prompt"));
	}
}

const PROMPT_STYLE = `
.interaction-prompt { position: absolute; left: 50%; bottom: 12px; transform: translateX(-50%);
  font: 13px/1.4 system-ui, sans-serif; color: #f0f0f0; background: rgb(20 22 26 / 72%);
  padding: 6px 12px; border-radius: 999px; pointer-events: none; white-space: nowrap; }
.interaction-prompt[hidden] { display: none; }
`;
let promptSheet = null;

/**
 * The "Drag to rotate" hint of interaction-prompt="auto" in `element`'s shadow root: shown
 * PROMPT_DELAY_MS after each load (the element's "load" event) while the user has not interacted
 * and the controls are on, gone at the first interaction (the controls' "start"). Its text is
 * its label; it is aria-hidden, so a screen reader does not announce a mouse hint (the canvas's
 * own label says how to use it).
 */
export class InteractionPrompt {
	#timer = null;
	#interacted = false;
	#mode = "auto";

	constructor(element, controls, root = element.shadowRoot) {
		this.controls = controls;
		if (!promptSheet) {
			// A constructed sheet, as the element's: the built pages' CSP refuses inline styles.
			promptSheet = new CSSStyleSheet();
			promptSheet.replaceSync(PROMPT_STYLE);
		}
		root.adoptedStyleSheets = [...root.adoptedStyleSheets, promptSheet];
		this.node = document.createElement("div");
		this.node.className = "interaction-prompt";
		this.node.setAttribute("part", "interaction-prompt");
		this.node.setAttribute("aria-hidden", "true");
		this.node.textContent = PROMPT_TEXT;
		this.node.hidden = true;
		root.append(this.node);
		controls.addEventListener("start", () => {
			this.#interacted = true;
			this.hide();
		});
		element.addEventListener("load", () => this.arm());
	}

	/** Shows the hint PROMPT_DELAY_MS from now unless the user interacts first. */
	arm(delayMs = PROMPT_DELAY_MS) {
		clearTimeout(this.#timer);
		this.#timer = setTimeout(() => {
			if (this.mode === "auto" && this.controls.enabled && !this.#interacted) this.node.hidden = false;
		}, delayMs);
	}

	get shown() {
		return !this.node.hidden;
	}

	/** "auto" or "none" (interaction-prompt). */
	set mode(mode) {
		this.#mode = mode;
		if (mode === "none") this.hide();
	}

	get mode() {
		return this.#mode;
	}

	hide() {
		clearTimeout(this.#timer);
		this.node.hidden = true;
	}

	dispose() {
		this.hide();
		this.node.remove();
	}
}
