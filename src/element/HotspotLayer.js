import { hotspotPlacement } from "../viewer/hotspotPlacement.js";
import { MAX_HOTSPOTS, readHotspot } from "./readHotspot.js";

/**
 * The styles of the hotspots, part of the element's adopted sheet (the CSP refuses inline styles).
 * A hidden hotspot fades out and takes no clicks; `part`s let a page restyle them
 * (`spmm-viewer::part(hotspot)`).
 */
export const HOTSPOT_STYLE = `
.hotspots { position: absolute; inset: 0; pointer-events: none; overflow: hidden; }
.hotspot { position: absolute; left: 0; top: 0; pointer-events: auto; cursor: pointer;
  display: flex; align-items: center; gap: 6px; padding: 0; border: 0; background: none;
  font: 12px/1.3 system-ui, sans-serif; color: #f4f4f4; transition: opacity 0.2s; }
.hotspot::before { content: ""; flex: none; width: 14px; height: 14px; margin-left: -7px; border-radius: 50%;
  background: #fff; border: 2px solid rgb(20 22 26 / 70%); box-sizing: border-box; }
.hotspot-label { background: rgb(20 22 26 / 80%); padding: 3px 7px; border-radius: 4px; white-space: pre-wrap;
  max-width: 220px; }
.hotspot-label:empty { display: none; }
.hotspot:not([data-visible]) { opacity: 0; pointer-events: none; }
.hotspot:focus-visible { outline: 2px solid #7cb7ff; outline-offset: 2px; }
`;

/**
 * The hotspots of one viewer (issue 17): buttons over the canvas, each at the screen point of a
 * world position, with its label as text (textContent: never HTML). Each is shown only while it is
 * in view, faces the camera and no model is in front of it (src/viewer/hotspotPlacement.js); the
 * layer places them again after every frame whose camera, size or models changed. `onClick(id)`
 * when one is clicked (or pressed with the keyboard).
 */
export class HotspotLayer {
	#viewer;
	#layer;
	#onClick;
	#spots = new Map(); // id → {spec, button, placement}
	#key = ""; // the camera, size and models the placements were computed for

	constructor(container, viewer, { onClick = () => {} } = {}) {
		this.#viewer = viewer;
		this.#onClick = onClick;
		this.#layer = container.ownerDocument.createElement("div");
		this.#layer.className = "hotspots";
		this.#layer.setAttribute("part", "hotspots");
		container.append(this.#layer);
		viewer.addEventListener("render", () => this.update());
	}

	/** Adds (or replaces, by id) a hotspot {id, position, normal?, label?}; returns it, placed. */
	add(spec) {
		const hotspot = readHotspot(spec, "addHotspot");
		if (!this.#spots.has(hotspot.id) && this.#spots.size >= MAX_HOTSPOTS)
			throw new Error(`addHotspot: ${MAX_HOTSPOTS} hotspots already; remove one first`);
		this.remove(hotspot.id);
		const button = this.#layer.ownerDocument.createElement("button");
		button.type = "button";
		button.className = "hotspot";
		button.setAttribute("part", "hotspot");
		button.dataset.id = hotspot.id;
		const label = this.#layer.ownerDocument.createElement("span");
		label.className = "hotspot-label";
		label.setAttribute("part", "hotspot-label");
		label.textContent = hotspot.label;
		button.append(label);
		if (hotspot.label) button.setAttribute("aria-label", hotspot.label);
		button.addEventListener("click", (event) => {
			event.stopPropagation();
			this.#onClick(hotspot.id);
		});
		this.#layer.append(button);
		this.#spots.set(hotspot.id, { spec: hotspot, button, placement: null });
		this.update(true);
		return this.get(hotspot.id);
	}

	/** Removes a hotspot; whether there was one. */
	remove(id) {
		const spot = this.#spots.get(id);
		if (!spot) return false;
		spot.button.remove();
		this.#spots.delete(id);
		return true;
	}

	/** {id, position, normal, label, visible, x, y}: the hotspot and where it shows now, or null. */
	get(id) {
		const spot = this.#spots.get(id);
		if (!spot) return null;
		const { x, y, visible } = spot.placement ?? { x: null, y: null, visible: false };
		return { ...spot.spec, visible, x, y };
	}

	list() {
		return [...this.#spots.keys()].map((id) => this.get(id));
	}

	/** Places every hotspot again if the camera, the canvas's size or the models changed (or `force`). */
	update(force = false) {
		if (!this.#spots.size) return;
		const viewer = this.#viewer;
		const box = viewer.canvas.getBoundingClientRect();
		const width = box.width || viewer.width;
		const height = box.height || viewer.height;
		viewer.camera.updateMatrixWorld();
		const key = [
			...viewer.camera.matrixWorld.elements,
			...viewer.camera.projectionMatrix.elements,
			width,
			height,
			...[...viewer.models].map(([id, m]) => `${id}:${m.root.uuid}`),
		].join(",");
		if (!force && key === this.#key) return;
		this.#key = key;
		for (const spot of this.#spots.values()) {
			const placement = hotspotPlacement({
				camera: viewer.camera,
				models: viewer.models,
				position: spot.spec.position,
				normal: spot.spec.normal,
				width,
				height,
			});
			spot.placement = placement;
			spot.button.style.transform = `translate(${placement.x.toFixed(1)}px, ${placement.y.toFixed(1)}px) translateY(-50%)`;
			spot.button.toggleAttribute("data-visible", placement.visible);
			spot.button.tabIndex = placement.visible ? 0 : -1;
		}
	}
}
