import { MathUtils, Spherical, Vector3 } from "three";
import { fetchJSON, urlName } from "../material/fetchFile.js";
import { MAX_SCENE_BYTES } from "../material/limits.js";
import { followCanvas } from "../viewer/followCanvas.js";
import { viewerOnCanvas } from "../viewer/viewerOnCanvas.js";
import {
	applyCameraAttributes,
	CAMERA_ATTRIBUTES,
	InteractionPrompt,
	ORBIT_CHANGE_MS,
} from "./cameraAttributes.js";
import { HOTSPOT_STYLE, HotspotLayer } from "./HotspotLayer.js";
import { watchTaps } from "./watchTaps.js";

// <spmm-viewer> (issue 16): the viewer as a custom element a product page uses without an iframe.
// Attributes follow model-viewer's where the meaning is the same (docs/element.md):
//
//   src                 a scene file (schemas/scene.schema.json)
//   camera-orbit        "θ φ r": azimuth and polar angle (deg) and distance (m, or "auto"), as model-viewer's
//   camera-target       "x y z" (m)
//   field-of-view       "30deg"
//   exposure, shadow-intensity, environment-image ("neutral": the studio environment; "none"; a URL)
//   quality             a preset: full, balanced, fast, lobes
//   loading             "eager" (default) or "lazy": load when the element first comes into view
//   poster              an image shown until the first frame with the real materials
//   reveal              "auto" (default): that frame shows at once; "manual": the canvas stays hidden
//                       behind the poster until dismissPoster()
//   camera-controls, min-/max-camera-orbit, auto-rotate, auto-rotate-delay, rotation-per-second,
//   interaction-prompt  the camera's (src/element/cameraAttributes.js; docs/camera.md)
//
// Events: "progress" ({totalProgress}: monotonic, 0 … 1), "load", "error" ({message, code?}),
// "camera-change", "select" (a click or tap: viewer.pick's {model, slot, material, uv, materialUv,
// point, normal}, every field null on a miss), "hotspot-click" ({id}). Methods: toBlob({mimeType,
// qualityArgument, width, height, samples, bitDepth, transparent}), getCameraOrbit(), dismissPoster(), showPoster(), addHotspot({id, position,
// normal?, label?}), removeHotspot(id), hotspots() (issue 17; src/element/HotspotLayer.js), and
// `viewer` (the Viewer, src/viewer/Viewer.js) for everything else. Without src nothing loads: a page drives `viewer` itself (embed.html).

const STYLE = `
:host { display: block; position: relative; width: 300px; height: 150px; contain: strict; }
canvas { display: block; width: 100%; height: 100%; touch-action: none; outline: none; }
.poster { position: absolute; inset: 0; width: 100%; height: 100%; object-fit: contain; pointer-events: none; }
.poster[hidden], .message[hidden] { display: none; }
.message { position: absolute; left: 8px; right: 8px; bottom: 8px; font: 13px/1.4 system-ui, sans-serif;
  color: #f0f0f0; background: rgb(20 22 26 / 80%); padding: 6px 10px; border-radius: 4px; }
${HOTSPOT_STYLE}`;

let sheet = null;
/** STYLE as one constructed sheet, shared by every element (made on first use: not at import). */
function elementSheet() {
	if (!sheet) {
		sheet = new CSSStyleSheet();
		sheet.replaceSync(STYLE);
	}
	return sheet;
}

const ATTRIBUTES = [
	"src",
	"camera-orbit",
	"camera-target",
	"field-of-view",
	"exposure",
	"shadow-intensity",
	"environment-image",
	"quality",
	"loading",
	"poster",
	"reveal",
	...CAMERA_ATTRIBUTES,
];

