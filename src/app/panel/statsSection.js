import { el, section } from "./panelElements.js";

/**
 * The stats readout, updated after every frame: frame time, the accumulation (samples so far of
 * the target, its mode), the governor's render scale and quality, the pixel ratio, counts, bytes.
 */
export function statsSection(viewer) {
	const stats = el("pre", { id: "stats", className: "panel-stats" });
	const plural = (n, word) => `${n} ${word}${n === 1 ? "" : "s"}`;
	const update = () => {
		const s = viewer.getStats();
		stats.textContent =
			`${s.frameMs.toFixed(1)} ms a frame\n` +
			`samples ${s.samples}/${s.targetSamples}, ${s.mode}\n` +
			`render scale ${s.renderScale}, interaction quality ${s.interactionQuality}\n` +
			`pixel ratio ${s.pixelRatio}, ${s.accumulation} accumulation\n` +
			`${plural(s.lights, "light")}, ` +
			`${plural(s.materials, "material")}, ${plural(s.models, "model")}\n` +
			`${(s.bytesLoaded / 1e6).toFixed(2)} MB loaded, ${s.triangles} triangles`;
	};
	viewer.addEventListener("render", update);
	return { node: section("Stats", stats), update };
}
