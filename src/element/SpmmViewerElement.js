import { MathUtils, Spherical, Vector3 } from "three";
import { followCanvas } from "../viewer/followCanvas.js";
import { viewerOnCanvas } from "../viewer/viewerOnCanvas.js";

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
//
// Events: "progress" ({totalProgress}: monotonic, 0 … 1), "load", "error" ({message, code?}),
// "camera-change". Methods: toBlob({mimeType, width, height}), getCameraOrbit(), and `viewer`
// (the Viewer, src/viewer/Viewer.js) for everything else.

const STYLE = `
:host { display: block; position: relative; width: 300px; height: 150px; contain: strict; }
canvas { display: block; width: 100%; height: 100%; touch-action: none; outline: none; }
.poster { position: absolute; inset: 0; width: 100%; height: 100%; object-fit: contain; pointer-events: none; }
.poster[hidden], .message[hidden] { display: none; }
.message { position: absolute; left: 8px; right: 8px; bottom: 8px; font: 13px/1.4 system-ui, sans-serif;
  color: #f0f0f0; background: rgb(20 22 26 / 80%); padding: 6px 10px; border-radius: 4px; }
`;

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
		const root = this.attachShadow({ mode: "open" });
		root.innerHTML = `<style>${STYLE}</style><canvas part="canvas" tabindex="0"></canvas><img class="poster" part="poster" alt="" hidden><div class="message" part="message" role="status" hidden></div>`;
		this.canvas = root.querySelector("canvas");
		this.posterImage = root.querySelector(".poster");
		this.message = root.querySelector(".message");
		this.viewer = null;
		this.loaded = false;
		this.loadedSrc = null;
	}

	connectedCallback() {
		if (this.viewer) return;
		try {
			this.viewer = viewerOnCanvas(this.canvas, this.getBoundingClientRect());
		} catch (error) {
			this.#fail(error); // no WebGL2: the poster stays, with the message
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
			this.#emit("camera-change", { source: "user-interaction" }),
		);
		this.#showPoster();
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
		if (name === "poster") this.#showPoster();
		else if (this.loaded) this.#applyAttributes([name]);
	}

	/** The camera's {theta, phi, radius} (radians, metres), as model-viewer's getCameraOrbit. */
	getCameraOrbit() {
		const offset = this.viewer.camera.position.clone().sub(this.viewer.controls.target);
		const s = new Spherical().setFromVector3(offset);
		return { theta: s.theta, phi: s.phi, radius: s.radius };
	}

	/** A Blob of the converged picture ({mimeType: "image/png", width, height} of the element's size). */
	async toBlob({ mimeType = "image/png", width, height } = {}) {
		if (mimeType !== "image/png") throw new Error(`toBlob: ${mimeType} is not supported; image/png is`);
		const bytes = await this.viewer.screenshot({ width, height });
		return new Blob([bytes], { type: "image/png" });
	}

	async #load() {
		const src = this.getAttribute("src");
		if (!src) return;
		this.loadedSrc = src;
		this.loaded = false;
		try {
			const url = new URL(src, document.baseURI);
			const response = await fetch(url);
			if (!response.ok) throw new Error(`${src}: HTTP ${response.status}`);
			let scene;
			try {
				scene = await response.json();
			} catch (error) {
				throw new Error(`${src}: not JSON (${error.message})`);
			}
			if (this.loadedSrc !== src) return; // another src since
			await this.viewer.loadScene(scene, { baseUrl: url.href, where: src });
			this.#applyAttributes(ATTRIBUTES);
			this.loaded = true;
			this.viewer.addEventListener(
				"render",
				() => {
					this.posterImage.hidden = true;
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
			if (has("field-of-view"))
				viewer.setCamera({ fovDeg: Number.parseFloat(this.getAttribute("field-of-view")) });
			if (has("camera-target")) viewer.setCamera({ target: parseTarget(this.getAttribute("camera-target")) });
			if (has("camera-orbit")) {
				const orbit = parseOrbit(this.getAttribute("camera-orbit"), this.getCameraOrbit());
				const offset = new Vector3().setFromSpherical(new Spherical(orbit.radius, orbit.phi, orbit.theta));
				viewer.setCamera({ position: viewer.controls.target.clone().add(offset).toArray() });
			}
		} catch (error) {
			viewer.reportError(error);
		}
	}

	#showPoster() {
		const poster = this.getAttribute("poster");
		if (poster && !this.loaded) {
			this.posterImage.src = poster;
			this.posterImage.hidden = false;
		} else if (!poster) {
			this.posterImage.hidden = true;
		}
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