/** "30deg 75deg 0.4m" (or rad, mm, cm; "auto" keeps the current value) → {theta, phi, radius}. */
export function parseOrbit(text, current) {
	const parts = String(text).trim().split(/\s+/);
	if (parts.length !== 3) throw new Error(`camera-orbit: "${text}" is not three values (θ φ r)`);
	const angle = (v, now) => {
		if (v === "auto") return now;
		const m = /^(-?[\d.]+(?:e-?\d+)?)(deg|rad)?$/.exec(v);
		if (!m) throw new Error(`camera-orbit: "${v}" is not an angle (like 30deg or 0.5rad)`);
		return m[2] === "rad" ? Number(m[1]) : MathUtils.degToRad(Number(m[1]));
	};
	const length = (v, now) => {
		if (v === "auto") return now;
		const m = /^([\d.]+(?:e-?\d+)?)(m|cm|mm)?$/.exec(v);
		if (!m || !(Number(m[1]) > 0)) throw new Error(`camera-orbit: "${v}" is not a distance (like 0.4m)`);
		return Number(m[1]) * { m: 1, cm: 0.01, mm: 0.001 }[m[2] ?? "m"];
	};
	return {
		theta: angle(parts[0], current.theta),
		phi: angle(parts[1], current.phi),
		radius: length(parts[2], current.radius),
	};
}

/** "x y z" in metres (an optional "m" each) → [x, y, z]. */
export function parseTarget(text) {
	const values = String(text)
		.trim()
		.split(/\s+/)
		.map((v) => Number(v.replace(/m$/, "")));
	if (values.length !== 3 || !values.every(Number.isFinite))
		throw new Error(`camera-target: "${text}" is not three lengths (x y z, metres)`);
	return values;
}

export class SpmmViewerElement extends HTMLElement {
	static get observedAttributes() {
		return ATTRIBUTES;
	}

	constructor() {
		super();
		// delegatesFocus: focusing the element focuses its canvas, whose keys the camera reads.
		const root = this.attachShadow({ mode: "open", delegatesFocus: true });
		// An adopted sheet, not a <style>: the built pages' CSP (style-src 'self', vite.config.js)
		// refuses inline style elements, shadow roots' too.
		root.adoptedStyleSheets = [elementSheet()];
		root.innerHTML = `<canvas part="canvas" tabindex="0"></canvas><img class="poster" part="poster" alt="" hidden><div class="message" part="message" role="status" hidden></div>`;
		this.canvas = root.querySelector("canvas");
		this.posterImage = root.querySelector(".poster");
		this.message = root.querySelector(".message");
		this.viewer = null;
		this.loaded = false;
		this.loadedSrc = null;
		this.framed = false; // the first frame with a scene's materials has been drawn
		this.posterCall = null; // reveal: "dismissed" or "shown", the last of dismissPoster / showPoster
	}

