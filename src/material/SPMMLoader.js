import { Loader } from "three";
import { checkFile } from "./checkFile.js";
import { checkMaterial } from "./checkMaterial.js";
import { createTexture } from "./createTexture.js";
import { decodeTexture } from "./decodeTexture.js";
import { directionTables } from "./directionTables.js";
import { directionTexture } from "./directionTexture.js";
import { fetchBytes, fetchJSON, parseJSON, urlName } from "./fetchFile.js";
import { MAX_FILE_BYTES } from "./limits.js";
import { sharedFile } from "./sharedFiles.js";
import { validateManifest } from "./validateManifest.js";
import { viewPointsTexture } from "./viewPoints.js";

/**
 * Loads a packed SPMM material (manifest.json version 2, its textures and direction sets), in
 * the three.js loader style: `load()` fetches (src/material/fetchFile.js) and checks every file's
 * size and SHA-256 (src/material/checkFile.js), `parse()` builds textures from bytes, errors
 * start with the loader's name. Only the files the renderer uses are fetched (not preview.png).
 * three's KTX2Loader is not used: in three r187 it has no integer formats and ignores array
 * layers; the files are read with its ktx-parse instead.
 *
 * Sizes are checked before anything is fetched or decoded (src/material/limits.js): the manifest
 * and direction sets as JSON documents, each file at most the bytes the manifest lists for it.
 * The first file that fails cancels the others' downloads (and so does `signal`), and no
 * progress is reported after it.
 *
 * ```js
 * const asset = await new SPMMLoader().loadAsync("materials/x/manifest.json");
 * ```
 */
export class SPMMLoader extends Loader {
	load(url, onLoad, onProgress, onError) {
		this.loadAsync(url, onProgress).then(onLoad, (error) => {
			if (onError) onError(error);
			else console.error(error);
		});
	}

	/**
	 * @param {string} url
	 * @param {(progress: {loaded: number, total: number}) => void} [onProgress]
	 * @param {{signal?: AbortSignal}} [options]
	 * @returns {Promise<SPMMAsset>}
	 */
	async loadAsync(url, onProgress, { signal } = {}) {
		const manifestUrl = new URL(this.manager.resolveURL(this.path + url), globalThis.location?.href);
		const controller = new AbortController();
		const stop = () => controller.abort(signal.reason);
		signal?.addEventListener("abort", stop, { once: true });
		if (signal?.aborted) stop();
		try {
			const where = urlName(manifestUrl);
			const manifest = validateManifest(await fetchJSON(manifestUrl, { signal: controller.signal }), where);
			const needed = neededFiles(manifest);
			const entries = manifest.files.filter((f) => needed.has(f.path));
			for (const path of needed) {
				if (!entries.some((f) => f.path === path)) {
					throw new Error(`${where}: refers to ${path}, absent from field files`);
				}
			}
			const total = entries.reduce((sum, f) => sum + f.bytes, 0);
			let loaded = 0;
			let fetched = 0; // the bytes this load requested (shared direction tables are not)
			const directionFiles = new Set([manifest.directions.light, manifest.directions.view]);
			const buffers = {};
			for (const entry of entries) {
				if (entry.bytes > MAX_FILE_BYTES) {
					throw new Error(
						`${where}: field files: ${entry.path} has ${entry.bytes} bytes, more than the ${MAX_FILE_BYTES} a file may have`,
					);
				}
			}
			await Promise.all(
				entries.map(async (entry) => {
					const fileUrl = new URL(entry.path, manifestUrl);
					// Never more than the manifest lists: checkFile refuses any other size anyway.
					const fetchOwn = async () => {
						const buffer = await fetchBytes(fileUrl, { maxBytes: entry.bytes, signal: controller.signal });
						await checkFile(entry, buffer, urlName(fileUrl));
						return buffer;
					};
					try {
						if (directionFiles.has(entry.path)) {
							// The direction tables, shared by content with other materials (issue 16).
							const { buffer, shared } = await sharedFile(entry, fetchOwn);
							buffers[entry.path] = buffer;
							if (!shared) fetched += entry.bytes;
						} else {
							buffers[entry.path] = await fetchOwn();
							fetched += entry.bytes;
						}
					} catch (error) {
						controller.abort(error); // the other downloads stop, and report nothing more
						throw error;
					}
					loaded += entry.bytes;
					if (onProgress && !controller.signal.aborted) onProgress({ loaded, total });
				}),
			);
			const asset = await this.parse(manifest, buffers, where);
			asset.fetchedBytes = fetched;
			return asset;
		} catch (error) {
			throw prefixed(error);
		} finally {
			signal?.removeEventListener("abort", stop);
		}
	}

	/**
	 * Builds the GPU resources from a validated manifest and its files' bytes: decodes every
	 * texture (KTX2 or 16-bit PNG, src/material/decodeTexture.js), checks that they fit the manifest and
	 * each other (src/material/checkMaterial.js), then creates the three.js textures.
	 * @param {object} manifest
	 * @param {Record<string, ArrayBuffer>} buffers - file path → bytes
	 * @param {string} where - for messages
	 */
	async parse(manifest, buffers, where = "manifest") {
		try {
			validateManifest(manifest, where);
			for (const path of neededFiles(manifest)) {
				if (!(buffers[path] instanceof ArrayBuffer))
					throw new Error(`${path}: listed in the manifest but not given`);
			}
			const sets = {};
			for (const role of ["light", "view"]) {
				const file = manifest.directions[role];
				sets[role] = directionTables(parseJSON(buffers[file], file), file); // validates too
			}
			const decoded = {};
			for (const [role, spec] of Object.entries(manifest.textures)) {
				decoded[role] = await decodeTexture(spec, buffers[spec.file]);
			}
			checkMaterial(manifest, decoded, sets.light.count, sets.view.count);
			const textures = Object.fromEntries(
				Object.entries(decoded).map(([role, d]) => [role, createTexture(d)]),
			);
			return new SPMMAsset(manifest, textures, sets.light, sets.view);
		} catch (error) {
			throw prefixed(new Error(`${where}: ${error.message}`, { cause: error }));
		}
	}
}

/** A loaded material: its manifest, its atlases and its direction tables as float textures. */
export class SPMMAsset {
	constructor(manifest, textures, light, view) {
		this.manifest = manifest;
		this.fetchedBytes = 0; // what loadAsync requested for it (not the shared direction tables)
		this.textures = textures;
		this.light = { ...light, texture: directionTexture(light) };
		// The view directions' (x, y) (RG32F): relief method reprojection's spmmViewPoints (issue 14).
		this.view = { ...view, texture: directionTexture(view), pointsTexture: viewPointsTexture(view.points) };
	}

	dispose() {
		for (const t of Object.values(this.textures)) t.dispose();
		for (const set of [this.light, this.view]) set.texture.dispose();
		this.view.pointsTexture.dispose();
	}
}

function neededFiles(manifest) {
	return new Set([
		...Object.values(manifest.textures).map((t) => t.file),
		manifest.directions.light,
		manifest.directions.view,
	]);
}

function prefixed(error) {
	if (error.message.startsWith("SPMMLoader: ")) return error;
	return new Error(`SPMMLoader: ${error.message}`, { cause: error });
}
