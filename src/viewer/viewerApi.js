import { COMMANDS, validateArgs } from "../embed/validateArgs.js";
import { fetchJSON, urlName } from "../material/fetchFile.js";
import { firstTier } from "../material/firstTier.js";
import { knobLimits } from "../material/knobs.js";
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
 *
 * `hotspots` (issue 17): the layer that shows them (src/element/HotspotLayer.js, the element's);
 * without one there are no addHotspot and removeHotspot functions.
 */
export function createViewerApi(viewer, { baseUrl = globalThis.location?.href, fetch, hotspots } = {}) {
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
			return viewer.getCamera();
		},

		async getCamera() {
			return viewer.getCamera();
		},

		async setBackground({ background }) {
			viewer.setBackground(background);
			return { background: viewer.background };
		},

		async removeModel({ id }) {
			if (!viewer.models.has(id)) throw new Error(`removeModel: no model ${id}`);
			viewer.removeModel(id);
			return { models: modelSummary() };
		},

		async getMaterialList() {
			const slots = [...viewer.models].flatMap(([model, m]) =>
				[...m.slots.keys()].map((slot) => {
					const { material = null, scale } = viewer.assignments.get(`${model}/${slot}`) ?? {};
					const alternatives = viewer.alternatives?.get(`${model}/${slot}`);
					return {
						model,
						slot,
						material,
						...(scale !== undefined ? { scale } : {}),
						...(alternatives ? { alternatives: [...alternatives] } : {}),
					};
				}),
			);
			const materials = [...viewer.materials].map(([id, m]) => {
				const { manifest, tier } = m.asset;
				return {
					id,
					url: m.url,
					name: manifest.name ?? null,
					// The streaming tiers (issue 16; src/material/firstTier.js): "first", every lobe with its
					// residual still on its way, then "full"; a material packed without a residual has one.
					tier,
					tiers: tier === "first" || firstTier(manifest) ? ["first", "full"] : ["full"],
					levels: manifest.levels?.length ?? 1,
					limits: knobLimits(manifest),
					knobs: viewer.effectiveKnobs(id),
					ownKnobs: { ...m.knobs },
					edits: { ...m.edits },
				};
			});
			return { slots, materials };
		},

		...(hotspots && {
			async addHotspot(spec) {
				return hotspots.add(spec);
			},
			async removeHotspot({ id }) {
				if (!hotspots.remove(id)) throw new Error(`removeHotspot: no hotspot ${id}`);
				return { hotspots: hotspots.list().map((h) => h.id) };
			},
		}),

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

		// toBlob's options too (issue 17): the file's type, its quality (JPEG, WebP), 16 bits a
		// channel (PNG) and a transparent background for this picture alone.
		async screenshot({
			width = viewer.width,
			height = viewer.height,
			samples = viewer.samples,
			mimeType = "image/png",
			quality,
			bitDepth = 8,
			transparent = false,
		}) {
			const file = await viewer.screenshot({
				width,
				height,
				samples,
				mimeType,
				quality,
				bitDepth,
				transparent,
			});
			const bytes =
				file.byteOffset === 0 && file.byteLength === file.buffer.byteLength
					? file.buffer
					: file.buffer.slice(file.byteOffset, file.byteOffset + file.byteLength);
			return { mimeType, width, height, samples, bitDepth, transparent, bytes };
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
			COMMANDS.filter((name) => commands[name]).map((name) => [
				name,
				// validateArgs throws synchronously; inside the async function that becomes a rejection.
				async (args) => commands[name](validateArgs(name, args)),
			]),
		),
	);
}