	connectedCallback() {
		if (this.viewer) return;
		try {
			this.viewer = viewerOnCanvas(this.canvas, this.getBoundingClientRect());
		} catch (error) {
			this.#updatePoster(); // no WebGL2: the poster stays, with the message
			this.#fail(error);
			return;
		}
		this.stopFollowing = followCanvas(this.viewer, this.canvas);
		const viewer = this.viewer;
		viewer.addEventListener("progress", ({ detail }) =>
			this.#emit("progress", { totalProgress: detail.totalProgress }),
		);
		viewer.addEventListener("error", ({ detail }) => {
			this.reported = detail.message; // a failed loadScene also throws it: emitted once
			this.#emit("error", { message: detail.message });
		});
		viewer.controls.addEventListener("change", () =>
			this.#emit("camera-change", { source: viewer.cameraRig.source }),
		);
		// The user moves the camera only with camera-controls (model-viewer's); the hint says how.
		this.interactionPrompt = new InteractionPrompt(this, viewer.controls);
		applyCameraAttributes(this, viewer, ["camera-controls"]);
		// A click or tap, not a drag: what is under it (src/viewer/pickModel.js), misses too.
		this.stopTaps = watchTaps(this.canvas, (x, y) => this.#emit("select", viewer.pick(x, y)));
		// Above the canvas, below the poster and the message (issue 17).
		this.hotspotLayer = new HotspotLayer(this.shadowRoot, viewer, {
			onClick: (id) => this.#emit("hotspot-click", { id }),
		});
		this.shadowRoot.insertBefore(this.shadowRoot.lastChild, this.posterImage);
		this.#updatePoster();
		if (this.getAttribute("loading") === "lazy") {
			this.observer = new IntersectionObserver((entries) => {
				if (!entries.some((e) => e.isIntersecting)) return;
				this.observer.disconnect();
				this.observer = null;
				this.#load();
			});
			this.observer.observe(this);
		} else {
			this.#load();
		}
	}

	disconnectedCallback() {
		this.observer?.disconnect();
	}

	attributeChangedCallback(name) {
		if (!this.viewer) return;
		if (name === "src") {
			if (!this.observer && this.loadedSrc !== this.getAttribute("src")) this.#load();
			return;
		}
		if (name === "poster" || name === "reveal") this.#updatePoster();
		else if (this.loaded) this.#applyAttributes([name]);
	}

	/**
	 * Adds a hotspot, or replaces the one of that id: a world point [x, y, z] (m), an optional normal
	 * (it shows only while it faces the camera) and a label shown as text. Returns {id, position,
	 * normal, label, visible, x, y} (x, y: CSS pixels in the element). Throws an Error naming the
	 * field (src/element/readHotspot.js).
	 */
	addHotspot(spec) {
		return this.#hotspots().add(spec);
	}

	/** Removes a hotspot; whether there was one. */
	removeHotspot(id) {
		return this.#hotspots().remove(id);
	}

	/** The hotspots, as addHotspot returns them, in the order they were added. */
	hotspots() {
		return this.#hotspots().list();
	}

	#hotspots() {
		if (!this.hotspotLayer) throw new Error("spmm-viewer: no viewer (WebGL2 did not start), so no hotspots");
		return this.hotspotLayer;
	}

	/** The camera's {theta, phi, radius} (radians, metres), as model-viewer's getCameraOrbit. */
	getCameraOrbit() {
		const offset = this.viewer.camera.position.clone().sub(this.viewer.controls.target);
		const s = new Spherical().setFromVector3(offset);
		return { theta: s.theta, phi: s.phi, radius: s.radius };
	}

	/**
	 * Reveals the scene in place of the poster (reveal="manual"), as soon as its first frame is
	 * drawn; a lazy element waiting to come into view starts loading (as model-viewer's).
	 */
	dismissPoster() {
		this.posterCall = "dismissed";
		if (this.observer) {
			this.observer.disconnect();
			this.observer = null;
			this.#load();
		}
		this.#updatePoster();
	}

	/** Hides the scene behind the poster again, until dismissPoster() (whatever reveal says). */
	showPoster() {
		this.posterCall = "shown";
		this.#updatePoster();
	}

	/** A Blob of the converged picture ({mimeType: "image/png", width, height} of the element's size). */
	async toBlob({
		mimeType = "image/png",
		qualityArgument,
		width,
		height,
		samples,
		bitDepth,
		transparent,
	} = {}) {
		// model-viewer's toBlob options, and the screenshot's (issue 17): 16-bit PNG, transparency.
		const bytes = await this.viewer.screenshot({
			width,
			height,
			samples,
			mimeType,
			quality: qualityArgument,
			bitDepth,
			transparent,
		});
		return new Blob([bytes], { type: mimeType });
	}

