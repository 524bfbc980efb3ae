import { COMMANDS, validateArgs } from "../embed/validateArgs.js";
import { fetchJSON, urlName } from "../material/fetchFile.js";
import { MAX_SCENE_BYTES } from "../material/limits.js";
import { upgradeQuality } from "./upgradeScene.js";
import { LIGHTING_FIELDS } from "./validateLighting.js";

/**
 * The viewer's command functions (docs/embedding.md): one async function per protocol command,
 * taking the command's args object and resolving to its result. embed.html dispatches postMessage
 * commands to these and exposes them as `window.spmm`; a page that imports the Viewer can call
 * them directly and gets the same argument checks and results:
 *
 *     const api = createViewerApi(new Viewer(canvas));
 *     await api.loadScene({ url: "scenes/demo.json" });
 *
 * Relative URLs resolve against `baseUrl` (the page by default); a scene's own URLs against the
 * scene file (or `baseUrl` for a scene given as a document). Args in an older form of the knobs
 * (src/viewer/upgradeScene.js) are read as the current one.
 */
export function createViewerApi(viewer, { baseUrl = globalThis.location?.href, fetch } = {}) {
	const resolve = (url) => new URL(url, baseUrl).href;
	const modelSummary = () => [...viewer.models].map(([id, m]) => ({ id, slots: [...m.slots.keys()] }));
	const materialKnobs = (id) => {
		const knobs = viewer.materials.get(id).knobs;
		return Object.keys(knobs).length ? { knobs: { ...knobs } } : {};
	};

	const commands = {
		async loadScene({ scene, url, baseUrl: sceneBase }) {
			if (scene) {
				await viewer.loadScene(scene, { baseUrl: sceneBase ? resolve(sceneBase) : baseUrl });
			} else {
				const href = resolve(url);
				let document;
				try {
					document = await fetchJSON(href, { fetch, maxBytes: MAX_SCENE_BYTES });
				} catch (error) {
					viewer.reportError(error);
					throw error;
				}
				await viewer.loadScene(document, { baseUrl: href, where: urlName(href) });
			}
			return { name: viewer.name ?? null, models: modelSummary(), materials: [...viewer.materials.keys()] };
		},

		async loadModel({ url, ...options }) {
			const slots = await viewer.loadModel({ ...options, ...(url ? { url: resolve(url) } : {}) });
			return { id: options.id, slots };
		},

		async loadMaterial({ id, url, ...settings }) {
			const manifest = await viewer.loadMaterial(id, resolve(url), settings);
			const { families, maxLobes, residual, lpcaComponents } = manifest.model;
			return {
				id,
				name: manifest.name,
				physicalSize: manifest.physicalSize,
				texels: manifest.texels,
				families,
				maxLobes,
				residual,
				lpcaComponents,
			};
		},

		async assignMaterial({ model, slot, material, scale }) {
			viewer.assignMaterial(model, slot, material, { scale });
			return viewer.assignments.get(`${model}/${slot}`);
		},

		async setCamera(camera) {
			await viewer.setCamera(camera); // with durationMs: the reply comes when the move ends
			return viewer.getScene().camera;
		},

		async setLights({ lights }) {
			viewer.setLights(lights);
			return viewer.getScene().lights;
		},

		async setLighting({ environment, background, exposure, toneMapping, shadow }) {
			if (environment !== undefined) {
				const url = environment?.url === undefined ? {} : { url: resolve(environment.url) };
				await viewer.setEnvironment(environment && { ...environment, ...url });
			}
			if (background !== undefined) viewer.setBackground(background);
			if (exposure !== undefined) viewer.setExposure(exposure);
			if (toneMapping !== undefined) viewer.setToneMapping(toneMapping);
			if (shadow !== undefined) viewer.setShadow(shadow);
			const scene = viewer.getScene();
			return Object.fromEntries(LIGHTING_FIELDS.map((name) => [name, scene[name]]));
		},

		async setQuality(args) {
			const { quality, knobs } = upgradeQuality(args.quality);
			viewer.setQuality(quality);
			if (Object.keys(knobs).length) viewer.setKnobs(knobs);
			return { quality: viewer.quality, knobs: { ...viewer.knobs } };
		},

		async setKnobs({ material, ...knobs }) {
			if (material === undefined) {
				viewer.setKnobs(knobs);
				return { knobs: { ...viewer.knobs } };
			}
			viewer.setMaterialKnobs(material, knobs);
			return { material, knobs: { ...viewer.materials.get(material).knobs } };
		},

		async setSamples({ samples, frameBudgetMs }) {
			if (samples !== undefined) viewer.setSamples(samples);
			if (frameBudgetMs !== undefined) viewer.setFrameBudget(frameBudgetMs);
			return { samples: viewer.samples, frameBudgetMs: viewer.frameBudgetMs };
		},

		async editMaterial({ id, families, ...edits }) {
			if (!viewer.materials.has(id)) throw new Error(`editMaterial: no material ${id}`);
			// families: the older form of the material's knobs.families.
			if (families !== undefined) viewer.setMaterialKnobs(id, { families });
			if (Object.keys(edits).length) viewer.editMaterial(id, edits);
			return { id, ...viewer.materials.get(id).edits, ...materialKnobs(id) };
		},

		async screenshot({ width = viewer.width, height = viewer.height, samples = viewer.samples }) {
			const png = await viewer.screenshot({ width, height, samples });
			const bytes =
				png.byteOffset === 0 && png.byteLength === png.buffer.byteLength
					? png.buffer
					: png.buffer.slice(png.byteOffset, png.byteOffset + png.byteLength);
			return { mimeType: "image/png", width, height, samples, bytes };
		},

		async getStats() {
			return viewer.getStats();
		},

		async getScene() {
			return viewer.getScene();
		},
	};

	return Object.freeze(
		Object.fromEntries(
			COMMANDS.map((name) => [
				name,
				// validateArgs throws synchronously; inside the async function that becomes a rejection.
				async (args) => commands[name](validateArgs(name, args)),
			]),
		),
	);
}