	async #load() {
		const src = this.getAttribute("src");
		if (!src) return;
		this.loadedSrc = src;
		this.loaded = false;
		try {
			const url = new URL(src, document.baseURI);
			// The viewer's one fetch (src/material/fetchFile.js): its errors name the file, its size is bounded.
			const scene = await fetchJSON(url, { maxBytes: MAX_SCENE_BYTES });
			if (this.loadedSrc !== src) return; // another src since
			// Every slot shows its material's first tier (streaming: src/material/firstTier.js): the
			// attributes apply and, at that first real frame, the poster goes. `load` fires at the
			// first frame with every material whole (issue 16).
			const preview = () => {
				if (this.loadedSrc !== src) return;
				this.#applyAttributes(ATTRIBUTES);
				this.viewer.addEventListener(
					"render",
					() => {
						this.framed = true;
						this.#updatePoster();
					},
					{ once: true },
				);
			};
			this.viewer.addEventListener("preview", preview, { once: true });
			try {
				await this.viewer.loadScene(scene, { baseUrl: url.href, where: urlName(url) });
			} finally {
				this.viewer.removeEventListener("preview", preview);
			}
			this.loaded = true;
			this.viewer.addEventListener(
				"render",
				() => {
					this.framed = true;
					this.#updatePoster();
					this.#emit("load", { url: url.href });
				},
				{ once: true },
			);
			this.viewer.requestRender();
		} catch (error) {
			if (this.loadedSrc === src) this.#fail(error);
		}
	}

	/** The attributes in `names` that are set, onto the viewer (after a scene: they win over it). */
	#applyAttributes(names) {
		const viewer = this.viewer;
		const has = (name) => names.includes(name) && this.hasAttribute(name);
		try {
			if (has("quality")) viewer.setQuality(this.getAttribute("quality"));
			if (has("exposure")) viewer.setExposure(Number(this.getAttribute("exposure")));
			if (has("shadow-intensity"))
				viewer.setShadow({ intensity: Number(this.getAttribute("shadow-intensity")) });
			if (has("environment-image")) {
				const image = this.getAttribute("environment-image");
				const environment =
					image === "none" ? null : image === "neutral" ? {} : { url: new URL(image, document.baseURI).href };
				viewer.setEnvironment(environment).catch(() => {}); // its error event is the element's
			}
			applyCameraAttributes(this, viewer, names); // the limits before the camera they clamp
			const camera = {};
			if (has("field-of-view")) camera.fovDeg = Number.parseFloat(this.getAttribute("field-of-view"));
			if (has("camera-target")) camera.target = parseTarget(this.getAttribute("camera-target"));
			if (has("camera-orbit")) {
				const target = new Vector3().fromArray(camera.target ?? viewer.controls.target.toArray());
				const now = new Spherical().setFromVector3(viewer.camera.position.clone().sub(target));
				const orbit = parseOrbit(this.getAttribute("camera-orbit"), now); // "auto": as now, about the target
				const offset = new Vector3().setFromSpherical(new Spherical(orbit.radius, orbit.phi, orbit.theta));
				camera.position = target.add(offset).toArray();
			}
			// One move; a change after load eases there, as model-viewer's camera interpolates.
			if (Object.keys(camera).length)
				viewer.setCamera({ ...camera, durationMs: this.loaded ? ORBIT_CHANGE_MS : 0 });
		} catch (error) {
			viewer.reportError(error);
		}
	}

	/**
	 * The poster over the canvas until the scene is revealed: at its first frame with reveal
	 * "auto", at dismissPoster() with "manual"; showPoster() brings it back. While the scene waits
	 * for dismissPoster() the canvas is hidden too (it goes on rendering: its box keeps its size).
	 */
	#updatePoster() {
		const poster = this.getAttribute("poster");
		const manual = this.posterCall ? this.posterCall === "shown" : this.getAttribute("reveal") === "manual";
		const revealed = this.framed && !manual;
		if (poster && !revealed) {
			if (this.posterImage.getAttribute("src") !== poster) this.posterImage.src = poster;
			this.posterImage.hidden = false;
		} else {
			this.posterImage.hidden = true;
		}
		this.canvas.style.visibility = manual && !revealed ? "hidden" : "";
	}

	#fail(error) {
		this.message.textContent = error.message;
		this.message.hidden = false;
		if (error.message !== this.reported)
			this.#emit("error", { message: error.message, ...(error.code ? { code: error.code } : {}) });
	}

	#emit(type, detail) {
		this.dispatchEvent(new CustomEvent(type, { detail }));
	}
}

/** Defines <spmm-viewer> once (importing the module twice, or with another copy, is harmless). */
export function defineSpmmViewer(name = "spmm-viewer") {
	if (!customElements.get(name)) customElements.define(name, SpmmViewerElement);
	return customElements.get(name);
}
